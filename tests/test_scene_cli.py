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


def test_evaluate_among_custom_obstacles_labels_no_scenario_and_keeps_the_numbers(tmp_path):
    from vine_mujoco.rl.evaluate import evaluate

    scene = write_scene(tmp_path / "wall.yaml", WALL_SCENE)
    out = tmp_path / "e.json"
    args = ["evaluate", "--policy", "greedy", "--scene", scene, "--episodes", 2]
    assert main([str(a) for a in [*args, "--max-steps", 20, "--json", out, "--no-progress"]]) == 0
    doc = json.loads(out.read_text())
    assert doc["scenario"] is None and doc["scene"] == str(scene)  # not "varying-goal"
    assert doc["obstacles"] == [[0.5, 1.0, 3.5, 1.0, 0.05]]
    # the same goals and episodes as the varying-goal scenario among these obstacles
    ref = evaluate(
        "greedy", "varying-goal", obstacles=WALL_SCENE.obstacles, episodes=2, max_steps=20,
        progress=False,
    )  # fmt: skip
    assert doc["episodes"] == ref["episodes"] and doc["policy"] == ref["policy"]
    assert main(["evaluate", "--policy", "greedy", "--episodes", "1", "--max-steps", "5",
                 "--json", str(out), "--no-progress"]) == 0  # fmt: skip
    assert json.loads(out.read_text())["scenario"] == "varying-goal"  # nothing custom


def test_evaluate_over_random_scenes_is_the_preset_scenes_beside_their_planners(tmp_path):
    from vine_mujoco.config.obstacles import obstacle_values
    from vine_mujoco.rl.evaluate import evaluate
    from vine_mujoco.rl.scene_eval import clear_goals, preset_scenes

    out = tmp_path / "s.json"
    args = ["evaluate", "--policy", "greedy", "--scenes", 2, "--goals-per-scene", 2]
    args += ["--max-steps", 40, "--seed", 7, "--json", out, "--no-progress"]
    assert main([str(a) for a in args]) == 0
    doc = json.loads(out.read_text())
    assert doc["scene_preset"] == "clutter" and doc["scene_list"] is None
    assert doc["scene_count"] == 2 and [r["scene"] for r in doc["scenes"]] == [0, 1]
    scenes = preset_scenes("clutter", 2, 7)
    hits = reach = 0
    for i, row in enumerate(doc["scenes"]):
        obstacles = scenes[i][1]
        assert row["source"] == f"clutter:{7 + i}" and row["goals"] == 2
        assert row["obstacles"] == [obstacle_values(o) for o in obstacles]
        res = evaluate(
            "greedy", None, obstacles=obstacles, goals=clear_goals(obstacles, 2, 7 + i),
            max_steps=40, seed=7 + i, progress=False,
        )  # fmt: skip
        ok = [p["success"] for p in res["planner_episodes"]]
        reached = sum(r["success"] for r, o in zip(res["episodes"], ok, strict=True) if o)
        assert (row["reachable"], row["reached"]) == (sum(ok), reached)
        hits, reach = hits + reached, reach + sum(ok)
    pooled = doc["pooled"]
    assert pooled["goals"] == 4 and pooled["reachable_goals"] == reach > 0
    assert pooled["success_rate_reachable"] == hits / reach


def test_evaluate_over_random_scenes_gives_the_retired_scripts_numbers(tmp_path):
    # scripts/clutter_eval.py --policy greedy --scenes 2 --goals 3 --seed 5000 (0.13) gave
    # 4 reachable goals, 1 reached, a step ratio of 1.0: scene 0 1 reachable, scene 1 3
    out = tmp_path / "s.json"
    args = ["evaluate", "--policy", "greedy", "--scenes", 2, "--goals-per-scene", 3]
    assert main([str(a) for a in [*args, "--seed", 5000, "--json", out, "--no-progress"]]) == 0
    doc = json.loads(out.read_text())
    assert doc["pooled"] == {
        "goals": 6,
        "reachable_goals": 4,
        "reached": 1,
        "success_rate_reachable": 0.25,
        "step_ratio_to_planner": 1.0,
    }
    assert [(r["reachable"], r["reached"]) for r in doc["scenes"]] == [(1, 0), (3, 1)]


