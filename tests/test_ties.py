"""Tie-aware planner labels: the cost-to-go on the plan table, optimal sets, set training."""

import numpy as np
import pytest

from vine_mujoco.config.task import NavConfig
from vine_mujoco.rl.cloning import CloneSpec, fit, new_model
from vine_mujoco.rl.distill import DISTILL_SCENES, draw_scene
from vine_mujoco.rl.planning import HOLD, MOVES, search
from vine_mujoco.rl.tie_labels import (
    check_set_paths,
    checked_successors,
    rollout_set_labels,
    scene_set_labels,
    search_states,
)
from vine_mujoco.rl.ties import (
    UNREACHABLE,
    approach_sets,
    approach_value,
    cost_to_go,
    optimal_sets,
    set_path,
    successor_nodes,
)

DEPTH = 22
SCENE = 2  # 6 obstacles; 693 of the 1035 nodes of its 22-step search touch one


@pytest.fixture(scope="module")
def free():
    task = NavConfig()
    table, states, contact = search_states(task, DEPTH)
    return task, table, states, contact


@pytest.fixture(scope="module")
def cluttered():
    task = NavConfig(obstacles=draw_scene(DISTILL_SCENES, SCENE).obstacles)
    table, states, contact = search_states(task, DEPTH)
    succ, simulated = checked_successors(table, states, contact, task)
    return task, table, states, contact, succ, simulated


def test_search_states_is_the_search_and_its_states(free):
    task, table, states, contact = free
    ref = search(task, DEPTH)
    for name in ("s", "kappa", "depth", "parent", "action", "tip"):
        np.testing.assert_array_equal(getattr(table, name), getattr(ref, name))
    assert len(states) == table.n_nodes and not contact.any()
    assert states[7][1] == table.s[7] and states[7][2] == table.kappa[7]


def test_cost_to_go_is_the_free_lattice_distance_at_every_node(free):
    task, table, _, _ = free
    succ = successor_nodes(table, task)
    ds, dk = task.growth_rate * task.dt, task.curvature_rate * task.dt
    n_s = np.rint((table.s - task.s0) / ds).astype(int)
    n_k = np.rint((table.kappa - task.kappa0) / dk).astype(int)
    for goal in table.tip[[40, 300, 900]] + [0.03, -0.02]:
        cost = cost_to_go(table, succ, goal)
        hits = np.flatnonzero(np.linalg.norm(table.tip - goal, axis=1) < task.d_max)
        # steps from i to j: s only grows, by one step at most, kappa moves by one step at
        # most, so max(growth steps, steering steps) when j is not shorter
        gs, gk = n_s[hits][None, :] - n_s[:, None], n_k[hits][None, :] - n_k[:, None]
        dist = np.where(gs >= 0, np.maximum(gs, np.abs(gk)), 10**6).min(axis=1)
        np.testing.assert_array_equal(cost, np.where(dist < 10**6, dist, UNREACHABLE))
        assert cost[0] == table.fewest_steps(tuple(goal))  # the BFS depth at the start


def test_optimal_sets_hold_the_planner_action_and_are_often_several(free):
    task, table, _, _ = free
    succ = successor_nodes(table, task)
    goal = table.tip[900] + [0.03, -0.02]
    cost = cost_to_go(table, succ, goal)
    sets = optimal_sets(succ, cost)
    h = int(table.goal_nodes(goal[None])[0])
    path, acts = table.path(h), table.actions_to(h)
    assert all(sets[n, a] for n, a in zip(path, acts, strict=False))
    assert not sets[:, HOLD].any() and not sets[cost <= 0].any()
    assert sets[path[0]].sum() > 1  # the start already has a tie
    for start in (0, path[3]):
        for order in (None, np.random.default_rng(1)):
            actions = set_path(succ, cost, start, rng=order)
            assert len(actions) == cost[start] and set(actions) <= set(MOVES)


def test_free_set_paths_replay_to_the_goal_in_the_predicted_steps(free):
    task, table, states, contact = free
    succ, simulated = checked_successors(table, states, contact, task)
    assert simulated == 0  # no edge touches an obstacle
    goals = table.tip[::97] + [0.02, 0.05]
    check = check_set_paths(table, states, succ, task, goals, starts=4, seed=3)
    assert check.paths > 30 and check.held == check.paths


def test_checked_set_paths_replay_in_contact(cluttered):
    task, table, states, contact, succ, simulated = cluttered
    assert table.n_nodes == 1035 and contact.sum() > 600 and simulated > 0
    goals = table.tip[contact][::40] + [0.03, 0.0]
    check = check_set_paths(table, states, succ, task, goals, starts=6, seed=0)
    assert check.paths > 60 and check.held == check.paths
    # the unchecked key arithmetic crosses obstacles: some of its set paths do not hold
    raw = successor_nodes(table, task)
    unchecked = check_set_paths(table, states, raw, task, goals, starts=6, seed=0)
    assert unchecked.failed + unchecked.early > 0


def test_scene_set_labels_on_and_near_the_paths(cluttered):
    task, table, states, _, succ, _ = cluttered
    task = NavConfig(obstacles=task.obstacles, observation="scene")
    goals = table.tip[[50, 400, 1000]] + [0.0, 0.04]
    got = scene_set_labels(table, states, succ, task, goals, near=5, slack=2, seed=0)
    on = got.action >= 0
    assert got.sets[np.flatnonzero(on), got.action[on]].all() and (~on).sum() == 15
    assert (got.cost >= 1).all() and got.obs.shape == (len(got.action), 25)
    # an observation is the env's at that node toward that goal
    from vine_mujoco.envs.make import make_env

    env = make_env(task)
    i = int(np.flatnonzero(~on)[0])
    env.reset(seed=0, options={"goal": tuple(goals[got.goal[i]])})
    env.load_state(states[got.node[i]])
    np.testing.assert_array_equal(env.observe(), got.obs[i])
    with pytest.raises(ValueError, match="near"):
        scene_set_labels(table, states, succ, task, goals, near=-1)


