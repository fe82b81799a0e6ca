"""Continuous steering: the action box, the algorithms, the success radius, the lower bound."""

import functools
import json
import re

import gymnasium as gym
import numpy as np
import pytest
import torch
import yaml
from gymnasium.utils.env_checker import check_env
from helpers import cli
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from vine_mujoco.config.obstacles import PAPER_OBSTACLE
from vine_mujoco.config.task import NavConfig
from vine_mujoco.envs.nav import VineNavEnv
from vine_mujoco.reference.kinematics import planar_tip
from vine_mujoco.rl.agents import agent_env_options, check_agent_file, load_agent
from vine_mujoco.rl.buffers import MirroredReplayBuffer
from vine_mujoco.rl.evaluate import evaluate
from vine_mujoco.rl.planning import lower_bound_steps
from vine_mujoco.rl.presets import PRESET_DIR
from vine_mujoco.rl.train import train

# the discrete actions' rates as points of the box: (steer, grow)
CORNERS = {0: (1, -1), 1: (1, 1), 2: (0, -1), 3: (0, 1), 4: (-1, -1), 5: (-1, 1)}


@pytest.mark.parametrize("backend", ["mujoco", "analytic"])
def test_box_corners_give_the_discrete_actions_trajectories_exactly(backend):
    kw = {"backend": backend, "obstacles": [PAPER_OBSTACLE]}
    box = gym.make("vine_mujoco/VineNav-v2", action_space="continuous", **kw)
    six = gym.make("vine_mujoco/VineNav-v2", **kw)
    assert box.action_space == gym.spaces.Box(-1, 1, (2,), np.float32)
    box.reset(seed=3, options={"goal": (2.0, 2.0)})
    six.reset(seed=3, options={"goal": (2.0, 2.0)})
    # bend into the paper's obstacle (s = 3 m, kappa = 1 1/m), then random actions
    actions = [1] * 20 + [0] * 30 + list(np.random.default_rng(0).integers(6, size=15))
    touched = False
    for a in actions:
        o1, r1, t1, _, i1 = box.step(np.array(CORNERS[int(a)], dtype=np.float32))
        o2, r2, t2, _, i2 = six.step(int(a))
        assert np.array_equal(o1, o2) and r1 == r2 and t1 == t2
        assert np.array_equal(i1["tip"], i2["tip"]) and i1["blocked"] == i2["blocked"]
        touched = touched or bool(i1["contacts"])
    assert touched  # the sequence reached the obstacle


def test_intermediate_actions_map_linearly_to_the_rates():
    env = VineNavEnv(backend="analytic", action_space="continuous")
    env.reset(seed=0)
    obs, *_ = env.step(np.array([0.5, 0.0], dtype=np.float32))
    # steer 0.5 -> 0.5 * 0.2 1/m/s; grow 0 -> half of 1.0 m/s
    assert obs[3] == pytest.approx(0.1, abs=1e-6) and obs[2] == pytest.approx(0.5, abs=1e-6)
    assert obs[0] == pytest.approx(1.05, abs=1e-6)
    assert obs[1] == pytest.approx(0.01 + 0.01, abs=1e-6)


@pytest.mark.parametrize("backend", ["mujoco", "analytic"])
def test_continuous_env_passes_both_checkers(backend):
    env = gym.make(
        "vine_mujoco/VineNav-v2",
        backend=backend,
        action_space="continuous",
        obstacles=[PAPER_OBSTACLE],
    )
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env.unwrapped)


@pytest.mark.parametrize(
    "action, message",
    [
        ([np.nan, 0.0], "action must be finite"),
        ([0.0, np.inf], "action must be finite"),
        ([0.0, 1.5], "action must lie in [-1, 1]"),
        ([1.0, 0.0, 0.0], "action must be 2 numbers"),
        (3, "action must be 2 numbers"),
    ],
)
def test_bad_continuous_actions_are_refused(action, message):
    env = VineNavEnv(backend="analytic", action_space="continuous")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=message.replace("[", r"\[")):
        env.step(action)


def test_unknown_action_space_is_refused():
    with pytest.raises(ValueError, match="action_space must be one of"):
        VineNavEnv(action_space="box")


