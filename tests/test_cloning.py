"""Behaviour cloning: the obstacle-list observation, its encoder, and a clone that learns."""

import math

import numpy as np
import pytest
import torch

from vine_mujoco.config.task import NavConfig
from vine_mujoco.envs.make import make_env
from vine_mujoco.envs.nav import observation_kind
from vine_mujoco.rl.agents import agent_env_options, load_agent
from vine_mujoco.rl.buffers import MIRROR_ACTION, mirror_observations
from vine_mujoco.rl.cloning import (
    CloneSpec,
    fit,
    new_model,
    observe_labels,
    save_model,
    switch_labels,
)
from vine_mujoco.rl.dagger import label_episode
from vine_mujoco.rl.distill import DISTILL_SCENES, draw_scene, label_scene
from vine_mujoco.rl.evaluate import evaluate
from vine_mujoco.rl.labels import concat, label_observations
from vine_mujoco.rl.scene_eval import clear_goals
from vine_mujoco.rl.set_features import ObstacleSetFeatures
from vine_mujoco.rl.state_search import StatePlanner

SCENE = [(1.0, 2.0, 0.5), (2.0, -1.0, 0.3), (2.5, 0.5, 3.0, 1.5, 0.05)]  # circles and a wall
DEPTH = 22


def _obstacle_env(obstacles=SCENE, slots=4, **options):
    return make_env(
        NavConfig(obstacles=obstacles, observation="obstacles", surfaces=slots, **options)
    )


def test_the_obstacle_list_is_the_scene_in_the_tip_s_frame():
    env = _obstacle_env()
    obs, _ = env.reset(seed=0, options={"goal": (1.0, 3.0)})
    for _ in range(10):
        obs, *_ = env.step(1)  # bend left and grow
    assert obs.shape == (15 + 4 * 7,) and env.observation_space.contains(obs)
    assert observation_kind(env.observation_space) == "obstacles"
    tip, h = env.tip, env.unwrapped._backend.heading()
    rot = np.array([[math.cos(h), math.sin(h)], [-math.sin(h), math.cos(h)]])  # world -> tip
    np.testing.assert_allclose(obs[9:11], rot @ (np.array([1.0, 3.0]) - tip), atol=1e-6)
    np.testing.assert_allclose(obs[11:15], [math.cos(h), math.sin(h), *tip], atol=1e-6)
    zones = obs[15:].reshape(4, 7)
    r_r = env.unwrapped.config.vine.robot_radius
    expected = []
    for ob in SCENE:
        a = np.array(ob[:2])
        b = a if len(ob) == 3 else np.array(ob[2:4])
        t = np.clip(np.dot(tip - a, b - a) / max(np.dot(b - a, b - a), 1e-12), 0, 1)
        gap = np.linalg.norm(tip - (a + t * (b - a))) - ob[-1] - r_r
        expected.append([max(gap, 0), *(rot @ (a - tip)), *(rot @ (b - tip)), ob[-1] + r_r, 1])
    expected.sort(key=lambda row: row[0])
    np.testing.assert_allclose(zones[:3], expected, atol=1e-5)
    np.testing.assert_array_equal(zones[3], 0)  # a fourth slot, no fourth obstacle
    assert np.all(np.diff(zones[:3, 0]) >= 0)  # nearest first


def test_a_saved_agent_names_the_obstacle_list_it_needs(tmp_path):
    spec = CloneSpec("obstacles", slots=5, epochs=1)
    path = save_model(new_model(spec), tmp_path / "m.zip")
    assert agent_env_options(path) == {
        "action_space": "discrete",
        "observation": "obstacles",
        "surfaces": 5,
    }
    with pytest.raises(ValueError, match="exists"):
        save_model(new_model(spec), path)
    res = evaluate(  # evaluate rebuilds its env, the planner's too (5 slots, not the default)
        str(path), obstacles=SCENE, goals=[[1.3, 0.2]], max_steps=6, cache_dir=tmp_path
    )
    assert res["observation"] == "obstacles" and res["planner"]["success_rate"] == 1.0


