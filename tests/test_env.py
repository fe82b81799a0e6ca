import ast
import re
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import vine_mujoco  # noqa: F401  (registers the environment)
from vine_mujoco.config import PAPER_OBSTACLE
from vine_mujoco.envs import ENV_ID, GOAL_ENV_ID, VineNavEnv
from vine_mujoco.envs.goals import goal_reachable
from vine_mujoco.reference.kinematics import planar_tip

BACKENDS = ["mujoco", "analytic"]


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("obstacles", [(), (PAPER_OBSTACLE,)])
def test_gymnasium_and_sb3_checkers_pass(backend, obstacles):
    env = VineNavEnv(backend=backend, obstacles=obstacles)
    check_env(env, skip_render_check=True)
    sb3_check_env(VineNavEnv(backend=backend, obstacles=obstacles))


def test_registered_env_truncates_after_100_steps():
    env = gym.make(ENV_ID, backend="analytic", goal=(4.0, -4.0))
    env.reset(seed=0)
    for k in range(100):
        _, _, terminated, truncated, _ = env.step(2)
        assert not terminated
        assert truncated == (k == 99)


@pytest.mark.parametrize("env_id", [ENV_ID, GOAL_ENV_ID])
def test_the_registered_v2_ids_make_envs_that_pass_both_checkers(env_id):
    assert env_id.endswith("-v2")
    env = gym.make(env_id, backend="analytic")
    assert env.spec.max_episode_steps == 100
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(gym.make(env_id, backend="analytic").unwrapped)


@pytest.mark.filterwarnings("ignore:.*out of date:DeprecationWarning")  # Gymnasium's own hint
@pytest.mark.parametrize(
    "old, new",
    [
        ("vine_mujoco/VineNav-v0", ENV_ID),
        ("vine_mujoco/VineNavGoal-v0", GOAL_ENV_ID),
        ("vine_mujoco/VineNav-v1", ENV_ID),
        ("vine_mujoco/VineNavGoal-v1", GOAL_ENV_ID),
    ],
)
def test_the_retired_ids_refuse_in_one_line_naming_v2(old, new):
    with pytest.raises(gym.error.DeprecatedEnv) as err:
        gym.make(old, backend="analytic", goal=(1.0, 1.0))
    message = str(err.value)
    assert "\n" not in message and message.startswith(f"{old} is retired: ")
    assert new.endswith("-v2") and f"use {new}, which names the dynamics of 0.15 on" in message


def test_a_scene_files_obstacle_across_the_start_vine_is_refused_naming_the_file(tmp_path):
    path = tmp_path / "my.yaml"
    path.write_text("obstacles:\n  - circle: [0.5, 0.0, 0.1]\n")
    clash = r"obstacles\[0\]: the initial vine \(length 1.0 m, kappa 0.01 1/m\) intersects it"
    named = f"^scene '{re.escape(str(path))}': {clash}"
    for backend in BACKENDS:
        for scene in (str(path), path):
            with pytest.raises(ValueError, match=named) as err:
                VineNavEnv(backend=backend, scene=scene)
            assert "\n" not in str(err.value)
    with pytest.raises(ValueError, match=r"^scene 'paper': obstacles\[0\]: the initial vine"):
        VineNavEnv(scene="paper", s0=3.0, kappa0=0.8)  # a shipped scene, by name
    with pytest.raises(ValueError, match=f"^{clash}"):  # no file to name
        VineNavEnv(obstacles=[(0.5, 0.0, 0.1)])


def rollout(env, seed, steps=60):
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    out = [obs]
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(int(rng.integers(6)))
        out.append(np.append(obs, r))
        if term:
            break
    return out


@pytest.mark.parametrize("backend", BACKENDS)
def test_same_seed_gives_the_same_trajectory(backend):
    kw = dict(backend=backend, obstacles=(PAPER_OBSTACLE,), goal_change_prob=0.1)
    a = rollout(VineNavEnv(**kw), seed=3)
    b = rollout(VineNavEnv(**kw), seed=3)
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)


def test_backends_agree_without_obstacles():
    a = rollout(VineNavEnv(backend="mujoco"), seed=5, steps=80)
    b = rollout(VineNavEnv(backend="analytic"), seed=5, steps=80)
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_allclose(x[:8], y[:8], atol=1e-6)  # state and goal: identical
        assert abs(x[8] - y[8]) < 2e-3  # distance: MuJoCo's O(delta^2) discretisation