def test_set_loss_lets_any_optimal_action_win():
    spec = CloneSpec(epochs=30, batch_size=64, mirror=False, learning_rate=3e-3, seed=0)
    model = new_model(spec)
    rng = np.random.default_rng(0)
    d = model.observation_space.shape[0]
    obs = rng.normal(size=(256, d)).astype(np.float32) * 0.1 + 0.5
    obs[:, 0] = np.abs(obs[:, 0])
    sets = np.zeros((256, 6), dtype=bool)
    sets[:, 1] = True
    sets[:128, 3] = True  # half the labels allow 1 or 3, the planner wrote 3
    label = np.where(sets[:, 3], 3, 1)
    hist = fit(model, obs, label, spec, sets=sets)
    assert hist[-1]["accuracy"] == 1.0 and hist[-1]["loss"] < 0.05
    best = model.predict(obs, deterministic=True)[0]
    assert (best == 1).mean() > 0.9  # one action serves every set
    with pytest.raises(ValueError, match="sets"):
        fit(model, obs, np.full(256, 4), spec, sets=sets)


def test_rollout_labels_are_the_sets_of_the_nodes_a_policy_visits(free):
    task, table, states, contact = free
    task = NavConfig(observation="scene")
    succ = successor_nodes(table, task)
    goals = table.tip[[300, 900]] + [0.03, -0.02]
    held = rollout_set_labels(lambda obs: HOLD, table, succ, task, goals)
    costs = [cost_to_go(table, succ, g)[0] for g in goals]
    # holding stays at the start node, labelled until its cost no longer fits the episode
    n0, n1 = DEPTH - costs[0] + 1, DEPTH - costs[1] + 1
    assert held.goal.tolist() == [0] * n0 + [1] * n1 and (held.node == 0).all()
    assert held.prev.tolist() == [-1] + [HOLD] * (n0 - 1) + [-1] + [HOLD] * (n1 - 1)
    grown = rollout_set_labels(lambda obs: 3, table, succ, task, goals)
    for k in range(len(grown.action)):
        sets = optimal_sets(succ, cost_to_go(table, succ, goals[grown.goal[k]]))
        np.testing.assert_array_equal(grown.sets[k], sets[grown.node[k]])
    assert np.array_equal(np.unique(table.depth[grown.node]), np.arange(len(np.unique(grown.node))))


def test_second_regret_counts_the_best_mistake_and_marks_fatal_states():
    from vine_mujoco.rl.ties import second_regret

    # node 0 (cost 2): action 0 -> node 1 (cost 1, optimal), action 1 -> node 2 (cost 2)
    # node 3 (cost 1): action 0 -> node 4 (the goal), action 1 -> node 5 (unreachable)
    succ = np.full((6, 6), -1)
    succ[0, 0], succ[0, 1], succ[1, 0], succ[2, 0] = 1, 2, 4, 1
    succ[3, 0], succ[3, 1] = 4, 5
    cost = np.array([2, 1, 2, 1, 0, -1])
    assert second_regret(succ, cost, np.array([0, 3, 1])).tolist() == [1.0, np.inf, np.inf]


def test_the_closest_approach_is_the_least_distance_a_node_can_still_reach(free):
    task, table, states, contact = free
    succ = successor_nodes(table, NavConfig(observation="scene"))
    goal = (-3.0, 0.5)  # behind the base: no node reaches it
    value, steps = approach_value(table, succ, goal)
    dist = np.hypot(*(table.tip - goal).T)
    assert value[0] == pytest.approx(dist.min()) and (value <= dist + 1e-12).all()
    for i in range(0, table.n_nodes, 37):  # the brute force: the least over descendants
        seen, todo = {i}, [i]
        while todo:
            for j in succ[todo.pop()]:
                if j >= 0 and j not in seen:
                    seen.add(j)
                    todo.append(j)
        assert value[i] == pytest.approx(dist[list(seen)].min())
    near = approach_sets(succ, value, steps)
    assert near.any(axis=1).all()  # a way on from every node
    best = np.argmin(dist)
    assert near[best].tolist() == [a == HOLD for a in range(6)] and steps[best] == 0
    i, path = 0, 0  # from the start along the sets: the closest node in steps[0] steps
    while steps[i] > 0:
        i, path = succ[i, np.argmax(near[i])], path + 1
    assert i == best and path == steps[0]


def test_approach_labels_go_on_where_the_goal_is_lost(free):
    task, table, states, contact = free
    task = NavConfig(observation="scene")
    succ = successor_nodes(table, task)
    goals = np.vstack([table.tip[[300]] + [0.03, -0.02], [[-3.0, 0.5]]])
    plain = rollout_set_labels(lambda obs: HOLD, table, succ, task, goals)
    more = rollout_set_labels(lambda obs: HOLD, table, succ, task, goals, approach=True)
    assert set(plain.goal.tolist()) == {0} and (plain.cost >= 1).all()
    lost = more.cost == UNREACHABLE
    assert (more.goal[lost] == 1).sum() == DEPTH  # the unreachable goal: every step
    assert (more.goal[lost] == 0).sum() == len(more.action) - len(plain.action) - DEPTH
    first = approach_sets(succ, *approach_value(table, succ, goals[1]))[0]
    np.testing.assert_array_equal(more.sets[more.goal == 1], np.tile(first, (DEPTH, 1)))