def test_mirrored_buffer_flips_the_steering_of_continuous_actions():
    env = VineNavEnv(action_space="continuous")
    buf = MirroredReplayBuffer(10, env.observation_space, env.action_space)
    obs = np.arange(9, dtype=np.float32)[None]
    buf.add(
        obs,
        obs,
        np.array([[0.3, -0.4]], dtype=np.float32),
        np.array([1.0]),
        np.array([False]),
        [{}],
    )
    assert np.allclose(buf.actions[:2, 0], [[0.3, -0.4], [-0.3, -0.4]])
    assert np.allclose(buf.observations[1, 0], obs[0] * MirroredReplayBuffer.OBS_SIGN)


# --- the lower bound -----------------------------------------------------------------
@functools.cache
def fine_grid():
    """Tips and step counts of a fine (s, kappa) grid over the task's limits (2.5 mm, 1.25e-3)."""
    c = NavConfig()
    ds, dk = c.growth_rate * c.dt, c.curvature_rate * c.dt
    S, K = np.meshgrid(
        np.linspace(c.s0, c.s_max, 1601), np.linspace(-c.kappa_max, c.kappa_max, 3201)
    )
    n = np.maximum(np.ceil((S - c.s0) / ds - 1e-9), np.ceil(np.abs(K - c.kappa0) / dk - 1e-9))
    return planar_tip(S, K).reshape(-1, 2), n.ravel()


def brute_force_bound(goal, radius):
    """Fewest steps over the fine grid whose tip is within ``radius`` of ``goal``."""
    tip, n = fine_grid()
    ok = np.hypot(tip[:, 0] - goal[0], tip[:, 1] - goal[1]) < radius
    return max(1, int(n[ok].min())) if ok.any() else None  # success is judged after a step


@pytest.mark.parametrize("radius", [0.1, 0.02])
def test_lower_bound_matches_brute_force_on_a_fine_grid(radius):
    c = NavConfig()
    rng = np.random.default_rng(7)
    goals = [(rng.uniform(0, 4), rng.uniform(-4, 4)) for _ in range(3)] + [(1.0, 3.0), (0.3, 0.9)]
    for g in goals:
        assert lower_bound_steps(c, g, radius) == brute_force_bound(g, radius), g


def test_lower_bound_golden_values():
    c = NavConfig()
    assert lower_bound_steps(c, (1.0, 0.0)) == 1  # the start tip is there: one step (hold)
    assert lower_bound_steps(c, (4.0, 0.0)) == 29  # straight growth: 2.9 m of 0.1 m steps
    assert lower_bound_steps(c, (1.0, 3.0)) == 31  # the planner's 31 (lattice facts)
    assert lower_bound_steps(c, (-3.0, 0.0)) is None  # behind the base: no arc


# --- the algorithms ------------------------------------------------------------------
def tiny(tmp_path, algo, **env):
    """A few hundred steps of ``algo`` on the continuous varying-goal task."""
    p = yaml.safe_load((PRESET_DIR / "sac-varying-goal.yaml").read_text())
    p["algorithm"]["name"] = algo
    p["algorithm"]["kwargs"] = {"buffer_size": 1000, "batch_size": 32, "train_freq": 4}
    p["algorithm"]["net_arch"] = [32, 32]
    p["algorithm"].pop("action_noise", None)
    if algo in ("TD3", "DDPG"):
        p["algorithm"]["action_noise"] = 0.1
    p.update(
        timesteps=300,
        max_episode_steps=50,
        exploration={"learning_starts_episodes": 1},
        eval={"frequency": 300, "episodes": 2, "max_steps": 20},
    )
    p["env"].update(env)
    path = tmp_path / f"{algo}.yaml"
    path.write_text(yaml.safe_dump(p))
    return path


def evaluate_twice(model, tmp_path):
    """Two evaluations of ``model`` on the same short goal set (they must agree)."""
    kw = dict(
        scenario="varying-goal",
        episodes=2,
        max_steps=15,
        seed=4,
        backend="analytic",
        cache_dir=tmp_path / "cache",
        progress=False,
    )
    return evaluate(str(model), **kw), evaluate(str(model), **kw)


