"""The 3D lattice planner: closed form against simulation, replays, the planar planner."""

import warnings

import numpy as np
import pytest

from vine_mujoco.config.obstacles3d import Sphere
from vine_mujoco.config.task import NavConfig
from vine_mujoco.config.task3d import Nav3DConfig
from vine_mujoco.reference.kinematics3d import arc_points
from vine_mujoco.rl.lattice3d import HOLD3D, fewest_moves, free_tips3d, move_of
from vine_mujoco.rl.planning import search
from vine_mujoco.rl.planning3d import (
    PlannerPolicy3D,
    cache_path3d,
    cached_search3d,
    make_env3d,
    search3d,
)

# a sphere the vine meets within two steps of the start (its safe zone 0.1 m ahead)
NEAR = Nav3DConfig(s0=1.9, obstacles=(Sphere(2.25, 0.0, 0.0, 0.2),))


def _rows(table):
    """Row order by (s, k1, k2): tables of one lattice compared node for node."""
    return np.lexsort((table.k[:, 1], table.k[:, 0], table.s))


def _indices(table):
    """Lattice indices (m, i, j) of the nodes (ds 0.1 m, dk 0.01 1/m, k0 = (0.01, 0))."""
    idx = np.stack([(table.s - 1.0) / 0.1, (table.k[:, 0] - 0.01) / 0.01, table.k[:, 1] / 0.01])
    return idx.round().astype(int)


def test_free_closed_form_search_equals_simulated_search():
    c = Nav3DConfig()
    closed = search3d(c, 3)
    simulated = search3d(c, 3, simulate_all=True)
    assert closed.n_nodes == simulated.n_nodes == 500  # the nodes within 3 of the 25 moves
    assert not closed.simulated.any() and simulated.simulated[1:].all()
    a, b = _rows(closed), _rows(simulated)
    np.testing.assert_array_equal(closed.s[a], simulated.s[b])
    np.testing.assert_allclose(closed.k[a], simulated.k[b], atol=1e-12)
    np.testing.assert_array_equal(closed.depth[a], simulated.depth[b])
    np.testing.assert_array_equal(closed.depth, fewest_moves(*_indices(closed)))
    # the closed-form free chain's tip against the simulated MuJoCo chain's (2.2e-7 m)
    np.testing.assert_allclose(closed.tip[a], simulated.tip[b], atol=2e-6)


@pytest.mark.parametrize(
    ("actions", "arc_off"),
    [([5] * 12 + [1] * 22 + [3, 1, 1, 3, 1, 1], 4.1e-4), ([7] * 6 + [19] * 30, 1.3e-4)],
)
def test_long_free_plans_end_on_the_chains_tip_not_the_arcs(actions, arc_off):
    """The free rest of the MuJoCo chain lies off the arc's tip by ~|p| (k l)^2 / 24."""
    env, info = _replay(Nav3DConfig(), actions)
    s, k = np.array([env.length]), np.array([env.target_curvature])
    chain = free_tips3d(Nav3DConfig(), s, k)[0]
    assert np.linalg.norm(info["tip"] - chain) < 5e-5  # the settle's tolerance
    arc = arc_points(s, k)[0]
    assert np.linalg.norm(info["tip"] - arc) == pytest.approx(arc_off, rel=0.1)
    env.place_free(float(s[0]), tuple(k[0]))  # the rest itself, exactly
    assert np.linalg.norm(env.sim.tip() - chain) < 1e-7


def test_fewest_moves_is_the_breadth_first_count_of_the_action_moves():
    moves = [move_of(a) for a in range(26) if a != HOLD3D]
    assert sorted({abs(di) + abs(dj) for _, di, dj in moves}) == [0, 1, 2, 4]
    n = 6  # a breadth-first search of the moves on an unbounded grid, to depth n
    depth = {(0, 0, 0): 0}
    level = [(0, 0, 0)]
    for d in range(1, n + 1):
        nxt = []
        for m, i, j in level:
            for dm, di, dj in moves:
                cell = (m + dm, i + di, j + dj)
                if cell not in depth:
                    depth[cell] = d
                    nxt.append(cell)
        level = nxt
    cells = np.array(list(depth))
    np.testing.assert_array_equal(fewest_moves(*cells.T), list(depth.values()))
    m, i, j = np.meshgrid(np.arange(n + 1), np.arange(-2 * n, 2 * n + 1), np.arange(-13, 14))
    assert (fewest_moves(m, i, j) <= n).sum() == len(depth)  # nothing else within n
    assert fewest_moves(-1, 0, 0) == -1  # no action shortens the vine


