"""The env at a base pose: the same task as at the default, carried by the pose.

Obstacles and a fixed goal are given in the world, moved with the pose; the sampling
ranges and random scenes are relative to the base; the observation stays in the vine's
frame, ``info``, ``backbone()`` and ``goal`` are in the world.
"""

import math

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from vine_mujoco.config import PAPER_OBSTACLE
from vine_mujoco.config.obstacles import BasePose, Obstacle, Wall
from vine_mujoco.config.scene import RandomScene, Scene, write_scene
from vine_mujoco.config.task import NavConfig
from vine_mujoco.core.frames import obstacles_to_world, to_world
from vine_mujoco.envs import VineNavEnv
from vine_mujoco.envs.goals import sample_goals
from vine_mujoco.envs.make import make_env
from vine_mujoco.reference.kinematics import planar_tip
from vine_mujoco.rl.planning import config_key, planner_config, search

POSE = BasePose(1.5, -2.0, 2.3)
SCENE = (PAPER_OBSTACLE, Obstacle(3.0, 0.05, 0.3), Wall(2.0, 1.2, 3.2, 2.2, 0.05))
GOAL = (1.6, 2.3)
# head-on into (3, 0.05): stalled at s = 2.651 m for five steps, then steered off into a slide
ACTIONS = [3] * 20 + [1] * 6 + [5] * 6 + [3] * 6


def world(points):
    return to_world(np.asarray(points, dtype=float), POSE)


def run(env, actions, options=None):
    obs, info = env.reset(seed=4, options=options)
    out = [(obs, 0.0, info)]
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append((obs, r, info))
        if term:
            break
    return out


@pytest.mark.parametrize("backend", ["mujoco", "analytic"])
def test_a_posed_env_with_moved_obstacles_and_goal_steps_as_the_default_env(backend):
    plain = VineNavEnv(backend=backend, obstacles=SCENE, goal=GOAL)
    posed = VineNavEnv(
        backend=backend,
        obstacles=obstacles_to_world(SCENE, POSE),
        goal=tuple(world(GOAL).tolist()),
        base=(POSE.x, POSE.y, POSE.heading),
    )
    assert posed.config.base == POSE
    a, b = run(plain, ACTIONS), run(posed, ACTIONS)
    assert len(a) == len(b) and any(i["blocked"] for _, _, i in a) and a[-1][2]["contacts"]
    for (oa, ra, ia), (ob, rb, ib) in zip(a, b, strict=True):
        np.testing.assert_allclose(ob, oa, atol=1e-5)  # the vine's frame (float32)
        assert rb == pytest.approx(ra, abs=1e-6)
        assert ib["blocked"] == ia["blocked"] and ib["settled"] == ia["settled"]
        assert ib["distance"] == pytest.approx(ia["distance"], abs=1e-7)
        np.testing.assert_allclose(ib["tip"], world(ia["tip"]), atol=1e-7)  # the world
        np.testing.assert_allclose(ib["goal"], world(ia["goal"]), atol=1e-9)
        assert [c["obstacle"] for c in ib["contacts"]] == [c["obstacle"] for c in ia["contacts"]]
        for ca, cb in zip(ia["contacts"], ib["contacts"], strict=True):
            np.testing.assert_allclose(cb["point"], world(ca["point"]), atol=1e-6)
    np.testing.assert_allclose(posed.backbone(), world(plain.backbone()), atol=1e-7)
    np.testing.assert_allclose(posed.backbone()[0], [POSE.x, POSE.y])
    np.testing.assert_allclose(posed.goal, world(GOAL))


def test_at_the_default_pose_nothing_is_moved():
    env = VineNavEnv(backend="analytic", obstacles=SCENE, goal=GOAL)
    env.reset(seed=0)
    assert env.config.base == BasePose() and env._vine_obstacles is env._obstacles
    assert env.goal.tolist() == list(GOAL)


