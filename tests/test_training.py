import json

import numpy as np
import pytest
import yaml
from helpers import run_cli
from stable_baselines3 import DQN

from vine_mujoco.envs.nav import VineNavEnv
from vine_mujoco.report import make_report
from vine_mujoco.rl.evaluate import evaluate, read_goals
from vine_mujoco.rl.presets import check_preset, list_presets, load_preset
from vine_mujoco.rl.train import train

FIELDS = (
    "success_rate",
    "success_rate_reachable",
    "steps",
    "return",
    "final_distance_m",
    "step_ratio_to_planner",
)


def tiny_preset(tmp_path, base="varying-goal", **over):
    p = load_preset(base)
    p.pop("name")
    p.update({"timesteps": 400, "eval": {"freq": 200, "episodes": 2, "max_steps": 20}})
    p["env"]["backend"] = "analytic"
    p["dqn"]["buffer_size"] = 1000
    p.update(over)
    path = tmp_path / "tiny.yaml"
    path.write_text(yaml.safe_dump(p))
    return path


def test_shipped_presets_include_the_papers_three_and_ours():
    names = list_presets()
    for n in (
        "paper-fixed-goal",
        "paper-varying-goal",
        "paper-obstacle",
        "fixed-goal",
        "varying-goal",
        "obstacle",
    ):
        assert n in names
    paper = load_preset("paper-obstacle")
    assert paper["dqn"]["buffer_size"] == 20000 and paper["dqn"]["batch_size"] == 64
    assert paper["dqn"]["gamma"] == 0.5 and paper["learning_starts_episodes"] == 20
    assert paper["exploration"] == {"initial": 1.0, "per_episode": 0.05, "final": 0.0}
    assert load_preset("paper-fixed-goal")["dqn"]["learning_rate"] == 0.1


def test_smoke_training_in_a_subprocess_writes_logs_and_models(tmp_path):
    out = tmp_path / "run"
    res = run_cli(
        "train",
        "--preset",
        tiny_preset(tmp_path),
        "--out",
        out,
        "--seed",
        "3",
        "--no-progress",
        timeout=300,
    )
    assert res.returncode == 0, res.stderr
    summary = json.loads(res.stdout)
    assert summary["timesteps"] == 400 and summary["backend"] == "analytic"
    for f in (
        "monitor.csv",
        "progress.csv",
        "eval.csv",
        "best_model.zip",
        "final_model.zip",
        "config.json",
        "checkpoints/latest.zip",
        "checkpoints/latest_replay.pkl",
    ):
        assert (out / f).is_file(), f
    assert list(out.glob("events.out.tfevents.*"))
    # resume continues from the checkpoint to a larger budget
    res = run_cli(
        "train",
        "--preset",
        tiny_preset(tmp_path),
        "--out",
        out,
        "--resume",
        "--timesteps",
        "600",
        "--no-progress",
        timeout=300,
    )
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["timesteps"] == 600


def test_paper_schedule_decays_epsilon_per_episode_and_learns_after_20_episodes(tmp_path):
    path = tiny_preset(tmp_path, base="paper-varying-goal", timesteps=2500)
    summary = train(str(path), out=tmp_path / "p", progress=False)
    model = DQN.load(tmp_path / "p" / "final_model.zip", device="cpu")
    assert summary["episodes"] >= 21  # 100-step episodes (or shorter on success)
    assert model.exploration_rate == 0.0  # 1.0 - 0.05 x 20 episodes
    lines = (tmp_path / "p" / "monitor.csv").read_text().splitlines()[2:]
    steps_before_learning = sum(int(float(r.split(",")[1])) for r in lines[:20])
    assert model.learning_starts == steps_before_learning
    assert model._n_updates == summary["timesteps"] - steps_before_learning  # train_freq 1


def test_saved_model_round_trip_gives_identical_actions(tmp_path):
    summary = train(str(tiny_preset(tmp_path)), out=tmp_path / "r", progress=False)
    a = DQN.load(summary["best_model"], device="cpu")
    a.save(tmp_path / "copy.zip")
    b = DQN.load(tmp_path / "copy.zip", device="cpu")
    env = VineNavEnv(backend="analytic")
    obs = np.array([env.reset(seed=s)[0] for s in range(50)])
    np.testing.assert_array_equal(
        a.predict(obs, deterministic=True)[0], b.predict(obs, deterministic=True)[0]
    )


def test_evaluation_json_has_every_field_and_the_same_seed_gives_the_same_json(tmp_path):
    kw = dict(
        scenario="varying-goal",
        episodes=6,
        seed=5,
        backend="analytic",
        cache_dir=tmp_path,
        progress=False,
        max_steps=60,
    )
    a = evaluate("greedy", **kw)
    b = evaluate("greedy", **kw)
    assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)
    for who in ("policy", "planner"):
        for f in FIELDS:
            assert f in a[who], (who, f)
        assert set(a[who]["steps"]) >= {"median", "p90"}
    assert a["planner"]["success_rate_reachable"] == 1.0
    # the greedy policy never beats the optimal planner
    for p, q in zip(a["episodes"], a["planner_episodes"], strict=True):
        if p["success"]:
            assert q["success"] and q["steps"] <= p["steps"]