def test_the_mirrored_obstacle_list_is_the_mirrored_scene_s():
    mirror = [(x, -y, r) for x, y, r in SCENE[:2]] + [(2.5, -0.5, 3.0, -1.5, 0.05)]
    # the default start vine bends left (kappa0 = 0.01): a straight one mirrors exactly
    env, env_m = _obstacle_env(kappa0=0.0), _obstacle_env(mirror, kappa0=0.0)
    obs, _ = env.reset(seed=0, options={"goal": (2.0, 2.5)})
    obs_m, _ = env_m.reset(seed=0, options={"goal": (2.0, -2.5)})
    for a in [1, 1, 3, 3, 0, 3, 5, 3, 3, 1, 3, 3]:
        obs, *_ = env.step(a)
        obs_m, *_ = env_m.step(int(MIRROR_ACTION[a]))
    assert obs[15 + 6] == 1 and obs[15 + 13] == 1  # two zones listed
    np.testing.assert_allclose(mirror_observations(obs, "obstacles"), obs_m, atol=1e-5)


def test_the_set_encoder_ignores_the_order_and_the_empty_slots_and_loads_from_a_zip(tmp_path):
    spec = CloneSpec("obstacles", slots=4, epochs=1)
    model = new_model(spec)
    env = _obstacle_env()
    obs, _ = env.reset(seed=0, options={"goal": (1.0, 3.0)})
    for _ in range(6):
        obs, *_ = env.step(3)
    x = torch.as_tensor(obs[None])
    swapped = obs.copy()
    swapped[15:36] = obs[15:36].reshape(3, 7)[[2, 0, 1]].ravel()  # the 3 zones permuted
    junk = obs.copy()
    junk[36:42] = 7.0  # an absent slot's entries, its presence 0
    ext = model.q_net.features_extractor
    assert isinstance(ext, ObstacleSetFeatures)
    with torch.no_grad():
        f = ext(x)
        torch.testing.assert_close(ext(torch.as_tensor(swapped[None])), f)
        torch.testing.assert_close(ext(torch.as_tensor(junk[None])), f)
    path = save_model(model, tmp_path / "set.zip")
    loaded = load_agent(path, env.action_space, env.observation_space)
    assert isinstance(loaded.q_net.features_extractor, ObstacleSetFeatures)
    with torch.no_grad():
        torch.testing.assert_close(loaded.q_net(x), model.q_net(x))


@pytest.fixture(scope="module")
def two_scenes():
    sets, goals = [], {}
    for k in (2, 5):
        scene = draw_scene(DISTILL_SCENES, k)
        g = clear_goals(scene.obstacles, 40, k)
        labels = label_scene(scene, g, DEPTH, k, "test")
        reached = labels.reachable & (labels.step == 0)
        goals[k] = labels.goal[reached][:4]
        sets.append(labels)
    return concat(sets), goals


def test_observing_each_state_once_gives_the_env_s_observations(two_scenes):
    labels, _ = two_scenes
    picked = np.arange(0, labels.n_labels, 3)
    tasks = [CloneSpec(o).task for o in ("scene", "surfaces", "obstacles")]
    for task, obs in zip(tasks, observe_labels(labels, tasks, picked), strict=True):
        options = {"observation": task.observation}
        if task.observation != "scene":
            options["surfaces"] = task.surfaces
        np.testing.assert_array_equal(obs, label_observations(labels, picked, **options))


def test_switch_labels_are_where_the_plan_changes_its_action(two_scenes):
    labels, goals = two_scenes
    switch = switch_labels(labels)
    assert 0 < switch.mean() < 0.2 and not switch[labels.step == 0].any()
    g = goals[2][0]
    mine = np.flatnonzero(np.all(labels.goal == g, axis=1))
    last = mine[np.argmin(labels.steps_left[mine])]
    plan = [*labels.history(int(labels.label_state[last])), int(labels.action[last])]
    on_path = mine[np.argsort(labels.step[mine])]
    np.testing.assert_array_equal(labels.action[on_path], plan)  # the path's labels
    np.testing.assert_array_equal(switch[on_path][1:], np.diff(plan) != 0)