def test_sampled_goals_and_random_scenes_are_drawn_relative_to_the_base():
    kw = {"backend": "analytic", "random_scene": RandomScene(circles=(2, 2), walls=(1, 1))}
    plain, posed = VineNavEnv(**kw), VineNavEnv(**kw, base=POSE)
    for seed in (0, 1):
        oa, ia = plain.reset(seed=seed)
        ob, ib = posed.reset(seed=seed)
        np.testing.assert_allclose(ob, oa, atol=1e-5)
        np.testing.assert_allclose(ib["goal"], world(ia["goal"]), atol=1e-9)
        np.testing.assert_allclose(ib["tip"], world(ia["tip"]), atol=1e-9)
        moved = obstacles_to_world(plain._obstacles, POSE)
        for o, p in zip(posed._obstacles, moved, strict=True):
            np.testing.assert_allclose(o.axis, p.axis, atol=1e-9)
    config = NavConfig(base=POSE)
    np.testing.assert_allclose(
        sample_goals(config, 5, 3), world(sample_goals(NavConfig(), 5, 3)), atol=1e-12
    )


@pytest.mark.parametrize("observation", ["paper", "scene", "surfaces", "goal"])
def test_the_env_checker_passes_at_a_pose(observation):
    config = NavConfig(
        backend="analytic",
        observation=observation,
        obstacles=obstacles_to_world(SCENE, POSE),
        base=POSE,
    )
    check_env(make_env(config), skip_render_check=True)


def test_a_scene_files_base_reaches_the_env(tmp_path):
    path = tmp_path / "posed.yaml"
    write_scene(path, Scene(obstacles_to_world(SCENE, POSE), base=POSE))
    env = VineNavEnv(scene=path, backend="analytic", goal=tuple(world(GOAL).tolist()))
    assert env.config.base == POSE
    _, info = env.reset(seed=0)
    np.testing.assert_allclose(info["tip"], world(planar_tip(1.0, 0.01)), atol=1e-9)  # Eq. 2
    with pytest.raises(ValueError, match="give base or a scene with a base, not both"):
        VineNavEnv(scene=path, base=(0.0, 1.0, 0.0))


def test_a_pose_is_refused_where_the_vine_frame_leaves_the_observations_bounds():
    with pytest.raises(ValueError, match="goal must lie within .* vine's frame"):
        VineNavEnv(base=(9.0, 9.0, 0.0), goal=(-9.5, -9.5))
    with pytest.raises(ValueError, match="covers the base"):
        VineNavEnv(base=POSE, obstacles=[(POSE.x, POSE.y + 0.2, 0.3)])
    with pytest.raises(ValueError, match="base must be"):
        NavConfig(base=(1.0, 2.0))


def test_the_planner_sees_the_pose():
    plain, posed = NavConfig(), NavConfig(base=POSE)
    assert config_key(posed, 4) != config_key(plain, 4)
    assert planner_config(posed).goal == (POSE.x, POSE.y)
    a, b = search(plain, 4), search(posed, 4)
    assert a.n_nodes == b.n_nodes
    np.testing.assert_allclose(b.tip, world(a.tip), atol=1e-9)


def test_rendering_at_a_pose_has_the_worlds_axes():
    def red(frame):
        r, g, b = (frame[..., i].astype(int) for i in range(3))
        return np.argwhere((r > 150) & (g < 110) & (b < 110))

    spans = []
    for base in (BasePose(), BasePose(0.0, 0.0, math.pi / 2)):
        env = make_env(NavConfig(backend="analytic", base=base), render_mode="rgb_array")
        env.reset(seed=0)
        for _ in range(15):
            env.step(3)  # straight on, 2.5 m
        rows, cols = red(env.render()).T
        env.close()
        spans.append((np.ptp(rows), np.ptp(cols)))
    (rows0, cols0), (rows1, cols1) = spans
    assert cols0 > 4 * rows0  # along the image's x: the world's +x
    assert rows1 > 4 * cols1  # heading +y: up the image