def test_planner_policy_evaluates_exactly_as_its_table_predicts(tmp_path):
    res = evaluate(
        "planner",
        scenario="varying-goal",
        episodes=8,
        seed=1,
        backend="analytic",
        cache_dir=tmp_path,
        progress=False,
    )
    assert res["policy"] == res["planner"]


def test_read_goals_accepts_a_header_and_rejects_malformed_lines(tmp_path):
    f = tmp_path / "g.csv"
    f.write_text("x,y\n1,3\n2.5,-1\n")
    np.testing.assert_array_equal(read_goals(f), [[1, 3], [2.5, -1]])
    f.write_text("1,3\n2\n")
    with pytest.raises(ValueError, match="expected 'x,y'"):
        read_goals(f)
    f.write_text("1,3\nfoo,2\n")
    with pytest.raises(ValueError, match="expected numbers"):
        read_goals(f)


def test_report_writes_the_papers_figures(tmp_path):
    summary = train(str(tiny_preset(tmp_path)), out=tmp_path / "r", progress=False)
    ev = evaluate(
        summary["best_model"],
        scenario="fixed-goal",
        episodes=2,
        backend="analytic",
        cache_dir=tmp_path,
        progress=False,
        max_steps=40,
    )
    (tmp_path / "ev.json").write_text(json.dumps(ev))
    written = make_report(
        runs=[tmp_path / "r"],
        fixed_goal=tmp_path / "ev.json",
        heatmap=tmp_path / "ev.json",
        histogram=tmp_path / "ev.json",
        out_dir=tmp_path / "media",
    )
    assert {p.name for p in written} == {
        "learning_curves.png",
        "fixed_goal.png",
        "heatmap.png",
        "histograms.png",
    }
    assert all(p.stat().st_size > 10_000 for p in written)


@pytest.mark.parametrize(
    "args, message",
    [
        (["train", "--preset", "nope"], "preset must be one of"),
        (["evaluate", "--model", "missing.zip"], "does not exist"),
        (["evaluate", "--policy", "greedy", "--goals", "BAD"], "expected 'x,y'"),
        (["evaluate", "--policy", "greedy", "--episodes", "0"], "episodes must be"),
        (["train", "--preset", "fixed-goal", "--timesteps", "0"], "timesteps must be"),
    ],
)
def test_bad_training_and_evaluation_input_is_a_one_line_error(tmp_path, args, message):
    if "BAD" in args:
        bad = tmp_path / "bad.csv"
        bad.write_text("1,2,3\n")
        args = [str(bad) if a == "BAD" else a for a in args]
    res = run_cli(*args)
    assert res.returncode == 2
    assert message in res.stderr and len(res.stderr.strip().splitlines()) == 1


def test_arc_and_loop_features_match_the_closed_form_geometry():
    import torch

    from vine_mujoco.reference.kinematics import planar_tip
    from vine_mujoco.rl.features import ObservationFeatures

    env = VineNavEnv(backend="analytic")
    f = ObservationFeatures(env.observation_space, "loop")
    # goal on the free arc s = 2 m, kappa = 0.5; vine at s = 1.5 m, kappa = 0.3
    gx, gy = planar_tip(2.0, 0.5)
    # and a goal a quarter of the way round the kappa = +2 circle (centre (0, 0.5))
    obs = torch.tensor(
        [[1.5, 0.3, 0, 0, gx, gy, 0, 0, 1.0], [1.5, 0.3, 0, 0, 0.5, 0.5, 0, 0, 1.0]],
        dtype=torch.float32,
    )
    x = f(obs).double().numpy()
    tip = planar_tip(1.5, 0.3)
    np.testing.assert_allclose(x[0, 9:11] * 5, tip, atol=1e-5)
    np.testing.assert_allclose(x[0, 13] * 5, 2.0 - 1.5, atol=1e-5)  # s_goal - s
    np.testing.assert_allclose(x[0, 14] * 2, 0.5 - 0.3, atol=1e-5)  # kappa_goal - kappa
    # quarter circle = 0.25 x 2 pi x 0.5 m < s, so the next pass comes one loop later
    np.testing.assert_allclose(x[1, 15] * 5, 0.0, atol=1e-6)
    np.testing.assert_allclose(x[1, 16] * 5, np.pi / 4 + np.pi - 1.5, atol=1e-5)


