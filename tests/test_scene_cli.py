"""Scenes on the command line and in presets: ``--scene FILE`` and the ``scene:`` key."""

import json

import numpy as np
import pytest
import yaml

from tests.helpers import cli
from tests.test_training import tiny_preset
from vine_mujoco.cli import main
from vine_mujoco.config import Wall
from vine_mujoco.config.scene import Scene, write_scene
from vine_mujoco.rl.train import train

WALL_SCENE = Scene((Wall(0.5, 1.0, 3.5, 1.0, 0.05),))


def test_shape_in_a_scene_file_rests_on_its_wall_on_both_backends(tmp_path, capsys):
    path = write_scene(tmp_path / "wall.yaml", WALL_SCENE)
    tips = []
    for backend in ("mujoco", "reference"):
        args = ["shape", "--length", 3, "--kappa", 1, "--scene", path, "--backend", backend]
        assert main([str(a) for a in [*args, "--json"]]) == 0
        doc = json.loads(capsys.readouterr().out)
        assert doc["contacts"] and {c["obstacle"] for c in doc["contacts"]} == {0}
        tips.append(doc["tip"])
    assert np.hypot(*np.subtract(*tips)) < 2e-3
    np.testing.assert_allclose(tips[1], [2.586, 0.900], atol=2e-3)


def test_a_bad_scene_is_a_one_line_error_with_exit_code_2(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("obstacles:\n  - wall: [1, 2, 3]\n")
    for scene, message in (
        (bad, "obstacles[0]: wall must be [x1, y1, x2, y2, half_thickness]"),
        (tmp_path / "missing.yaml", "cannot read the scene file"),
        ("maze", "scene must be one of"),
    ):
        code, err = cli(["shape", "--length", 3, "--kappa", 1, "--scene", scene], capsys)
        assert code == 2 and message in err, err
        assert len(err.strip().splitlines()) == 1


def test_a_preset_scene_replaces_the_scenarios_obstacles(tmp_path):
    scene = write_scene(tmp_path / "wall.yaml", WALL_SCENE)
    path = tiny_preset(tmp_path, base="obstacle", scene=str(scene), timesteps=200)
    summary = train(str(path), out=tmp_path / "run", progress=False)
    config = json.loads((tmp_path / "run" / "config.json").read_text())
    assert config["preset"]["scene"] == str(scene)
    assert summary["timesteps"] == 200
    # the command line's --scene overrides the preset's
    over = train(str(path), out=tmp_path / "run2", progress=False, scene="paper")
    assert over["timesteps"] == 200
    assert json.loads((tmp_path / "run2" / "config.json").read_text())["preset"]["scene"] == "paper"
    assert yaml.safe_load(path.read_text())["scene"] == str(scene)


def test_evaluate_in_a_scene_file_writes_todays_json_and_names_the_scene(tmp_path, capsys):
    scene = write_scene(tmp_path / "wall.yaml", WALL_SCENE)
    goals = tmp_path / "goals.csv"
    goals.write_text("x,y\n2.0,-1.5\n1.5,1.5\n")
    out = tmp_path / "e.json"
    args = ["evaluate", "--model", "models/agents/clutter.zip", "--scene", scene]
    args += ["--goals", goals, "--max-steps", 60, "--seed", 3, "--json", out, "--no-progress"]
    assert main([str(a) for a in args]) == 0
    capsys.readouterr()
    doc = json.loads(out.read_text())
    assert {"policy", "planner", "episodes", "planner_episodes"} <= set(doc)
    assert doc["scene"] == str(scene) and doc["obstacles"] == [[0.5, 1.0, 3.5, 1.0, 0.05]]
    assert doc["observation"] == "scene" and len(doc["episodes"]) == 2
    assert doc["planner_episodes"][0]["success"]  # below the wall, in the open


def test_scene_overrides_a_random_scene_preset_and_resume_sees_a_changed_scene_file(tmp_path):
    random = {"circles": [2, 3], "walls": [1, 1], "every": 2}
    path = tiny_preset(tmp_path, base="obstacle", scene="random", random_scene=random)
    scene = write_scene(tmp_path / "wall.yaml", WALL_SCENE)
    summary = train(str(path), out=tmp_path / "run", progress=False, scene=str(scene))
    config = json.loads((tmp_path / "run" / "config.json").read_text())
    assert summary["timesteps"] == 400 and config["preset"]["scene"] == str(scene)
    assert config["obstacles"] == [{"wall": [0.5, 1.0, 3.5, 1.0, 0.05]}]
    write_scene(scene, Scene((Wall(0.5, 1.5, 3.5, 1.5, 0.05),)))  # the file changes
    with pytest.raises(ValueError, match="scene's obstacles differ from the run's config"):
        train(str(path), out=tmp_path / "run", progress=False, scene=str(scene), resume=True)