@pytest.mark.parametrize("algo", ["SAC", "TD3", "DDPG", "TQC"])
def test_each_algorithm_trains_saves_loads_and_evaluates_deterministically(tmp_path, algo):
    summary = train(tiny(tmp_path, algo), out=tmp_path / "run", progress=False)
    model = tmp_path / "run" / "final_model.zip"
    assert summary["timesteps"] == 300 and model.is_file()
    assert (
        check_agent_file(model) == algo and agent_env_options(model)["action_space"] == "continuous"
    )
    assert type(load_agent(model)).__name__ == algo
    a, b = evaluate_twice(model, tmp_path)
    assert json.dumps(a) == json.dumps(b)
    assert a["action_space"] == "continuous"
    assert all(len(act) == 2 for e in a["episodes"] for act in e["actions"])
    assert "lower_bound_steps" in a["episodes"][0]


def test_evaluate_runs_planner_and_policy_at_the_success_radius(tmp_path):
    kw = dict(
        scenario="varying-goal",
        max_steps=60,
        seed=1,
        backend="analytic",
        cache_dir=tmp_path / "cache",
        progress=False,
        goals=np.array([[3.0, 1.0]]),
    )
    wide = evaluate("planner", **kw)
    fine = evaluate("planner", success_radius=0.02, **kw)
    assert wide["success_radius"] == 0.1 and fine["success_radius"] == 0.02
    assert (
        fine["planner_episodes"][0]["final_distance_m"] <= 0.02
        or not fine["planner_episodes"][0]["success"]
    )
    ep = wide["planner_episodes"][0]
    assert ep["success"] and ep["final_distance_m"] < 0.1
    bound = ep["lower_bound_steps"]
    assert bound == lower_bound_steps(NavConfig(), (3.0, 1.0)) and bound <= ep["steps"]
    assert wide["planner"]["step_ratio_to_lower_bound"] == pytest.approx(ep["steps"] / bound)
    with pytest.raises(ValueError, match="success_radius must be"):
        evaluate("planner", success_radius=-1.0, **kw)


@pytest.mark.parametrize(
    "edit, message",
    [
        ({"env": {"action_space": "discrete"}}, "env.action_space: SAC acts in the continuous"),
        ({"algorithm": {"name": "DQN"}}, "env.action_space: DQN acts in the discrete"),
        ({"exploration": {"fraction": 0.2}}, "exploration.fraction: epsilon-greedy"),
        ({"algorithm": {"kwargs": {"policy_delay": 2}}}, "SAC takes no keyword 'policy_delay'"),
        ({"algorithm": {"kwargs": {"action_noise": 0.1}}}, "kwargs.action_noise: set by"),
        ({"algorithm": {"action_noise": -0.1}}, "action_noise must be > 0"),
        ({"algorithm": {"actor_average": 1.0}}, "actor_average must be in (0, 1)"),
        ({"algorithm": {"actor_average": 0}}, "actor_average must be in (0, 1)"),
    ],
)
def test_bad_continuous_presets_are_one_line_errors(tmp_path, capsys, edit, message):
    p = yaml.safe_load(tiny(tmp_path, "SAC").read_text())
    for section, values in edit.items():
        p[section].update(values)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(p))
    code, err = cli(["train", "--preset", str(path), "--out", str(tmp_path / "run")], capsys)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "run").exists()


def test_dqn_has_no_actor_to_average():
    from vine_mujoco.config.training import AlgorithmConfig

    with pytest.raises(ValueError, match="actor_average: DQN has no actor"):
        AlgorithmConfig(name="DQN", actor_average=0.001)


def _actor(path):
    return {k: v.clone() for k, v in load_agent(path).actor.state_dict().items()}


def _close(a, b, tol):
    return all(torch.allclose(a[k], b[k], atol=tol, rtol=0) for k in a)