def test_reward_formula_and_terms_sum_exactly():
    env = VineNavEnv(backend="analytic", goal=(3.0, 2.0))
    env.reset(seed=0)
    for a in [3, 1, 0, 5, 2]:
        obs, r, term, _, info = env.step(a)
        d = info["distance"]
        assert obs[8] == pytest.approx(d, rel=1e-6)
        assert r == pytest.approx(1.0 - np.log1p(d) / np.log1p(0.1), abs=1e-12)
        assert r == info["reward_goal"] + info["reward_distance"]
        assert not term and not info["is_success"]


def test_episode_terminates_with_the_success_reward_inside_d_max():
    goal = planar_tip(1.1, 0.01) + [0.05, 0.0]
    env = VineNavEnv(backend="mujoco", goal=tuple(goal))
    env.reset(seed=0)
    _, r, term, trunc, info = env.step(3)  # grow straight by 0.1 m
    assert term and not trunc
    assert info["is_success"] and info["distance"] < 0.1
    assert r == 1000.0 == info["reward_goal"] and info["reward_distance"] == 0.0


@pytest.mark.parametrize("backend", BACKENDS)
def test_paper_fixed_goal_is_reachable_within_38_steps(backend):
    env = VineNavEnv(backend=backend, goal=(1.0, 3.0))
    env.reset(seed=0)
    actions = [1] * 30 + [3]  # grow while bending left, then grow once more
    steps = 0
    for a in actions:
        _, r, term, _, info = env.step(a)
        steps += 1
        if term:
            break
    assert term and steps <= 38, info["distance"]


def test_growth_is_irreversible_and_stops_at_s_max():
    env = VineNavEnv(backend="analytic", goal=(4.0, 4.0))
    obs, _ = env.reset(seed=0)
    lengths = [obs[0]]
    for _ in range(45):
        obs, *_ = env.step(3)
        lengths.append(obs[0])
    assert np.all(np.diff(lengths) >= 0)
    assert lengths[-1] == pytest.approx(5.0)
    assert obs[2] == 0.0  # no material left: the growth action grows nothing
    obs, *_ = env.step(0)
    assert obs[0] == pytest.approx(5.0)


def test_goal_changes_with_the_configured_probability():
    env = VineNavEnv(backend="analytic", goal_change_prob=0.1)
    env.reset(seed=11)
    changes = 0
    for _ in range(3000):
        _, _, term, _, info = env.step(2)
        changes += info["goal_changed"]
        if term:
            env.reset()
    assert 0.085 < changes / 3000 < 0.115


def test_reset_options_set_goal_and_obstacles_for_one_episode():
    env = VineNavEnv(backend="analytic")
    obs, info = env.reset(seed=0, options={"goal": (2.0, 1.0), "obstacles": [(1.0, 2.0, 0.5)]})
    assert tuple(obs[4:8]) == (2.0, 1.0, 1.0, 2.0)
    obs, _ = env.reset(seed=0)
    assert tuple(obs[6:8]) == (0.0, 0.0)  # no obstacle in the configuration


def test_reachable_goal_sampling_avoids_obstacles_and_unreachable_goals():
    env = VineNavEnv(backend="analytic", obstacles=(PAPER_OBSTACLE,), reachable_goals_only=True)
    for seed in range(50):
        obs, _ = env.reset(seed=seed)
        x, y = obs[4:6]
        assert np.hypot(x - 1.0, y - 2.0) > 0.5 + 0.05  # outside the safe circle
        assert goal_reachable(float(x), float(y), env.config)


