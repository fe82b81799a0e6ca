import itertools

import numpy as np
import pytest

from vine_mujoco.config import PAPER_OBSTACLE
from vine_mujoco.config.task import NavConfig
from vine_mujoco.envs.nav import VineNavEnv
from vine_mujoco.reference.kinematics import planar_tip
from vine_mujoco.rl.planning import PlannerPolicy, PlanTable, cached_search, search

RATES = [(0.02, 0.0), (0.02, 0.1), (0.0, 0.1), (-0.02, 0.0), (-0.02, 0.1)]


def brute_force_fewest(goal, depth, s0=1.0, k0=0.01, d_max=0.1):
    """Fewest steps by enumerating every action sequence on the closed-form arc."""
    for n in range(depth + 1):
        for seq in itertools.product(RATES, repeat=n):
            s, k = s0, k0
            hit = False
            for dk, ds in seq:
                s, k = s + ds, k + dk
                if np.linalg.norm(planar_tip(s, k) - goal) < d_max:
                    hit = True
                    break
            if n == 0 and np.linalg.norm(planar_tip(s0, k0) - goal) < d_max:
                return 0
            if hit:
                return n
    return None


@pytest.fixture(scope="module")
def small_table():
    return search(NavConfig(backend="analytic"), max_steps=5)


def test_planner_matches_brute_force_enumeration_on_hand_made_goals(small_table):
    goals = [(1.3, 0.02), (1.2, 0.25), (1.45, -0.1), (1.0, 0.2), (1.55, 0.3), (2.5, 0.0)]
    for g in goals:
        assert small_table.fewest_steps(g) == brute_force_fewest(np.array(g), 5), g


def test_planner_lattice_node_count_and_depths_are_exact_without_obstacles(small_table):
    # depth d reaches s0 + 0.1 j (j <= d) and kappa0 + 0.02 i (|i| <= d): max(j, |i|) = d
    assert small_table.n_nodes == (2 * 5 + 1) * (5 + 1)
    j = np.rint((small_table.s - 1.0) / 0.1)
    i = np.rint((small_table.kappa - 0.01) / 0.02)
    np.testing.assert_array_equal(small_table.depth, np.maximum(j, np.abs(i)))
    arcs = zip(small_table.s, small_table.kappa, strict=True)
    np.testing.assert_allclose(small_table.tip, [planar_tip(s, k) for s, k in arcs])


def test_fixed_goal_fewest_steps_is_31():
    table = search(NavConfig(backend="analytic"), max_steps=40)
    assert table.fewest_steps((1.0, 3.0)) == 31
    assert table.fewest_steps((1.0, 3.0), max_steps=30) is None


def test_plans_replay_to_their_tips_with_an_obstacle_on_mujoco():
    start = {"s0": 2.0, "kappa0": 1.0, "obstacles": (PAPER_OBSTACLE,)}
    table = search(NavConfig(backend="mujoco", **start), max_steps=3)
    env = VineNavEnv(backend="mujoco", goal=(0, 0), **start)
    touching = 0
    for node in range(0, table.n_nodes, 3):
        _, info = env.reset(seed=0)
        for a in table.actions_to(node):
            _, _, _, _, info = env.step(a)
        np.testing.assert_allclose(info["tip"], table.tip[node], atol=1e-9)
        touching += bool(info["contacts"])
    assert touching > 0  # the paper's obstacle is touched on some of these paths


def test_planner_policy_reaches_goals_in_the_fewest_steps(small_table):
    goal = tuple(planar_tip(1.4, 0.09) + [0.0, 0.06])
    assert small_table.fewest_steps(goal) == 4
    env = VineNavEnv(backend="analytic", goal=goal)
    policy = PlannerPolicy(small_table)
    obs, _ = env.reset(seed=0)
    steps, terminated = 0, False
    while not terminated and steps < 10:
        obs, r, terminated, _, _ = env.step(policy(obs, env))
        steps += 1
    assert terminated and steps == 4


def test_cached_search_writes_once_and_reads_the_same_table(tmp_path):
    cfg = NavConfig(backend="analytic")
    a = cached_search(cfg, 4, tmp_path)
    files = list(tmp_path.glob("planner-*.npz"))
    assert len(files) == 1
    b = PlanTable.load(files[0])
    np.testing.assert_array_equal(a.tip, b.tip)
    np.testing.assert_array_equal(a.parent, b.parent)
    # another configuration gets another file
    cached_search(NavConfig(backend="analytic", curvature_rate=0.3), 4, tmp_path)
    assert len(list(tmp_path.glob("planner-*.npz"))) == 2


def test_search_rejects_a_bad_step_limit():
    with pytest.raises(ValueError, match="max_steps"):
        search(NavConfig(backend="analytic"), max_steps=0)
