"""The 3D clones: the closed-form expert, the mirror images, the 3D arc features, training."""

from __future__ import annotations

import json
import os
import signal

import numpy as np
import pytest
import torch
import yaml
from helpers import cli

from vine_mujoco.config.clone3d import Clone3DConfig
from vine_mujoco.config.task3d import Nav3DConfig
from vine_mujoco.envs.nav3d import VineNav3DEnv
from vine_mujoco.reference.kinematics3d import arc_points
from vine_mujoco.rl.clone3d import mirror3d, mirror_action3d
from vine_mujoco.rl.expert3d import MOVES, Expert3D
from vine_mujoco.rl.features3d import arc_tip3d, goal_arc3d
from vine_mujoco.rl.planning3d import cached_search3d, make_env3d
from vine_mujoco.rl.presets import load_preset3d

STEPS = 12


@pytest.fixture(scope="module")
def free_table():
    c = Nav3DConfig(action_space="discrete")
    return c, cached_search3d(c, STEPS)


def test_expert_reaches_goals_in_the_planners_fewest_steps(free_table):
    c, table = free_table
    expert = Expert3D(table, c, STEPS)
    rng = np.random.default_rng(3)
    env = make_env3d(c)
    nodes = rng.choice(np.flatnonzero(table.depth >= 4), 8, replace=False)
    for node in nodes:
        goal = table.tip[node] + rng.normal(0, 0.02, 3)
        assert expert.set_goal(goal)
        fewest = table.fewest_steps(tuple(goal))
        assert expert.cost(np.array(expert.lat.start))[0] == fewest
        env.reset(seed=0, options={"goal": tuple(goal)})
        steps, done = 0, False
        while not done and steps < STEPS:
            cell = expert.cell_of(env.length, env.target_curvature)
            assert not expert.optimal(cell)[8]  # holding is never optimal short of the goal
            *_, done, _, _ = env.step(expert.action(cell))
            steps += 1
        assert done and steps == fewest


def test_expert_labels_every_optimal_action_from_an_off_plan_state(free_table):
    c, table = free_table
    expert = Expert3D(table, c, STEPS)
    grown = (table.depth == 8) & (table.s > c.s0 + 0.75)  # eight growth steps
    goal = table.tip[np.flatnonzero(grown)[0]]
    expert.set_goal(goal)
    cell = (2, expert.lat.i0 + 2, expert.lat.j0 - 1)  # two steps grown, steered away
    mask = expert.optimal(cell)
    base = expert.cost(np.array(cell))[0]
    assert base >= 6 and mask.sum() >= 1
    for a in range(26):
        child = np.array(cell) + MOVES[a]
        assert mask[a] == (expert.cost(child)[0] == base - 1)


