import json

import gymnasium as gym
import imageio.v2 as imageio
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from helpers import cli

from vine_mujoco.cli import main
from vine_mujoco.config.obstacles3d import BasePose3D, Box, Cylinder, Sphere
from vine_mujoco.config.scene3d import Scene3D, write_scene3d
from vine_mujoco.envs import ENV3D_ID, VineNav3DEnv, VineNavEnv
from vine_mujoco.envs.rendering3d import MARGIN, obstacle_corners, shadow_size
from vine_mujoco.rl.policies3d import greedy_policy3d, make_policy3d, policy3d_env_options

GOAL = (2.5, 1.5, 0.5)
BALL = Sphere(2.0, -0.2, 0.0, 0.35)
POST = Cylinder(1.6, 0.6, -1.0, 1.6, 0.6, 1.0, 0.25)
CRATE = Box(2.6, -1.0, -0.3, 0.3, 0.2, 0.4, 0.6)
GROW = 9  # straight on, growing
GROW_UP_LEFT = 1  # dk1 +, dk2 +, growing


def vine_pixels(frame):
    r, g, b = (frame[..., i].astype(int) for i in range(3))
    return (r > 140) & (g < 110) & (b < 100)


def obstacle_pixels(frame):
    r, g, b = (frame[..., i].astype(int) for i in range(3))
    return (b > 90) & (b > r + 40) & (b > g + 20)


def env3d(backend="mujoco", obstacles=(), **kw):
    kw = {"width": 96, "height": 72, "goal": GOAL, **kw}
    return VineNav3DEnv(render_mode="rgb_array", backend=backend, obstacles=obstacles, **kw)


@pytest.mark.parametrize("backend", ["mujoco", "analytic"])
def test_frames_have_the_requested_shape_and_change_as_the_vine_grows(backend):
    env = env3d(backend, (BALL, POST, CRATE))
    env.reset(seed=0)
    first = env.render()
    assert first.shape == (72, 96, 3) and first.dtype == np.uint8
    assert len(np.unique(first.reshape(-1, 3), axis=0)) > 50  # not one colour
    assert vine_pixels(first).sum() > 0 and obstacle_pixels(first).sum() > 0
    for _ in range(5):
        env.step(GROW)
    grown = env.render()
    assert grown.shape == first.shape
    assert np.any(grown != first, axis=2).mean() > 0.002
    assert vine_pixels(grown).sum() > 1.2 * vine_pixels(first).sum()  # 1.5 m of vine, not 1
    env.close()


@pytest.mark.parametrize("backend", ["mujoco", "analytic"])
def test_frames_differ_between_obstacle_scenes(backend):
    frames = []
    for obstacles in ((), (BALL,), (CRATE,)):
        env = env3d(backend, obstacles)
        env.reset(seed=0)
        env.step(GROW)
        frames.append(env.render().astype(int))
        env.close()
    assert obstacle_pixels(frames[0].astype(np.uint8)).sum() == 0  # nothing blue but obstacles
    assert obstacle_pixels(frames[1].astype(np.uint8)).sum() > 20
    for i, j in ((0, 1), (0, 2), (1, 2)):
        assert np.any(frames[i] != frames[j], axis=2).mean() > 0.01, (i, j)


def test_both_backends_draw_the_same_free_vine():
    frames = []
    for backend in ("mujoco", "analytic"):
        env = env3d(backend)
        env.reset(seed=0)
        for a in (GROW_UP_LEFT, GROW, GROW_UP_LEFT, GROW):
            env.step(a)
        frames.append(env.render().astype(int))
        env.close()
    # the free backbones agree to under 1 mm: the same frame, but for a few edge pixels
    assert np.any(np.abs(frames[0] - frames[1]) > 40, axis=2).mean() < 0.005