def test_contact_nodes_are_simulated_and_free_ones_are_not():
    table = search3d(NEAR, 3)
    assert table.simulated.sum() > 10
    # the closed-form nodes keep FREE_MARGIN + r_r from the sphere along their whole arc
    centre = np.array([2.25, 0.0, 0.0])
    free = ~table.simulated
    assert np.all(np.linalg.norm(table.tip[free] - centre, axis=1) > 0.2 + 0.05 + 0.025)
    # and the same lattice without the sphere has no fewer nodes
    assert search3d(Nav3DConfig(s0=1.9), 3).n_nodes >= table.n_nodes


def _replay(config, actions):
    env = make_env3d(config)
    env.reset(seed=0)
    for a in actions:
        *_, info = env.step(a)
    return env, info


def test_plans_replay_exactly_in_the_env():
    table = search3d(NEAR, 3)
    sim = np.nonzero(table.simulated)[0]
    free = np.nonzero(~table.simulated & (table.depth == 3))[0]
    for node in [*sim[:: max(1, sim.size // 8)], *free[:: max(1, free.size // 4)]]:
        env, info = _replay(NEAR, table.actions_to(int(node)))
        assert env.length == pytest.approx(table.s[node], abs=1e-9)
        np.testing.assert_allclose(env.target_curvature, table.k[node], atol=1e-9)
        np.testing.assert_allclose(info["tip"], table.tip[node], atol=1e-3)
        assert len(table.actions_to(int(node))) == table.depth[node]


def test_planner_policy_reaches_a_goal_in_the_fewest_steps():
    table = search3d(Nav3DConfig(), 8)
    goal = tuple(table.tip[table.n_nodes - 1] + [0.0, 0.03, -0.03])
    steps = table.fewest_steps(goal)
    assert steps is not None and steps >= 1
    env = make_env3d(Nav3DConfig(goal=goal))
    obs, _ = env.reset(seed=0)
    policy = PlannerPolicy3D(table)
    taken, done = 0, False
    while not done and taken < 20:
        obs, _, done, _, info = env.step(policy(obs, env))
        taken += 1
    assert info["is_success"] and taken == steps


def test_goals_in_the_plane_take_no_more_steps_than_the_planar_planner():
    n = 10
    planar = search(NavConfig(), n)
    spatial = search3d(Nav3DConfig(), n)
    rng = np.random.default_rng(3)
    picks = rng.integers(planar.n_nodes, size=150)
    goals2 = planar.tip[picks] + rng.uniform(-0.08, 0.08, (150, 2))
    nodes2 = planar.goal_nodes(goals2, n)
    goals3 = np.column_stack([goals2, np.zeros(len(goals2))])
    nodes3 = spatial.goal_nodes(goals3, n)
    reached = nodes2 >= 0
    assert reached.sum() > 100
    assert np.all(nodes3[reached] >= 0)
    assert np.all(spatial.depth[nodes3[reached]] <= planar.depth[nodes2[reached]])


def test_cached_search_round_trips_and_replaces_a_corrupt_file(tmp_path):
    c = Nav3DConfig()
    first = cached_search3d(c, 3, tmp_path)
    path = cache_path3d(c, 3, tmp_path)
    assert path.is_file()
    again = cached_search3d(c, 3, tmp_path)
    np.testing.assert_array_equal(first.tip, again.tip)
    np.testing.assert_array_equal(first.action, again.action)
    path.write_bytes(b"not a zip")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        redone = cached_search3d(c, 3, tmp_path)
    assert any("unreadable" in str(w.message) for w in caught)
    assert redone.n_nodes == first.n_nodes
    # another success radius shares the search
    assert cached_search3d(Nav3DConfig(d_max=0.2), 3, tmp_path).d_max == 0.2


def test_search_refuses_bad_arguments():
    with pytest.raises(ValueError, match="max_steps must be an integer >= 1"):
        search3d(Nav3DConfig(), 0)
    from vine_mujoco.config.scene3d import RandomScene3D

    with pytest.raises(ValueError, match="random_scene"):
        search3d(Nav3DConfig(random_scene=RandomScene3D()), 2)