def test_a_scene_list_holds_shipped_scenes_files_and_inline_scenes(tmp_path, capsys):
    from vine_mujoco.config import PAPER_OBSTACLE
    from vine_mujoco.rl.scene_eval import read_scene_list

    write_scene(tmp_path / "wall.yaml", WALL_SCENE)
    scenes = tmp_path / "scenes.yaml"
    scenes.write_text(
        "scenes:\n  - paper\n  - wall.yaml\n  - obstacles:\n      - circle: [2.0, -2.0, 0.3]\n"
    )
    got = read_scene_list(scenes)
    assert [s for s, _ in got] == ["paper", str(tmp_path / "wall.yaml"), f"{scenes}: scenes[2]"]
    assert got[0][1] == (PAPER_OBSTACLE,) and got[1][1] == WALL_SCENE.obstacles
    assert len(got[2][1]) == 1 and got[2][1][0].radius == 0.3
    out = tmp_path / "s.json"
    args = ["evaluate", "--policy", "greedy", "--scenes", scenes, "--goals-per-scene", 1]
    assert main([str(a) for a in [*args, "--max-steps", 15, "--json", out, "--no-progress"]]) == 0
    doc = json.loads(out.read_text())
    assert doc["scene_list"] == str(scenes) and doc["scene_preset"] is None
    assert [r["source"] for r in doc["scenes"]] == [s for s, _ in got]
    for text, message in (
        ("obstacles: []\n", "a scene list is a mapping with the one key 'scenes'"),
        ("scenes: []\n", "scenes must be a non-empty list"),
        ("scenes:\n  - maze\n", "scenes[0]: scene must be one of"),
        ("scenes:\n  - none.yaml\n", "scenes[0]: " + str(tmp_path / "none.yaml")),
        ("scenes:\n  - obstacles:\n      - circle: [0.1, 0, 0.5]\n", "scenes[0]: obstacles[0]"),
        ("scenes:\n  - 3\n", "scenes[0]: must be a shipped scene's name"),
        ("scenes: [a\n", "invalid YAML"),
    ):
        scenes.write_text(text)
        code, err = cli(["evaluate", "--policy", "greedy", "--scenes", scenes], capsys)
        assert code == 2 and message in err and len(err.strip().splitlines()) == 1, (text, err)


def test_evaluate_over_a_goal_grid_is_the_grid_csv_evaluated(tmp_path):
    import numpy as np

    from vine_mujoco.config import PAPER_OBSTACLE
    from vine_mujoco.rl.evaluate import goal_grid

    grid = goal_grid(1.0, (PAPER_OBSTACLE,))
    assert len(grid) == 5 * 9 - 1 and [1.0, 2.0] not in grid.tolist()  # the obstacle's centre
    csv = tmp_path / "grid.csv"
    csv.write_text("x,y\n" + "".join(f"{x:.4f},{y:.4f}\n" for x, y in grid))
    docs = []
    for goals in (["--goal-grid", 1], ["--goals", csv]):
        out = tmp_path / f"{goals[0]}.json"
        args = ["evaluate", "--policy", "greedy", "--scenario", "obstacle", *goals]
        assert (
            main([str(a) for a in [*args, "--max-steps", 5, "--json", out, "--no-progress"]]) == 0
        )
        docs.append(json.loads(out.read_text()))
    assert docs[0].pop("goal_grid") == 1.0 and docs[0] == docs[1]
    assert np.array_equal([e["goal"] for e in docs[0]["episodes"]], grid)


def test_render_over_random_scenes_shows_evaluates_scenes_towards_a_reachable_goal(
    tmp_path, capsys
):
    import imageio.v2 as imageio

    # scripts/clutter_gif.py --scenes 1 --goals 3 --seed 9000 (0.13) showed scene 1, the
    # first of seed 9000's clutter scenes with a wall, towards this goal
    out = tmp_path / "s.mp4"
    args = ["render", "--policy", "greedy", "--scenes", 1, "--walled", "--goals-per-scene", 3]
    args += ["--seed", 9000, "--max-steps", 4, "--width", 96, "--height", 64, "--out", out]
    assert main([str(a) for a in [*args, "--no-progress"]]) == 0
    (clip,) = json.loads(capsys.readouterr().out)["episodes"]
    assert clip["scene"] == 1 and clip["source"] == "clutter:9001" and clip["steps"] == 4
    assert clip["goal"] == [2.5067554286163394, 2.5354421659456383]
    frames = [f for f in imageio.get_reader(out, format="FFMPEG")]  # its len() is inf
    assert len(frames) == 1 + 4 + 5  # the reset, the steps, the last frame held
    assert frames[0].shape == (64, 96, 3)


def test_an_obstacle_error_names_the_scene_file_or_the_obstacle_option(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("obstacles:\n  - circle: [0.8, 0.0, 0.2]\n")
    for args in (
        ["shape", "--length", "3", "--kappa", "0", "--scene", bad],
        ["evaluate", "--policy", "greedy", "--goal", "1", "3", "--scene", bad, "--no-progress"],
    ):
        code, err = cli(args, capsys)
        assert code == 2 and err.count("\n") == 1, err
        assert f"--scene {str(bad)!r}: obstacles[0]: the initial vine" in err
    # an --obstacle after the scene is not the file's
    args = [
        "shape",
        "--length",
        "3",
        "--kappa",
        "0",
        "--scene",
        "paper",
        "--obstacle",
        "0.8",
        "0",
        "0.2",
    ]
    code, err = cli(args, capsys)
    assert code == 2 and err.startswith("vine-mujoco shape: error: --obstacle 0.8 0 0.2: the"), err
    code, err = cli(
        ["shape", "--length", "3", "--kappa", "1", "--obstacle", "0", "0", "0.3"], capsys
    )
    assert code == 2 and "error: --obstacle 0 0 0.3 covers the base" in err, err
    preset = tmp_path / "p.yaml"
    preset.write_text(f"scenario: varying-goal\nscene: {bad}\ntimesteps: 100\n")
    code, err = cli(["train", "--preset", preset, "--out", tmp_path / "run"], capsys)
    assert code == 2 and f"scene {str(bad)!r}: obstacles[0]: the initial vine" in err, err
    assert not (tmp_path / "run").exists()