@pytest.mark.parametrize("backend", ["mujoco", "analytic"])
def test_a_shipped_agent_reaches_the_same_goals_at_a_pose(backend):
    from vine_mujoco.envs.episodes import run_episode
    from vine_mujoco.rl.policies import make_policy

    goals = [(1.6, 2.3), (3.0, -1.0), (2.2, 3.4)]
    plain = VineNavEnv(backend=backend, obstacles=(PAPER_OBSTACLE,))
    posed = VineNavEnv(
        backend=backend, obstacles=obstacles_to_world((PAPER_OBSTACLE,), POSE), base=POSE
    )
    policy = make_policy("obstacle", 0, env=plain)
    runs = []
    for env, pose in ((plain, BasePose()), (posed, POSE)):
        runs.append([run_episode(env, policy, to_world(np.array(g), pose), 0, 60) for g in goals])
    assert sum(r["success"] for r in runs[0]) >= 2  # the agent does reach goals here
    for a, b in zip(*runs, strict=True):
        assert (b["success"], b["steps"], b["actions"]) == (a["success"], a["steps"], a["actions"])
        assert b["final_distance_m"] == pytest.approx(a["final_distance_m"], abs=1e-6)


def test_a_presets_scene_with_a_base_poses_the_training_task(tmp_path):
    from vine_mujoco.rl.presets import preset_from_mapping
    from vine_mujoco.rl.resolve import task_config
    from vine_mujoco.rl.rundir import base_doc

    path = tmp_path / "posed.yaml"
    write_scene(path, Scene(obstacles_to_world((PAPER_OBSTACLE,), POSE), base=POSE))
    cfg = preset_from_mapping({"scenario": "obstacle", "scene": str(path)})
    assert cfg.base == POSE and task_config(cfg).base == POSE
    assert base_doc(cfg) == [POSE.x, POSE.y, POSE.heading]
    # without a scene the env section may pose the task; with a scene's base, not both
    plain = preset_from_mapping({"scenario": "varying-goal", "env": {"base": [1.0, 2.0, 0.5]}})
    assert task_config(plain).base == BasePose(1.0, 2.0, 0.5)
    with pytest.raises(ValueError, match="env.base: the scene .* sets the base"):
        preset_from_mapping(
            {"scenario": "obstacle", "scene": str(path), "env": {"base": [1.0, 2.0, 0.5]}}
        )


def test_commands_that_take_no_pose_refuse_a_posed_scene(tmp_path, capsys):
    from helpers import cli

    path = tmp_path / "posed.yaml"
    write_scene(path, Scene(obstacles_to_world((PAPER_OBSTACLE,), POSE), base=POSE))
    code, err = cli(["shape", "--length", "2", "--kappa", "0.5", "--scene", path], capsys)
    assert code == 2 and "shape takes no base pose" in err and len(err.splitlines()) == 1
    code, err = cli(["bench", "--scene", path], capsys)
    assert code == 2 and "bench takes no base pose" in err
    listing = tmp_path / "list.yaml"
    listing.write_text(f"scenes:\n  - {path}\n")
    code, err = cli(["evaluate", "--policy", "random", "--scenes", listing], capsys)
    assert code == 2 and "a scene list takes scenes without a base pose" in err


def test_evaluation_at_a_pose_matches_the_default(tmp_path):
    from vine_mujoco.rl.evaluate import evaluate, goal_grid

    goals = np.array([[1.5, 0.4], [1.2, -0.3], [1.45, 0.2]])
    kw = {"scenario": None, "max_steps": 6, "cache_dir": tmp_path, "progress": False}
    obstacles = (Obstacle(1.3, 1.0, 0.3),)
    a = evaluate("greedy", obstacles=obstacles, goals=goals, **kw)
    b = evaluate(
        "greedy", obstacles=obstacles_to_world(obstacles, POSE), goals=world(goals), base=POSE, **kw
    )
    assert b["base"] == [POSE.x, POSE.y, POSE.heading] and "base" not in a
    assert b["planner_nodes"] == a["planner_nodes"] and a["planner"]["success_rate"] > 0
    for key in ("policy", "planner"):
        assert b[key]["success_rate"] == a[key]["success_rate"]
        assert b[key]["steps"] == a[key]["steps"]
    for ea, eb in zip(a["episodes"], b["episodes"], strict=True):
        assert eb["actions"] == ea["actions"]
        np.testing.assert_allclose(eb["goal"], world(ea["goal"]), atol=1e-9)
    grid = goal_grid(1.0, (), (POSE.x, POSE.y, POSE.heading))
    np.testing.assert_allclose(grid, world(goal_grid(1.0)), atol=1e-4)  # rounded to 0.1 mm