def test_a_small_cloning_run_on_two_scenes_reaches_their_goals(two_scenes):
    labels, goals = two_scenes
    wanted = {tuple(g) for k in goals for g in goals[k].tolist()}
    idx = np.array([j for j, g in enumerate(labels.goal.tolist()) if tuple(g) in wanted])
    spec = CloneSpec("scene", epochs=200, batch_size=128, learning_rate=3e-3, mirror=False)
    (obs,) = observe_labels(labels, [spec.task], idx)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # a small net: one thread is fastest
    try:
        model = new_model(spec)
        history = fit(model, obs, labels.action[idx], spec)
    finally:
        torch.set_num_threads(threads)
    assert history[-1]["accuracy"] > 0.98 > history[0]["accuracy"]
    assert sum(len(g) for g in goals.values()) == 8
    for k, gs in goals.items():
        env = make_env(NavConfig(obstacles=labels.obstacles(k), observation="scene"))
        for g in gs:
            o, _ = env.reset(seed=0, options={"goal": tuple(g)})
            for _ in range(DEPTH):
                o, _, terminated, truncated, info = env.step(
                    int(model.predict(o, deterministic=True)[0])
                )
                if terminated or truncated:
                    break
            assert info["is_success"], (k, g)


def test_dagger_labels_can_stop_at_the_first_state_out_of_reach():
    scene = draw_scene(DISTILL_SCENES, 2)
    config = NavConfig(obstacles=scene.obstacles)
    env, planner = make_env(config), StatePlanner(config)
    env.reset(seed=0, options={"goal": (1.0, 0.0)})
    states, actions = [env.save_state()], []
    for _ in range(12):  # grow straight, from 1 m to 1.48 m, past a goal ahead and aside
        env.step(3)
        states.append(env.save_state())
        actions.append(3)
    goal = (1.3, 0.2)  # reachable from the first 5 states, not from the 6th
    full = label_episode(planner, 2, states, actions, goal, 12)
    short = label_episode(planner, 2, states, actions, goal, 12, stop_unreachable=True)
    np.testing.assert_array_equal(full.reachable, np.arange(13) < 5)
    assert short.n_labels == 6 and not short.reachable[-1] and short.reachable[:5].all()
    np.testing.assert_array_equal(short.action, full.action[:6])


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"observation": "paper"}, "observation must be one of"),
        ({"observation": "scene", "slots": 4}, "slots is a parameter"),
        ({"observation": "obstacles", "slots": 17}, "slots must be an integer in 1..16"),
        ({"net_arch": ()}, "net_arch"),
        ({"epochs": 0}, "epochs"),
        ({"learning_rate": 0.0}, "learning_rate"),
        ({"seed": -1}, "seed"),
        ({"features": "loop"}, "features must be one of"),
    ],
)
def test_a_bad_clone_spec_is_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        CloneSpec(**kwargs)


def test_fit_refuses_mismatched_labels():
    spec = CloneSpec("scene", epochs=1)
    model = new_model(spec)
    with pytest.raises(ValueError, match="obs and actions"):
        fit(model, np.zeros((3, 25), np.float32), np.zeros(2, np.int64), spec)
    with pytest.raises(ValueError, match="the model observes 25"):
        fit(model, np.zeros((3, 9), np.float32), np.zeros(3, np.int64), spec)
    with pytest.raises(ValueError, match="actions must lie in 0..5"):
        fit(model, np.zeros((3, 25), np.float32), np.full(3, 6), spec)


def test_step_features_count_the_goal_arc_in_steps_of_dt():
    import torch

    from vine_mujoco.reference.kinematics import planar_tip
    from vine_mujoco.rl.features import ObservationFeatures

    task = NavConfig(observation="scene")  # 0.1 m and 0.02 1/m per step (dt = 0.1 s)
    f = ObservationFeatures(make_env(task).observation_space, "steps", dt=task.dt)
    arc = ObservationFeatures(make_env(task).observation_space, "arc")
    gx, gy = planar_tip(3.0, 0.5)  # the goal on the free arc s = 3 m, kappa = 0.5 1/m
    rays = [task.ray_range] * task.rays
    obs = torch.tensor(
        [[2.5, 0.44, 0, 0, gx, gy, 0, 0, 0.35, *rays], [0.5, -0.5, 0, 0, gx, gy, 0, 0, 4.0, *rays]],
        dtype=torch.float32,
    )
    x, base = f(obs).double().numpy(), arc(obs).double().numpy()
    assert f.features_dim == arc.features_dim + 4
    np.testing.assert_array_equal(x[:, : arc.features_dim], base)  # arc's entries first
    # 5 growth steps, 3 steering steps up, 5 steps of the free lattice, d = 3.5 steps
    np.testing.assert_allclose(x[0, -4:] * 10, [5.0, 3.0, 5.0, 3.5], atol=1e-4)
    # 25 growth and 50 steering steps saturate at STEP_CLIP = 10
    np.testing.assert_allclose(x[1, -4:] * 10, [10.0, 10.0, 10.0, 10.0], atol=1e-4)
    # the mirror image (y -> -y) steers the other way and grows the same
    m = torch.as_tensor(mirror_observations(obs.numpy(), "scene"))
    np.testing.assert_allclose(f(m).double().numpy()[0, -4:] * 10, [5.0, -3.0, 5.0, 3.5], atol=1e-4)
    with pytest.raises(ValueError, match="dt must be > 0"):
        ObservationFeatures(make_env(task).observation_space, "steps", dt=0.0)