def test_actor_average_moves_by_its_rate_per_gradient_step_and_swaps_back():
    from stable_baselines3 import DDPG

    from vine_mujoco.rl.callbacks import ActorAverage

    env = VineNavEnv(action_space="continuous", backend="analytic")
    model = DDPG("MlpPolicy", env, policy_kwargs={"net_arch": [8]}, device="cpu", seed=0)
    avg = ActorAverage(0.1)
    avg.init_callback(model)
    avg.on_training_start({}, {})
    start = {k: v.clone() for k, v in model.actor.state_dict().items()}
    with torch.no_grad():
        for p in model.actor.parameters():
            p.add_(0.05)
    model._n_updates = 1
    avg.update()
    assert _close(avg.average, {k: v + 0.1 * 0.05 for k, v in start.items()}, 1e-6)
    with torch.no_grad():
        for p in model.actor.parameters():
            p.add_(0.05)
    model._n_updates = 4  # three steps seen at once: 1 - 0.9**3 of the way
    avg.update()
    moved = 0.1 + (1 - 0.9**3) * (2.0 - 0.1)
    assert _close(avg.average, {k: v + 0.05 * moved for k, v in start.items()}, 1e-6)
    obs, _ = env.reset(seed=3)
    live_action = model.predict(obs, deterministic=True)[0]
    live = {k: v.clone() for k, v in model.actor.state_dict().items()}
    with avg.swapped():
        assert _close(model.actor.state_dict(), avg.average, 0.0)
        assert not np.array_equal(model.predict(obs, deterministic=True)[0], live_action)
    assert _close(model.actor.state_dict(), live, 0.0)  # the live weights back, exactly


def test_best_model_holds_the_actor_average_and_resume_continues_it(tmp_path):
    p = yaml.safe_load(tiny(tmp_path, "DDPG").read_text())
    # a rate so small that the average stays at the starting actor while training moves it
    p["algorithm"]["actor_average"] = 1e-6
    p.update(timesteps=600, eval={"frequency": 200, "episodes": 2, "max_steps": 20})
    path = tmp_path / "avg.yaml"
    path.write_text(yaml.safe_dump(p))
    out = tmp_path / "run"
    first = train(path, out=out, timesteps=300, progress=False)
    saved = torch.load(out / "checkpoints" / "latest_average.pt", weights_only=True)
    assert saved["gradient_steps"] == first["gradient_steps"] > 0
    live = _actor(out / "checkpoints" / "latest.zip")
    assert not _close(saved["weights"], live, 1e-4)  # training moved the actor, not the average
    summary = train(path, out=out, resume=True, progress=False)
    assert summary["timesteps"] == 600
    after = torch.load(out / "checkpoints" / "latest_average.pt", weights_only=True)
    assert after["gradient_steps"] == summary["gradient_steps"] > first["gradient_steps"]
    # resumed from the saved average, not restarted from the resumed actor
    assert _close(after["weights"], saved["weights"], 1e-5)
    assert _close(_actor(out / "best_model.zip"), after["weights"], 1e-5)
    assert not _close(_actor(out / "final_model.zip"), after["weights"], 1e-4)
    bad = {k: v[:1] for k, v in after["weights"].items()}
    torch.save({**after, "weights": bad}, out / "checkpoints" / "latest_average.pt")
    with pytest.raises(ValueError, match="latest_average.pt' does not fit the model's actor"):
        train(path, out=out, resume=True, timesteps=700, progress=False)
    (out / "checkpoints" / "latest_average.pt").unlink()
    with pytest.raises(ValueError, match="resume: cannot read the actor's average"):
        train(path, out=out, resume=True, timesteps=700, progress=False)


def test_eval_at_start_scores_the_starting_model_and_keeps_it_until_beaten(tmp_path):
    start = tmp_path / "start"
    train(tiny(tmp_path, "DDPG"), out=start, progress=False)
    p = yaml.safe_load(tiny(tmp_path, "DDPG").read_text())
    p["algorithm"]["init_model"] = str(start / "final_model.zip")
    p["exploration"] = {"learning_starts_episodes": 1000}  # no gradient step: nothing beats it
    p.update(
        timesteps=50, eval={"frequency": 1000, "episodes": 2, "max_steps": 20, "at_start": True}
    )
    path = tmp_path / "tune.yaml"
    path.write_text(yaml.safe_dump(p))
    with pytest.warns(UserWarning, match="no gradient step"):
        summary = train(path, out=tmp_path / "run", progress=False)
    rows = (tmp_path / "run" / "eval.csv").read_text().splitlines()[1:]
    assert [r.split(",")[0] for r in rows] == ["0"]  # the start, and no later one (unchanged)
    assert summary["best_eval"]["success_rate"] == float(rows[0].split(",")[1])
    assert _close(_actor(tmp_path / "run" / "best_model.zip"), _actor(start / "final_model.zip"), 0)