def test_expert_follows_the_planners_contact_path_among_a_sphere():
    from vine_mujoco.config.obstacles3d import Sphere
    from vine_mujoco.rl.planning3d import search3d

    near = Nav3DConfig(s0=1.9, obstacles=(Sphere(2.25, 0.0, 0.0, 0.2),), action_space="discrete")
    table = search3d(near, 3)
    expert = Expert3D(table, near, 3)
    env = make_env3d(near)
    sim = np.flatnonzero(table.simulated & (table.depth == 3))
    assert sim.size >= 4
    touched = []
    for node in sim[:: sim.size // 4][:4]:
        goal = tuple(table.tip[node] + [0.0, 0.0, 0.02])
        assert expert.set_goal(goal)
        fewest = table.fewest_steps(goal)
        env.reset(seed=0, options={"goal": goal})
        steps, done = 0, False
        while not done and steps < 3:
            cell = expert.cell_of(env.length, env.target_curvature)
            *_, done, _, info = env.step(expert.action(cell))
            touched.append(bool(info["contacts"]))
            steps += 1
        assert done and steps == fewest
    assert any(touched)  # the paths press on the sphere


def test_mirror_images_are_the_mirrored_episodes():
    goal = (2.0, 1.0, -0.5)
    actions = [3, 9, 0, 17, 19, 5, 12, 22, 7, 25, 20]
    obs = {}
    # the start's k0 = (0.01, 0) mirrors to (-0.01, 0) in y: on the lattice, two cells off
    for name, g, perm, k0 in (
        ("id", goal, np.arange(26), (0.01, 0.0)),
        ("y", (2.0, -1.0, -0.5), mirror_action3d("y"), (-0.01, 0.0)),
        ("z", (2.0, 1.0, 0.5), mirror_action3d("z"), (0.01, 0.0)),
    ):
        env = VineNav3DEnv(k0=k0)
        o, _ = env.reset(seed=0, options={"goal": g})
        for a in actions:
            o, *_ = env.step(int(perm[a]))
        obs[name] = o
    sets = np.zeros((1, 26), bool)
    sets[0, [3, 19, 23]] = True
    o, s = mirror3d(obs["id"][None], sets, ("y", "z"))
    assert o.shape == (4, 32) and s.sum() == 12
    np.testing.assert_allclose(o[1], obs["y"], atol=2e-6)
    np.testing.assert_allclose(o[2], obs["z"], atol=2e-6)
    assert s[1, mirror_action3d("y")[3]] and s[2, mirror_action3d("z")[3]]
    # fine steering: +k1 <-> -k1 in y, +k2 <-> -k2 in z, growth kept
    assert np.flatnonzero(s[1]).tolist() == [15, 21, 23]
    assert np.flatnonzero(s[2]).tolist() == [3, 19, 25]


def test_goal_arc_recovers_the_free_arc_whose_tip_is_the_goal():
    rng = np.random.default_rng(0)
    s = rng.uniform(0.5, 5.0, 50)
    k = rng.uniform(-0.5, 0.5, (50, 2))
    tips = arc_points(s, k)
    t = torch.as_tensor
    np.testing.assert_allclose(arc_tip3d(t(s), t(k)).numpy(), tips, atol=1e-9)
    sg, kg = goal_arc3d(t(tips))
    np.testing.assert_allclose(sg.numpy(), s, atol=1e-9)
    np.testing.assert_allclose(kg.numpy(), k, atol=1e-9)


def test_3d_preset_checks_name_the_key(tmp_path):
    assert load_preset3d("3d-obstacle").mirror == ("z",)
    assert load_preset3d("obstacle") is None
    with pytest.raises(ValueError, match="mirror: 'y' is no symmetry of 3d-obstacle"):
        Clone3DConfig(scenario="3d-obstacle", mirror=("y",))
    with pytest.raises(ValueError, match="near_goals: 3d-varying-goal has no obstacles"):
        Clone3DConfig(scenario="3d-varying-goal", near_goals=10)
    with pytest.raises(ValueError, match=r"near_distance must be > 0.05 m"):
        Clone3DConfig(scenario="3d-obstacle", near_distance=0.05)
    shipped = load_preset3d("3d-obstacle")  # the shipped agent's preset
    assert (shipped.near_goals, shipped.labels, shipped.init) == (400, "free", "3d-varying-goal")
    with pytest.raises(ValueError, match="choose_seed must differ"):
        Clone3DConfig(goal_seed=10, rounds=2, choose_seed=11)
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({"scenario": "3d-obstacle", "rounds": -1}))
    with pytest.raises(ValueError, match="rounds must be an integer >= 0"):
        load_preset3d(bad)