def test_the_camera_keeps_the_growing_vine_and_the_scene_in_view():
    env = env3d("mujoco", (BALL, POST), width=120, height=90)
    env.reset(seed=0)
    for k in range(25):
        frame = env.render()
        r = env._renderer
        pts = env.sim.points()
        interest = np.vstack([pts, *(obstacle_corners(o) for o in (BALL, POST)), GOAL])
        # every point of interest fits within MARGIN of the field of view
        assert r.fit_distance(r.camera.lookat.copy(), interest) <= r.camera.distance + 1e-9
        edge = vine_pixels(frame)
        assert not (edge[0].any() or edge[-1].any() or edge[:, 0].any() or edge[:, -1].any())
        env.step(GROW_UP_LEFT if k % 3 else GROW)
    assert env.sim.length > 3.0 and vine_pixels(frame).sum() > 30
    assert 0.5 < MARGIN < 1.0
    env.close()


def test_a_turned_base_is_drawn_and_framed():
    base = BasePose3D(1.0, -1.0, 0.5, (0.0, 1.0, 0.3))
    env = VineNav3DEnv(render_mode="rgb_array", width=64, height=48, base=base)
    env.reset(seed=3)
    env.step(GROW)
    frame = env.render()
    assert frame.shape == (48, 64, 3) and vine_pixels(frame).sum() > 0
    env.close()


def test_the_shadow_map_grows_with_the_frame():
    frames = ((32, 24), (96, 72), (400, 300), (640, 480), (1280, 960))
    sizes = [shadow_size(w, h) for w, h in frames]
    assert sizes == [256, 256, 1024, 2048, 2048]


def test_render_checks_its_mode_and_the_reset():
    env = VineNav3DEnv()
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="without a render_mode"):
        assert env.render() is None
    fresh = VineNav3DEnv(render_mode="rgb_array", width=32, height=24)
    with pytest.raises(gym.error.ResetNeeded):
        fresh.render()
    assert VineNav3DEnv.metadata == {"render_modes": ["rgb_array"], "render_fps": 10}


def test_gymnasium_checks_the_rendering_env():
    env = gym.make(ENV3D_ID, render_mode="rgb_array", width=32, height=24, obstacles=(BALL,))
    check_env(env.unwrapped)


def test_peek_distance_keeps_the_state_and_greedy_closes_in():
    env = env3d("mujoco", (BALL,))
    env.reset(seed=0)
    peeked = env.peek_distance(GROW_UP_LEFT)
    _, _, _, _, info = env.step(GROW_UP_LEFT)
    assert info["distance"] == pytest.approx(peeked, abs=1e-9)
    twin = env3d("mujoco", (BALL,))
    twin.reset(seed=0)
    twin.step(GROW_UP_LEFT)
    assert np.allclose(twin.sim.points(), env.sim.points(), atol=1e-9)
    act, obs, start = greedy_policy3d(), None, info["distance"]
    for _ in range(8):
        obs, _, _, _, info = env.step(act(obs, env))
    assert info["distance"] < start - 0.5


# --- the CLI ---------------------------------------------------------------------------


def scene_file(tmp_path):
    return write_scene3d(tmp_path / "s3.yaml", Scene3D((BALL, CRATE)))