def test_a_model_of_the_other_action_space_is_refused(tmp_path, capsys):
    from vine_mujoco.rl.policies import sb3_policy

    with pytest.raises(ValueError, match="acts in Discrete"):
        sb3_policy("models/agents/varying-goal.zip", VineNavEnv(action_space="continuous"))
    path = tiny(tmp_path, "SAC")
    p = yaml.safe_load(path.read_text())
    p["algorithm"]["init_model"] = "models/agents/varying-goal.zip"
    path.write_text(yaml.safe_dump(p))
    code, err = cli(["train", "--preset", str(path), "--out", str(tmp_path / "run")], capsys)
    assert code == 2 and "algorithm.init_model" in err and "acts in Discrete(6)" in err, err


# --- the goal-conditioned env and HER --------------------------------------------------
@pytest.mark.parametrize("backend", ["mujoco", "analytic"])
def test_goal_env_rewards_are_compute_reward_and_it_passes_both_checkers(backend):
    env = gym.make(
        "vine_mujoco/VineNavGoal-v2",
        backend=backend,
        action_space="continuous",
        obstacles=[PAPER_OBSTACLE],
        goal_weight=0.01,
        distance_weight=0.01,
    )
    base = env.unwrapped
    check_env(base, skip_render_check=True)
    sb3_check_env(base)
    obs, _ = env.reset(seed=2, options={"goal": (1.0, 3.0)})
    paper = VineNavEnv(
        backend=backend, obstacles=[PAPER_OBSTACLE], goal_weight=0.01, distance_weight=0.01
    )
    ref, _ = paper.reset(seed=2, options={"goal": (1.0, 3.0)})
    for k in range(31):  # the paper's 31 steps to (1, 3): 30 x bend left and grow, grow
        a = CORNERS[1] if k < 30 else CORNERS[3]
        obs, r, term, _, info = env.step(np.array(a, dtype=np.float32))
        ref, r_ref, term_ref, _, _ = paper.step(1 if k < 30 else 3)
        assert r == base.compute_reward(obs["achieved_goal"], obs["desired_goal"], info)
        assert r == info["reward_goal"] + info["reward_distance"]
        assert r == pytest.approx(r_ref, rel=1e-5) and term == term_ref
        assert np.array_equal(obs["observation"], ref[[0, 1, 2, 3, 6, 7]])
    assert term and info["is_success"]
    # vectorised over a batch of relabelled goals
    tips = np.array([[1.0, 3.0], [1.0, 2.0], [0.0, 0.0]], dtype=np.float32)
    goals = np.tile(np.array([1.0, 3.0], dtype=np.float32), (3, 1))
    rewards = base.compute_reward(tips, goals, [{}] * 3)
    assert (
        rewards.shape == (3,) and rewards[0] == 10.0 and rewards[1] < 0 and rewards[2] < rewards[1]
    )


def test_goal_observation_is_refused_where_it_cannot_work():
    with pytest.raises(ValueError, match="use vine_mujoco.envs.GoalVineNavEnv"):
        VineNavEnv(observation="goal")
    with pytest.raises(ValueError, match="needs distance_reward 'paper'"):
        gym.make("vine_mujoco/VineNavGoal-v2", distance_reward="potential")


def test_sac_with_her_trains_saves_loads_and_evaluates(tmp_path):
    path = tiny(tmp_path, "SAC", observation="goal")
    p = yaml.safe_load(path.read_text())
    p["algorithm"].update(policy="MultiInputPolicy", her_goals=4, mirror_transitions=False)
    path.write_text(yaml.safe_dump(p))
    train(path, out=tmp_path / "run", progress=False)
    model = tmp_path / "run" / "final_model.zip"
    assert agent_env_options(model) == {"action_space": "continuous", "observation": "goal"}
    assert type(load_agent(model).replay_buffer).__name__ == "DictReplayBuffer"  # acting only
    a, b = evaluate_twice(model, tmp_path)
    assert json.dumps(a) == json.dumps(b) and a["observation"] == "goal"
    # resuming keeps the HER buffer (it needs the env)
    summary = train(path, out=tmp_path / "run", timesteps=400, resume=True, progress=False)
    assert summary["timesteps"] >= 400