def test_a_steps_clone_observes_the_scene_with_four_more_inputs():
    model = new_model(CloneSpec("scene", features="steps", epochs=1))
    extractor = model.q_net.features_extractor
    assert extractor.features == "steps" and extractor.features_dim == 25 + 6 + 4
    assert extractor.growth_step == pytest.approx(0.1)
    assert extractor.steer_step == pytest.approx(0.02)


def test_the_lattice_features_are_the_planners_cost_to_go_in_an_empty_scene():
    from vine_mujoco.rl.features import free_lattice_costs
    from vine_mujoco.rl.planning import cached_search
    from vine_mujoco.rl.ties import cost_to_go, successor_nodes

    task = NavConfig()
    table = cached_search(task, 200)
    succ = successor_nodes(table, task)
    rng = np.random.default_rng(3)
    checked = 0
    for g in rng.uniform([0.0, -4.0], [4.0, 4.0], size=(12, 2)):
        cost = cost_to_go(table, succ, g)
        near = np.flatnonzero((cost >= 0) & (cost <= 10))
        if near.size == 0:
            continue
        pick = rng.choice(near, size=min(20, near.size), replace=False)
        s, k = (torch.tensor(a[pick], dtype=torch.float64) for a in (table.s, table.kappa))
        goal = torch.tensor(np.tile(g, (pick.size, 1)))
        got = free_lattice_costs(s, k, goal, (0.1, 0.02), (5.0, 2.0), task.d_max, 10).numpy()
        np.testing.assert_array_equal(got[:, 6], cost[pick])  # the moves from the node
        for a in range(6):  # one more than from the node each action leads to
            after = succ[pick, a]
            ok = (after >= 0) & (cost[np.maximum(after, 0)] >= 0)
            ok &= cost[np.maximum(after, 0)] < 10
            np.testing.assert_array_equal(got[ok, a], 1 + cost[after[ok]])
        checked += pick.size
    assert checked >= 100


def test_a_lattice_clone_sees_each_actions_moves_and_saturates_far_from_the_goal():
    from vine_mujoco.rl.features import ObservationFeatures

    model = new_model(CloneSpec("scene", features="lattice", epochs=1))
    extractor = model.q_net.features_extractor
    assert extractor.features == "lattice" and extractor.features_dim == 25 + 6 + 4 + 7
    obs = torch.zeros((2, 25))
    obs[:, 0] = 1.0  # s = 1 m, straight: the tip at (1, 0)
    obs[0, 4:6] = torch.tensor([1.32, 0.0])  # 3 growth steps to within d_max = 0.1 m
    obs[1, 4:6] = torch.tensor([4.0, 3.0])  # far away
    x = extractor(obs).numpy()
    moves = x[:, -7:] * 11
    # growing now saves a move, steering while growing costs none (it is undone on the way)
    np.testing.assert_allclose(moves[0], [4, 3, 4, 3, 4, 3, 3], atol=1e-5)
    np.testing.assert_allclose(moves[1], [12, 12, 12, 12, 12, 12, 11], atol=1e-5)
    with pytest.raises(ValueError, match="d_max must be > 0"):
        ObservationFeatures(make_env(NavConfig()).observation_space, "lattice", d_max=0.0)