@pytest.mark.parametrize("backend", ["mujoco", "analytic"])
def test_render_3d_cli_writes_a_gif_of_the_requested_size(tmp_path, capsys, backend):
    out = tmp_path / "v.gif"
    args = ["render", "--3d", "--policy", "random", "--scene", scene_file(tmp_path)]
    args += ["--goal", *GOAL, "--max-steps", 3, "--width", 64, "--height", 48]
    args += ["--backend", backend, "--out", out, "--no-progress"]
    assert main([str(a) for a in args]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["video"] == str(out) and doc["episodes"][0]["steps"] == 3
    assert doc["episodes"][0]["goal"] == pytest.approx(list(GOAL))
    frames = imageio.mimread(out)
    assert len(frames) >= 2 and frames[0].shape[:2] == (48, 64)
    assert any(np.any(f != frames[0]) for f in frames[1:])


def test_render_3d_cli_writes_the_last_frame_as_a_png(tmp_path, capsys):
    out = tmp_path / "v.png"
    args = ["render", "--3d", "--policy", "greedy", "--random-scene", "--seed", 2]
    args += ["--max-steps", 2, "--width", 48, "--height", 32, "--out", out, "--no-progress"]
    assert main([str(a) for a in args]) == 0
    assert imageio.imread(out).shape[:2] == (32, 48)


def test_render_3d_cli_refuses_bad_input_in_one_line(tmp_path, capsys):
    planar = tmp_path / "p.yaml"
    planar.write_text("obstacles:\n  - [1.5, 0.5, 0.3]\n")
    spatial = scene_file(tmp_path)
    out = ["--out", tmp_path / "x.gif", "--no-progress"]
    for args, message in (
        (["--3d", "--obstacle", 1, 2, 0.3], "--3d: --obstacle is not allowed with it"),
        (["--3d", "--scenes", 2], "--3d: --scenes is not allowed with it"),
        (["--3d", "--walled"], "--3d: --walled is not allowed with it"),
        (["--3d", "--scene", planar], "a planar scene"),
        (["--3d", "--scene", "paper"], "a planar scene"),
        (["--scene", spatial], "a 3D scene file (dimension: 3); run render --3d"),
        (["--random-scene"], "--random-scene: only with --3d"),
        (["--3d", "--random-scene", "--scene", spatial], "--scene is not allowed"),
        (["--3d", "--goal", 1, 2], "with --3d give X Y Z"),
        (["--goal", 1, 2, 3], "give X Y"),
        (["--3d", "--random-scene", "--policy", "planner"], "the planner needs fixed obstacles"),
        (["--scenario", "3d-obstacle"], "--scenario: only with --3d"),
        (["--3d", "--scenario", "3d-obstacle", "--scene", spatial], "--scene is not allowed"),
        (["--3d", "--policy", "obstacle"], "is a planar shipped agent"),
        (["--3d", "--policy", tmp_path / "none.zip"], "does not exist"),
        (["--3d", "--out", tmp_path / "x.avi"], "--out must end in one of"),
        (["--3d", "--width", 8], "width must be an integer"),
        (["--3d", "--success-radius", -1], "--success-radius must be > 0"),
        (["--3d", "--goal", 30, 0, 0], "goal must lie within"),
    ):
        argv = ["render", *args] + ([] if "--out" in args else out)
        code, err = cli(argv, capsys)
        assert code == 2 and len(err.strip().splitlines()) == 1, (args, err)
        assert message in err, (args, err)
    assert not (tmp_path / "x.gif").exists()


def test_render_3d_cli_runs_a_saved_sb3_model(tmp_path, capsys):
    from stable_baselines3 import DQN

    model = DQN("MlpPolicy", VineNav3DEnv(), learning_starts=10_000, seed=0)
    model.save(tmp_path / "m.zip")
    out = tmp_path / "m.gif"
    args = ["render", "--3d", "--policy", tmp_path / "m.zip", "--max-steps", 2]
    args += ["--width", 32, "--height", 24, "--out", out, "--no-progress"]
    assert main([str(a) for a in args]) == 0
    assert len(imageio.mimread(out)) >= 2
    two = DQN("MlpPolicy", VineNav3DEnv(surfaces=2), learning_starts=10_000, seed=0)
    two.save(tmp_path / "two.zip")  # acts in the env of its own spaces
    options = policy3d_env_options(str(tmp_path / "two.zip"))
    assert options == {"action_space": "discrete", "surfaces": 2}
    planar = DQN("MlpPolicy", VineNavEnv(), learning_starts=10_000, seed=0)
    planar.save(tmp_path / "planar.zip")
    code, err = cli([*args[:3], tmp_path / "planar.zip", "--out", out], capsys)
    assert code == 2 and "was not trained on VineNav3D" in err
    with pytest.raises(ValueError, match="was trained for"):
        make_policy3d(str(tmp_path / "two.zip"), 0, VineNav3DEnv())