@pytest.mark.parametrize(
    "algorithm, env, message",
    [
        ({"her_goals": 4, "mirror_transitions": False}, {}, "her_goals: needs env.observation"),
        ({"policy": "MultiInputPolicy"}, {}, "algorithm.policy: env.observation 'paper' needs"),
        ({}, {"observation": "goal"}, "algorithm.policy: env.observation 'goal' needs"),
        (
            {"policy": "MultiInputPolicy", "her_goals": 2, "mirror_transitions": True},
            {"observation": "goal"},
            "her_goals does not combine with mirror_transitions",
        ),
    ],
)
def test_bad_her_presets_are_refused(tmp_path, algorithm, env, message):
    from vine_mujoco.rl.presets import load_preset

    path = tiny(tmp_path, "SAC", **env)
    p = yaml.safe_load(path.read_text())
    p["algorithm"].update(algorithm)
    path.write_text(yaml.safe_dump(p))
    with pytest.raises(ValueError, match=message):
        load_preset(path)


def test_success_terminates_false_goes_on_paying_the_success_term():
    kw = dict(backend="analytic", goal=(1.0, 3.0), goal_weight=0.01, distance_weight=0.01)
    ends, goes_on = VineNavEnv(**kw), VineNavEnv(success_terminates=False, **kw)
    for env in (ends, goes_on):
        env.reset(seed=0)
    plan = [1] * 30 + [3]  # the paper's 31 steps to (1, 3)
    for a in plan:
        _, r1, t1, _, i1 = ends.step(a)
        _, r2, t2, _, i2 = goes_on.step(a)
        assert r1 == r2 and i1["is_success"] == i2["is_success"]
    assert t1 and not t2 and i2["is_success"] and r2 == 10.0
    _, r3, t3, _, i3 = goes_on.step(2)  # hold: still within d_max, paid again
    assert r3 == 10.0 and not t3 and i3["is_success"]
    from vine_mujoco.rl.resolve import eval_config

    assert eval_config(goes_on.config).success_terminates  # evaluation always ends


def test_init_models_that_do_not_fit_are_one_line_errors_leaving_no_run(tmp_path, capsys):
    base = tiny(tmp_path, "TD3")
    train(base, out=tmp_path / "td3", progress=False)
    cases = {
        "SAC": ("is a TD3 agent, the preset trains SAC", {}),
        "TD3": ("does not fit the preset's", {"net_arch": [16, 16]}),
    }
    for algo, (message, algorithm) in cases.items():
        p = yaml.safe_load(tiny(tmp_path, algo).read_text())
        p["algorithm"].update(init_model=str(tmp_path / "td3" / "final_model.zip"), **algorithm)
        path = tmp_path / f"init-{algo}.yaml"
        path.write_text(yaml.safe_dump(p))
        out = tmp_path / f"run-{algo}"
        code, err = cli(
            ["train", "--preset", str(path), "--out", str(out), "--no-progress"], capsys
        )
        assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err
        assert not out.exists()  # a failed start leaves nothing to block the next one