def test_init_starts_the_clone_from_another_3d_agents_network():
    from stable_baselines3 import DQN

    from vine_mujoco.rl.agents import agent_path
    from vine_mujoco.rl.clone3d import new_model3d

    cfg = Clone3DConfig(scenario="3d-obstacle", mirror=("z",), init="3d-varying-goal")
    mine = new_model3d(cfg).q_net.state_dict()
    theirs = DQN.load(str(agent_path("3d-varying-goal")), device="cpu").q_net.state_dict()
    assert mine.keys() == theirs.keys()
    assert all(torch.equal(mine[k], theirs[k]) for k in mine)
    fresh = new_model3d(Clone3DConfig(scenario="3d-obstacle", mirror=("z",))).q_net.state_dict()
    assert not all(torch.equal(fresh[k], theirs[k]) for k in fresh)
    with pytest.raises(
        ValueError, match=r"^init: 'nope.zip' is no file .* \(3d-obstacle, 3d-varying-goal\)$"
    ):
        new_model3d(Clone3DConfig(init="nope.zip"))
    with pytest.raises(ValueError, match="^init: 'obstacle' is a planar shipped agent"):
        new_model3d(Clone3DConfig(init="obstacle"))
    with pytest.raises(
        ValueError, match=r"^init: '3d-varying-goal' is no 3D clone .* net_arch \[64\]\)$"
    ):
        new_model3d(Clone3DConfig(init="3d-varying-goal", net_arch=(64,)))


def test_free_labels_come_from_the_planner_without_the_obstacles(tmp_path):
    from vine_mujoco.config.obstacles3d import Sphere
    from vine_mujoco.rl.planning3d import search3d
    from vine_mujoco.rl.train3d import experts3d

    near = Nav3DConfig(s0=1.9, obstacles=(Sphere(2.25, 0.0, 0.0, 0.2),), action_space="discrete")
    table = search3d(near, 2)
    same, judge = experts3d("scenario", near, table, 2, tmp_path)
    assert same is judge and judge.config.obstacles == near.obstacles
    free, judge = experts3d("free", near, table, 2, tmp_path)
    assert free.config.obstacles == () and judge.config.obstacles == near.obstacles
    behind = (2.1, 0.0, 0.0)  # two growth steps straight on: into the sphere's safe zone
    assert free.set_goal(behind) and not judge.set_goal(behind)
    assert free.action(free.cell_of(1.9, (0.01, 0.0))) % 2 == 1  # grow straight at it
    with pytest.raises(ValueError, match="^labels must be 'scenario' or 'free', got 'x'"):
        Clone3DConfig(labels="x")