def test_near_base_goal_oversampling_draws_goals_in_the_box():
    from vine_mujoco.rl.curricula import NearBaseGoals

    env = NearBaseGoals(VineNavEnv(backend="analytic"), 1.0, seed=0)
    goals = np.array([env.reset(seed=i)[0][4:6] for i in range(30)])
    assert goals[:, 0].min() >= 0 and goals[:, 0].max() <= 1
    assert np.abs(goals[:, 1]).max() <= 1
    env = NearBaseGoals(VineNavEnv(backend="analytic"), 0.0, seed=0)
    goals = np.array([env.reset(seed=i)[0][4:6] for i in range(30)])
    assert np.abs(goals[:, 1]).max() > 1  # the env's own uniform goals
    # with reachable_goals_only the near-base goals are reachable ones too
    from vine_mujoco.envs.nav import goal_reachable

    env = NearBaseGoals(VineNavEnv(backend="analytic", reachable_goals_only=True), 1.0, seed=0)
    goals = [env.reset(seed=i)[0][4:6] for i in range(30)]
    assert all(goal_reachable(float(x), float(y), env.unwrapped.config) for x, y in goals)


def test_reachable_evaluation_goals_are_reachable_and_seeded():
    from vine_mujoco.envs.nav import NavConfig, goal_reachable
    from vine_mujoco.envs.scenarios import sample_goals

    cfg = NavConfig(obstacles=((1.0, 2.0, 0.5),))
    goals = sample_goals(cfg, 40, 12345, reachable_only=True)
    assert goals.shape == (40, 2)
    assert all(goal_reachable(x, y, cfg) for x, y in goals)
    np.testing.assert_array_equal(goals, sample_goals(cfg, 40, 12345, reachable_only=True))
    uniform = sample_goals(cfg, 400, 12345)
    share = np.mean([goal_reachable(x, y, cfg) for x, y in uniform])
    assert 0.6 < share < 0.85  # about 72% of uniform goals are reachable


def test_preset_eval_reachable_goals_must_be_a_boolean(tmp_path):
    path = tiny_preset(tmp_path)
    p = yaml.safe_load(path.read_text())
    p["eval"]["reachable_goals"] = "yes"
    path.write_text(yaml.safe_dump(p))
    with pytest.raises(ValueError, match="eval.reachable_goals"):
        load_preset(str(path))


def test_training_reward_scales_the_papers_two_terms_separately():
    from vine_mujoco.rl.curricula import ScaleReward

    plain, scaled = (
        VineNavEnv(backend="analytic"),
        ScaleReward(VineNavEnv(backend="analytic"), 0.01, 0.005),
    )
    plain.reset(seed=2, options={"goal": (1.0, 1.2)})
    scaled.reset(seed=2, options={"goal": (1.0, 1.2)})
    for action in [1, 1, 1, 1, 5, 5, 5]:
        _, r, *_, info = plain.step(action)
        _, r_s, *_ = scaled.step(action)
        assert r == info["reward_goal"] + info["reward_distance"]
        assert r_s == pytest.approx(0.01 * info["reward_goal"] + 0.005 * info["reward_distance"])


def test_failed_goal_replay_replays_missed_goals_until_they_succeed():
    from gymnasium.wrappers import TimeLimit

    from vine_mujoco.rl.curricula import FailedGoalReplay

    env = FailedGoalReplay(TimeLimit(VineNavEnv(backend="analytic"), 3), p=1.0, seed=0)
    env.reset(seed=0, options={"goal": (3.0, -2.0)})  # out of reach in 3 steps
    for _ in range(3):
        *_, terminated, truncated, info = env.step(2)
    assert truncated and not info["is_success"]
    assert env.failed == [(3.0, -2.0)]
    _, info = env.reset()
    assert tuple(info["goal"]) == (3.0, -2.0)  # p = 1: the failed goal comes back
    env.failed = [(1.05, 0.0)]  # next to the start tip (1, 0.005): reached at once
    env.reset()
    *_, terminated, truncated, info = env.step(2)
    assert terminated and info["is_success"] and env.failed == []
    env.reset()  # an empty list: the env's own goal
    assert env.failed == []


def test_init_model_starts_training_from_the_given_agents_weights(tmp_path):
    import torch

    first = train(str(tiny_preset(tmp_path)), out=tmp_path / "a", progress=False)
    source = DQN.load(first["best_model"], device="cpu")
    # 300 steps: fewer than the 20 episodes before learning starts, so no update
    path = tiny_preset(tmp_path, timesteps=300, seed=1, init_model=first["best_model"])
    train(str(path), out=tmp_path / "b", progress=False)
    tuned = DQN.load(tmp_path / "b" / "final_model.zip", device="cpu").policy.state_dict()
    for name, value in source.policy.state_dict().items():
        assert torch.equal(value, tuned[name]), name
    fresh = tiny_preset(tmp_path, timesteps=300, seed=1)  # the same run without init_model
    train(str(fresh), out=tmp_path / "c", progress=False)
    other = DQN.load(tmp_path / "c" / "final_model.zip", device="cpu").policy.state_dict()
    assert not torch.equal(other["q_net.q_net.0.weight"], tuned["q_net.q_net.0.weight"])
    bad = tiny_preset(tmp_path, init_model=str(tmp_path / "missing.zip"))
    with pytest.raises(ValueError, match="init_model"):
        load_preset(str(bad))