def test_reachable_goals_are_those_an_arc_tip_gets_within_d_max_of():
    from scipy.spatial import cKDTree

    env = VineNavEnv(backend="analytic")
    c = env.config
    # every arc tip on a fine (s, kappa) grid (Eq. 1-2), loops included
    s, k = np.meshgrid(np.linspace(c.s0, c.s_max, 1601), np.linspace(-2.0, 2.0, 1601))
    s, k = s.ravel(), k.ravel()
    kk = np.where(np.abs(k) < 1e-12, 1e-12, k)
    tips = np.column_stack([np.sin(kk * s) / kk, (1.0 - np.cos(kk * s)) / kk])
    goals = np.random.default_rng(3).uniform((0.0, -4.0), (4.0, 4.0), size=(400, 2))
    nearest, _ = cKDTree(tips).query(goals)
    decided = np.abs(nearest - c.d_max) > 0.005  # leave out goals on the boundary
    labels = np.array([goal_reachable(float(x), float(y), c) for x, y in goals])
    np.testing.assert_array_equal(labels[decided], (nearest < c.d_max)[decided])
    assert decided.mean() > 0.95
    # goals near the base need a loop: the first pass is shorter than s0 = 1 m
    assert goal_reachable(0.46, 0.49, c) and goal_reachable(0.50, -0.56, c)


@pytest.mark.parametrize("action", [6, -1, 1.5, "a", np.array([1, 2])])
def test_bad_actions_raise(action):
    env = VineNavEnv(backend="analytic")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(action)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"obstacles": [(1.0, 2.0, -0.5)]}, "radius"),
        ({"goal": (float("nan"), 1.0)}, "goal x"),
        ({"obstacles": [(0.2, 0.0, 0.5)]}, "covers the base"),
        ({"obstacles": [(float("nan"), 2.0, 0.5)]}, "obstacle x"),
        ({"s0": 6.0}, "s0"),
        ({"backend": "bullet"}, "backend"),
        ({"goal_change_prob": 1.5}, "goal_change_prob"),
        ({"speed": 3}, "unknown"),
    ],
)
def test_bad_configuration_raises(kwargs, match):
    with pytest.raises(ValueError, match=match):
        VineNavEnv(**kwargs)


def test_bad_reset_options_raise():
    env = VineNavEnv(backend="analytic")
    with pytest.raises(ValueError, match="goal"):
        env.reset(options={"goal": (1.0, float("inf"))})
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"goals": (1.0, 1.0)})


def test_both_backends_report_contacts_with_the_same_keys():
    keys = {}
    for backend in BACKENDS:
        env = VineNavEnv(backend=backend, obstacles=(PAPER_OBSTACLE,), goal=(4.0, 4.0))
        env.reset(seed=0)
        for _ in range(40):  # bend left and grow into the paper's obstacle
            *_, info = env.step(1)
            if info["contacts"]:
                break
        assert info["contacts"], backend
        keys[backend] = {frozenset(c) for c in info["contacts"]}
        for c in info["contacts"]:
            assert c["obstacle"] == 0 and abs(c["distance_m"]) < 2e-3
    assert keys["mujoco"] == keys["analytic"]


@pytest.mark.parametrize("backend", BACKENDS)
def test_backbone_gives_the_segment_ends_base_first_on_both_backends(backend):
    env = VineNavEnv(backend=backend, obstacles=(PAPER_OBSTACLE,), goal=(4.0, 4.0))
    env.reset(seed=0)
    for _ in range(25):  # into contact with the paper's obstacle
        *_, info = env.step(1)
    pts = env.backbone()
    n = int(np.ceil(env.length / env.config.vine.segment_length - 1e-9))
    assert pts.shape == (n + 1, 2)
    np.testing.assert_allclose(pts[0], [0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(pts[-1], info["tip"], atol=1e-9)
    assert info["settled"] is True
    steps = np.hypot(*np.diff(pts, axis=0).T)
    assert np.all(steps <= env.config.vine.segment_length + 1e-9)


def test_the_env_modules_import_the_package_at_their_tops_only():
    """No import of vine_mujoco inside a function of vine_mujoco/envs/ (none hides a cycle)."""
    folder = Path(vine_mujoco.__file__).parent / "envs"
    deferred = []
    for path in sorted(folder.glob("*.py")):
        for fn in ast.walk(ast.parse(path.read_text())):
            if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                for node in ast.walk(fn):
                    if isinstance(node, ast.ImportFrom) and (node.module or "").startswith(
                        "vine_mujoco"
                    ):
                        deferred.append(f"{path.name}:{node.lineno}")
                    elif isinstance(node, ast.Import) and any(
                        a.name.startswith("vine_mujoco") for a in node.names
                    ):
                        deferred.append(f"{path.name}:{node.lineno}")
    assert deferred == []