def test_short_3d_training_saves_a_dqn_zip_that_acts_in_vinenav3d(tmp_path, monkeypatch, capsys):
    import vine_mujoco.rl.train3d as train3d_mod
    from vine_mujoco.rl.policies3d import make_policy3d, policy3d_env_options
    from vine_mujoco.rl.train import train

    preset = tmp_path / "tiny3d.yaml"
    preset.write_text(
        yaml.safe_dump(
            {
                "scenario": "3d-varying-goal",
                "max_steps": STEPS,
                "expert_goals": 1500,
                "rounds": 1,
                "round_goals": 500,
                "choose_goals": 300,
                "epochs": 2,
                "round_epochs": 1,
                "net_arch": [16],
            }
        )
    )
    out = tmp_path / "run"
    actors = []
    real_actor = train3d_mod.q_actor

    def actor_that_signals(model):  # the 2nd actor drives round 1: Ctrl-C in its 5th step
        act, calls = real_actor(model), [0]
        actors.append(act)

        def signalling(obs):
            calls[0] += 1
            if len(actors) == 2 and calls[0] == 5:
                os.kill(os.getpid(), signal.SIGINT)
            return act(obs)

        return signalling

    monkeypatch.setattr(train3d_mod, "q_actor", actor_that_signals)
    before = signal.getsignal(signal.SIGINT)
    try:
        code, err = cli(["train", "--preset", preset, "--out", out, "--no-progress"], capsys)
    finally:
        signal.signal(signal.SIGINT, before)  # the CLI ignores SIGINT after an interrupt
    monkeypatch.undo()
    assert code == 130 and err.strip().splitlines()[-1].startswith(
        "vine-mujoco train: interrupted after round 0 ("
    )
    cut = json.loads((out / "summary.json").read_text())
    assert cut["interrupted"] and cut["rounds_done"] == 1 and cut["final_model"] is None
    assert len(cut["history"]) == 1 and (out / "best_model.zip").is_file()
    with pytest.raises(ValueError, match="holds a run"):
        train(str(preset), out=out, progress=False)
    summary = train(str(preset), out=out, progress=False, resume=True)
    assert summary["rounds_done"] == 2 and summary["labels"] > cut["labels"]
    assert summary["history"][0] == cut["history"][0] and not summary["interrupted"]
    assert json.loads((out / "summary.json").read_text())["timesteps"] == summary["timesteps"]
    final = (out / "final_model.zip").stat().st_mtime_ns
    again = train(str(preset), out=out, progress=False, resume=True)
    assert again["rounds_done"] == 2 and again["history"] == summary["history"]
    assert (out / "final_model.zip").stat().st_mtime_ns == final  # a finished run: nothing done
    # a run stopped in its first round starts again on --resume
    early, real_collect = tmp_path / "early", train3d_mod.collect

    def collect_after_a_signal(*args, **kwargs):
        os.kill(os.getpid(), signal.SIGINT)  # caught: collect stops before its first goal
        return real_collect(*args, **kwargs)

    monkeypatch.setattr(train3d_mod, "collect", collect_after_a_signal)
    stopped = train(str(preset), out=early, progress=False)
    monkeypatch.undo()
    assert stopped["interrupted"] and stopped["rounds_done"] == 0 and stopped["best_model"] is None
    redone = train(str(preset), out=early, progress=False, resume=True)
    untimed = [[{k: v for k, v in row.items() if k != "seconds"} for row in run["history"]]
               for run in (redone, summary)]  # fmt: skip
    assert untimed[0] == untimed[1] and not redone["interrupted"]
    model = str(out / "best_model.zip")
    assert policy3d_env_options(model) == {"action_space": "discrete", "surfaces": 4}
    env = VineNav3DEnv()
    act = make_policy3d(model, 0, env)
    obs, _ = env.reset(seed=0, options={"goal": (1.5, 0.3, 0.2)})
    for _ in range(3):
        a = act(obs, env)
        assert 0 <= a < 26
        obs, *_ = env.step(a)
    with pytest.raises(ValueError, match="timesteps: not an option of a 3D preset"):
        train(str(preset), out=tmp_path / "other", timesteps=10, progress=False)


def test_shipped_3d_agents_take_the_recorded_actions():
    import importlib.util
    from pathlib import Path

    golden = Path(__file__).parent / "golden"
    spec = importlib.util.spec_from_file_location("make_agents3d", golden / "make_agents3d.py")
    maker = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(maker)
    recorded = json.loads((golden / "agents3d.json").read_text())
    now = maker.record_agents3d()
    assert sorted(now) == sorted(recorded) == ["3d-obstacle", "3d-varying-goal"]
    for name, rows in recorded.items():
        for a, b in zip(now[name], rows, strict=True):
            assert a["goal"] == b["goal"]
            assert a["actions"] == b["actions"], (name, b["goal"])
            assert a["success"] == b["success"]


def test_a_model_of_the_18_unit_rate_actions_acts_in_the_26_action_env(tmp_path):
    import gymnasium as gym
    from stable_baselines3 import DQN

    from vine_mujoco.rl.policies3d import make_policy3d, policy3d_env_options

    class Unit18(VineNav3DEnv):
        def __init__(self):
            super().__init__()
            self.action_space = gym.spaces.Discrete(18)

    path = tmp_path / "unit18.zip"
    DQN("MlpPolicy", Unit18(), learning_starts=10, seed=0).save(path)
    assert policy3d_env_options(str(path)) == {"action_space": "discrete", "surfaces": 4}
    env = VineNav3DEnv()
    act = make_policy3d(str(path), 0, env)
    obs, _ = env.reset(seed=0)
    assert 0 <= act(obs, env) < 18