def test_keywords_the_algorithm_refuses_when_built_leave_no_run(tmp_path, capsys):
    p = yaml.safe_load(tiny(tmp_path, "SAC").read_text())
    p["algorithm"]["kwargs"]["target_entropy"] = "lots"
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(p))
    code, err = cli(["train", "--preset", str(path), "--out", str(tmp_path / "run")], capsys)
    assert code == 2 and "algorithm.kwargs: SAC refused them" in err, err
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"policy_delay": 0}, "kwargs.policy_delay must be an integer >= 1"),
        ({"ent_coef": "banana"}, "kwargs.ent_coef must be a number > 0, 'auto' or 'auto_X'"),
        ({"ent_coef": -5}, "kwargs.ent_coef must be > 0"),
        ({"top_quantiles_to_drop_per_net": 100}, "top_quantiles_to_drop_per_net must be"),
        ({"target_policy_noise": -0.1}, "kwargs.target_policy_noise must be >= 0"),
    ],
)
def test_continuous_keywords_out_of_range_are_refused(tmp_path, kwargs, message):
    from vine_mujoco.rl.presets import load_preset

    p = yaml.safe_load(tiny(tmp_path, "SAC").read_text())
    p["algorithm"]["kwargs"].update(kwargs)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(p))
    with pytest.raises(ValueError, match=re.escape(message)):
        load_preset(path)


def test_train_freq_per_episode_from_yaml_trains(tmp_path):
    p = yaml.safe_load(tiny(tmp_path, "SAC").read_text())
    p["algorithm"]["kwargs"]["train_freq"] = [1, "episode"]
    path = tmp_path / "episode.yaml"
    path.write_text(yaml.safe_dump(p))
    assert train(path, out=tmp_path / "run", progress=False)["timesteps"] >= 300


def test_a_planner_that_reaches_nothing_has_no_step_ratio(tmp_path):
    res = evaluate(
        "planner",
        scenario="varying-goal",
        max_steps=3,
        seed=0,
        backend="analytic",
        goals=np.array([[3.0, 3.0]]),
        cache_dir=tmp_path,
        progress=False,
    )
    assert res["reachable_goals"] == 0 and res["planner"]["step_ratio_to_planner"] is None


# The shipped continuous agent's deterministic episodes on MuJoCo (recorded when it
# shipped, vine_mujoco 0.10: the fine-tuned second stage): steps and final tip. Any
# change to the physics, the env or the agent that alters them fails here and must say why.
CONTINUOUS_AGENT_EPISODES = {
    (1.0, 3.0): (32, (0.9382631123901465, 2.9438305723936358)),
    (3.0, -1.0): (22, (2.9570078200229335, -0.9806123334175992)),
    (2.0, 1.0): (20, (1.976333208873794, 0.9361865527008322)),
}


CONTINUOUS_OBSTACLE_EPISODES = {  # with the paper's obstacle (0.13: the DDPG agent)
    (1.0, 3.0): (31, (0.9572963465181767, 2.910373509234504)),
    (0.5, 3.5): (41, (0.559902132880987, 3.4552976770766604)),
    (3.0, 1.0): (23, (2.9371399920210077, 0.9336681330071331)),
}
CONTINUOUS_PRECISE_EPISODES = {  # at d_max 0.02 m
    (1.0, 3.0): (35, (0.9975378459309044, 2.9939836141540845)),
    (3.0, -1.0): (26, (2.9831484166021367, -0.9917195715703574)),
    (2.0, 1.0): (24, (1.9915338130143192, 0.9861586572360987)),
}


@pytest.mark.parametrize(
    "name, episodes, env_options",
    [
        ("continuous-varying-goal", CONTINUOUS_AGENT_EPISODES, {}),
        ("continuous-obstacle", CONTINUOUS_OBSTACLE_EPISODES, {"obstacles": [PAPER_OBSTACLE]}),
        ("continuous-precise", CONTINUOUS_PRECISE_EPISODES, {"d_max": 0.02}),
    ],
)
def test_the_shipped_continuous_agents_reach_their_recorded_goals_in_the_recorded_steps(
    name, episodes, env_options
):
    from vine_mujoco.envs.episodes import run_episode
    from vine_mujoco.rl.policies import make_policy, policy_env_options

    zip_path = f"models/agents/{name}.zip"
    options = policy_env_options(zip_path)
    assert options == {"action_space": "continuous", "observation": "paper"}
    for goal, (steps, tip) in episodes.items():
        env = VineNavEnv(goal=goal, **options, **env_options)
        episode = run_episode(env, make_policy(zip_path, env=env), None, 0, 200)
        assert episode["success"] and len(episode["actions"]) == steps, goal
        np.testing.assert_allclose(env.unwrapped.backbone()[-1], tip, atol=1e-6)
