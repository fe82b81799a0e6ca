"""The planner from any state (rl.state_search) and the env states as rows (envs.states)."""

import numpy as np
import pytest

from vine_mujoco.config import PAPER_OBSTACLE
from vine_mujoco.config.task import NavConfig
from vine_mujoco.envs.make import make_env
from vine_mujoco.envs.states import pack_state, stack_states, unpack_state
from vine_mujoco.rl.distill import DISTILL_SCENES, draw_scene
from vine_mujoco.rl.planning import HOLD, search
from vine_mujoco.rl.state_search import StatePlanner, plan_from_state

DEPTH = 22
SCENE = 2  # DISTILL_SCENES' scene 2: 6 obstacles, 693 of its 1035 nodes at 22 steps in contact


@pytest.fixture(scope="module")
def world():
    scene = draw_scene(DISTILL_SCENES, SCENE)
    task = NavConfig(obstacles=scene.obstacles)
    table = search(task, DEPTH)
    planner = StatePlanner(task)
    yield task, table, planner
    planner.close()


def _reset_state(task, goal=(3.0, 0.0)):
    env = make_env(task)
    env.reset(seed=0, options={"goal": goal})
    return env, env.save_state()


def test_from_the_reset_it_gives_search_s_plans_for_reachable_and_unreachable_goals(world):
    task, table, planner = world
    rng = np.random.default_rng(0)
    nodes = rng.choice(np.flatnonzero(table.depth >= 8), 6, replace=False)
    goals = [*table.tip[nodes], (0.5, 3.9), (3.9, -3.9), (2.0, 0.2)]
    _, state = _reset_state(task)
    reachable = 0
    for g in goals:
        g = (float(g[0]), float(g[1]))
        plan = planner.plan(state, g, DEPTH)
        steps = table.fewest_steps(g)
        assert plan.reachable == (steps is not None)
        assert list(plan.actions) == table.plan(g)  # the same node, action for action
        if steps is not None:
            assert plan.steps == steps and plan.distance < task.d_max
            reachable += 1
        else:  # the closest approach: the tree's node nearest the goal
            near = table.nearest_nodes(np.array([g]))[0]
            assert plan.distance == pytest.approx(np.linalg.norm(table.tip[near] - g), abs=1e-12)
            assert plan.nodes == table.n_nodes
    assert 6 <= reachable < len(goals)


def test_from_a_mid_episode_state_its_plan_reaches_the_goal_on_its_last_step(world):
    task, table, planner = world
    env, _ = _reset_state(task)
    node = int(np.flatnonzero(table.depth == 14)[10])
    goal = (float(table.tip[node][0]), float(table.tip[node][1]))
    env.reset(seed=0, options={"goal": goal})
    for a in table.actions_to(node)[:5]:  # on its way, then off it
        env.step(a)
    env.step(0)
    env.step(0)
    plan = planner.plan(env.save_state(), goal, DEPTH - 7)
    assert plan.reachable and 0 < plan.steps <= DEPTH - 7
    for t, a in enumerate(plan.actions):
        _, _, terminated, _, info = env.step(a)
        assert terminated == (t == plan.steps - 1)
    assert info["distance"] < task.d_max


def test_a_goal_out_of_reach_gets_the_closest_approach_within_the_steps_left(world):
    task, table, planner = world
    _, state = _reset_state(task)
    for goal, steps in (((-3.0, 0.0), 3), ((3.2, 1.0), 3), ((3.2, 1.0), 9)):
        plan = planner.plan(state, goal, steps)
        assert not plan.reachable and list(plan.actions) == table.plan(goal, max_steps=steps)
        near = table.nearest_nodes(np.array([goal]), max_steps=steps)[0]
        assert plan.distance == pytest.approx(np.linalg.norm(table.tip[near] - goal), abs=1e-12)
        assert plan.distance < np.linalg.norm(table.tip[0] - goal)
    none = planner.plan(state, (3.2, 1.0), 0)  # no step left: hold
    assert not none.reachable and none.actions == () and none.action == HOLD


def test_a_goal_the_state_already_reaches_needs_no_step(world):
    task, table, planner = world
    _, state = _reset_state(task)
    plan = planner.plan(state, tuple(table.tip[0] + [0.05, 0.0]), DEPTH)
    assert plan.reachable and plan.steps == 0 and plan.nodes == 1 and plan.action == HOLD


def test_bad_queries_are_refused_naming_the_parameter(world):
    task, _, planner = world
    _, state = _reset_state(task)
    with pytest.raises(ValueError, match="max_steps"):
        planner.plan(state, (1.0, 1.0), -1)
    with pytest.raises(ValueError, match="goal"):
        planner.plan(state, (1.0, float("nan")), 5)
    with pytest.raises(ValueError, match="goal"):
        planner.plan(state, 1.0, 5)


def test_a_packed_state_loads_to_the_same_observation_and_step_to_the_bit():
    task = NavConfig(obstacles=(PAPER_OBSTACLE,), s0=2.0, kappa0=1.0, observation="scene")
    env = make_env(task)
    env.reset(seed=0, options={"goal": (1.0, 3.0)})
    for a in (1, 1, 1, 3):
        env.step(a)  # pressed against the paper's obstacle
    assert env.step(1)[4]["contacts"]
    saved, obs = env.save_state(), env.observe()
    row = pack_state(saved)
    after = env.step(5)[0]
    other = make_env(task)
    other.reset(seed=0, options={"goal": (1.0, 3.0)})
    other.load_state(unpack_state(stack_states([row], width=row.size + 4)[0]))
    np.testing.assert_array_equal(other.observe(), obs)
    np.testing.assert_array_equal(other.step(5)[0], after)


def test_only_mujoco_states_pack():
    env = make_env(NavConfig(backend="analytic"))
    env.reset(seed=0)
    with pytest.raises(ValueError, match="MuJoCo"):
        pack_state(env.save_state())
    with pytest.raises(ValueError, match="joint count"):
        unpack_state(np.array([1.0] * 8 + [3.0, 0.0]))


def test_one_query_without_a_planner_object():
    task = NavConfig(obstacles=(PAPER_OBSTACLE,))
    _, state = _reset_state(task)
    table = search(task, 10)
    goal = tuple(table.tip[-1] + [0.0, 0.05])
    plan = plan_from_state(task, state, goal, 10)
    assert plan.reachable and plan.steps == table.fewest_steps(goal) == 9