def test_potential_shaping_pays_the_drop_in_distance_and_keeps_the_success_reward():
    from vine_mujoco.rl.curricula import ScaleReward

    env = ScaleReward(VineNavEnv(backend="analytic"), 0.01, 2.0, potential=True, gamma=0.9)
    _, info = env.reset(seed=0, options={"goal": (1.25, 0.0)})
    d_prev = info["distance"]
    for action in [2, 3, 3, 3]:  # hold, then grow towards the goal until it is reached
        _, r, terminated, _, info = env.step(action)
        d_next = 0.0 if terminated else info["distance"]
        assert r == pytest.approx(0.01 * info["reward_goal"] + 2.0 * (d_prev - 0.9 * d_next))
        d_prev = info["distance"]
        if terminated:
            break
    assert terminated and info["reward_goal"] == 1000.0
    with pytest.raises(ValueError, match="distance_reward"):
        check_preset({**load_preset("varying-goal"), "distance_reward": "linear"})


def test_mirrored_transitions_are_the_env_run_on_the_mirrored_goal():
    """What the mirrored buffer stores is what the env does with goal and turns mirrored."""
    import gymnasium as gym

    from vine_mujoco.rl.buffers import MirroredReplayBuffer

    env = VineNavEnv(backend="analytic")
    twin = VineNavEnv(backend="analytic", kappa0=-env.config.kappa0)  # the mirrored start
    obs, _ = env.reset(seed=0, options={"goal": (0.8, 1.1)})
    twin_obs, _ = twin.reset(seed=0, options={"goal": (0.8, -1.1)})
    buf = MirroredReplayBuffer(
        100, env.observation_space, gym.spaces.Discrete(6), device="cpu", n_envs=1
    )
    for action in [1, 1, 3, 0, 5, 4, 2]:
        nxt, r, done, _, info = env.step(action)
        buf.add(obs[None], nxt[None], np.array([action]), np.array([r]), np.array([done]), [{}])
        twin_nxt, twin_r, *_ = twin.step(int(MirroredReplayBuffer.ACTION[action]))
        i = buf.pos - 1  # the mirrored copy, next to the original
        assert int(buf.actions[i, 0, 0]) == int(MirroredReplayBuffer.ACTION[action])
        np.testing.assert_allclose(buf.next_observations[i, 0], twin_nxt, atol=1e-6)
        np.testing.assert_allclose(buf.observations[i - 1, 0], obs, rtol=0, atol=0)
        assert buf.rewards[i, 0] == buf.rewards[i - 1, 0]
        obs = nxt
    bad = {**load_preset("varying-goal"), "mirror_transitions": "yes"}
    with pytest.raises(ValueError, match="mirror_transitions"):
        check_preset(bad)


def test_hard_goals_are_the_goals_the_planner_needs_many_steps_for(tmp_path):
    from vine_mujoco.envs.nav import NavConfig
    from vine_mujoco.rl.curricula import HardGoals, hard_goal_pool
    from vine_mujoco.rl.planning import cached_search

    config = NavConfig(backend="analytic")
    pool = hard_goal_pool(config, 30, max_steps=40, n_candidates=400, cache_dir=tmp_path)
    table = cached_search(config, 40, tmp_path)
    steps = [table.fewest_steps((float(x), float(y))) for x, y in pool]
    assert 0 < len(pool) < 400 and all(s is not None and 30 <= s <= 40 for s in steps)
    with pytest.raises(ValueError, match="hard_goal_steps"):
        hard_goal_pool(config, 41, max_steps=40, n_candidates=50, cache_dir=tmp_path)
    env = HardGoals(VineNavEnv(backend="analytic"), 1.0, pool, seed=0)
    goals = np.array([env.reset(seed=i)[0][4:6] for i in range(20)], dtype=float)
    assert all(np.min(np.abs(pool - g).max(axis=1)) < 1e-6 for g in goals)
    env = HardGoals(VineNavEnv(backend="analytic"), 0.0, pool, seed=0)
    goals = np.array([env.reset(seed=i)[0][4:6] for i in range(20)], dtype=float)
    assert not any(np.min(np.abs(pool - g).max(axis=1)) < 1e-6 for g in goals)
    with pytest.raises(ValueError, match="hard_goals must be in"):
        check_preset({**load_preset("obstacle"), "hard_goals": 1.5})
