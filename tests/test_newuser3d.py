"""The 3D commands' small fixes after a new user's trial: early checks, names, messages."""

import json
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import pytest

import vine_mujoco  # noqa: F401  (registers the ids)
from vine_mujoco.cli import main
from vine_mujoco.cli.common import hint_3d_agent
from vine_mujoco.cli.render3d import OUT_SUFFIXES3D
from vine_mujoco.config.obstacles3d import Sphere
from vine_mujoco.config.scene3d import SHIPPED_SCENES3D, Scene3D, load_scene3d, write_scene3d
from vine_mujoco.envs import ENV3D_ID, VineNav3DEnv
from vine_mujoco.envs.nav3d import NO_HUMAN_MODE
from vine_mujoco.report.video3d import OUTPUT_SUFFIXES3D

ROOT = Path(__file__).resolve().parents[1]

PROBE = """
import sys
from vine_mujoco.cli import main
code = main(sys.argv[1:])
heavy = sorted(m for m in ("torch", "stable_baselines3") if m in sys.modules)
print(code, heavy)
"""


@pytest.mark.parametrize(
    "args, message",
    [
        (["--width", "5000"], "width must be an integer in [16, 1280]"),
        (["--3d", "--width", "5000"], "width must be an integer in [16, 1280]"),
        (["--success-radius", "-1"], "--success-radius must be > 0"),
        (["--3d", "--success-radius", "-1"], "--success-radius must be > 0"),
    ],
    ids=str,
)
def test_render_refuses_bad_values_before_importing_torch(tmp_path, args, message):
    out = tmp_path / ("x.png" if "--3d" in args else "x.mp4")
    res = subprocess.run(
        [sys.executable, "-c", PROBE, "render", *args, "--out", str(out), "--no-progress"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
        cwd=ROOT,
    )
    assert res.stdout.split("\n")[0] == "2 []", res.stdout + res.stderr
    assert message in res.stderr and len(res.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_the_docs_3d_scene_ships_by_name():
    assert "vine3d" in SHIPPED_SCENES3D
    shipped = load_scene3d("vine3d")
    assert shipped == load_scene3d(ROOT / "media" / "vine3d_scene.yaml")
    assert len(shipped.obstacles) == 4
    assert VineNav3DEnv(scene="vine3d").config.obstacles == shipped.obstacles


def test_a_shipped_3d_scene_is_refused_by_the_planar_render_and_unknown_names_listed(capsys):
    assert main(["render", "--scene", "vine3d", "--no-progress"]) == 2
    assert "a 3D scene file (dimension: 3); run render --3d" in capsys.readouterr().err
    assert main(["render", "--3d", "--scene", "nope", "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "'vine3d'" in err and "no such scene" in err


@pytest.mark.parametrize(
    "sphere, message",
    [
        (Sphere(0.0, 0.0, 0.0, 0.3), "obstacles[0] covers the base"),
        (Sphere(11.0, 0.0, 0.0, 0.3), "obstacles[0] centre must lie within |x|, |y|, |z| <= 10"),
    ],
    ids=["base", "bound"],
)
def test_a_scene_files_obstacle_errors_start_with_the_file(tmp_path, capsys, sphere, message):
    path = write_scene3d(tmp_path / "bad.yaml", Scene3D((sphere,)))
    with pytest.raises(ValueError) as err:
        VineNav3DEnv(scene=path)
    assert str(err.value).startswith(f"{path}: {message}")
    out = tmp_path / "x.png"
    assert main(["render", "--3d", "--scene", str(path), "--out", str(out)]) == 2
    assert f"{path}: {message}" in capsys.readouterr().err


def test_the_hint_names_3d_agents_only():
    for space in ("Discrete(26)", "Box(-1.0, 1.0, (3,), float32)"):
        with pytest.raises(ValueError, match=r"trained on VineNav3D\? add --3d"), hint_3d_agent():
            raise ValueError(f"model 'm.zip' acts in {space}, but the env's action space is X")
    with pytest.raises(ValueError) as err, hint_3d_agent():
        raise ValueError("model 'm.zip' acts in Discrete(5), but the env's action space is X")
    assert "VineNav3D" not in str(err.value)


def test_a_3d_agent_in_the_planar_render_is_told_to_add_3d(tmp_path, capsys):
    from stable_baselines3 import DQN

    path = tmp_path / "dqn3d.zip"
    DQN("MlpPolicy", VineNav3DEnv(), learning_starts=10, seed=0).save(path)
    assert main(["render", "--policy", str(path), "--out", str(tmp_path / "x.mp4")]) == 2
    err = capsys.readouterr().err
    assert "Discrete(26)" in err and "trained on VineNav3D? add --3d" in err
    args = ["evaluate", "--model", str(path), "--goal", "1.5", "0.5", "--max-steps", "5"]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "Discrete(26)" in err and "trained on VineNav3D? give a 3d- scenario" in err


def test_a_shipped_3d_agent_in_the_planar_render_is_named_before_it_loads(tmp_path, capsys):
    import vine_mujoco.rl.evaluate as evaluate_module

    def no_load(*args, **kwargs):
        raise AssertionError("the policy was resolved before the agent's name was checked")

    out = tmp_path / "x.mp4"
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(evaluate_module, "resolve_policy", no_load)
        assert main(["render", "--policy", "3d-obstacle", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(
        "vine-mujoco render: error: --policy: '3d-obstacle' is a 3D shipped agent; add"
    )
    assert "--3d" in err and len(err.strip().splitlines()) == 1 and not out.exists()


def test_human_render_mode_gets_the_envs_own_error():
    with pytest.raises(ValueError) as err:
        gym.make(ENV3D_ID, render_mode="human")
    assert str(err.value) == NO_HUMAN_MODE and "\n" not in NO_HUMAN_MODE
    env = gym.make(ENV3D_ID, render_mode="rgb_array", width=32, height=24)
    env.reset(seed=0)
    assert env.render().shape == (24, 32, 3)


def test_a_still_is_an_image_and_a_video_a_video(tmp_path, capsys):
    assert OUT_SUFFIXES3D == OUTPUT_SUFFIXES3D
    common = ["render", "--3d", "--policy", "random", "--max-steps", "1", "--no-progress"]
    common += ["--width", "32", "--height", "24"]
    for name, key in (("x.png", "image"), ("x.gif", "video")):
        out = tmp_path / name
        assert main([*common, "--out", str(out)]) == 0
        doc = json.loads(capsys.readouterr().out)
        assert doc[key] == str(out) and len(doc) == 2
