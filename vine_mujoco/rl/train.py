"""Train SB3 DQN agents on :class:`~vine_mujoco.envs.VineNavEnv` from YAML presets.

A preset (``vine_mujoco/rl/presets/NAME.yaml``) names the scenario, the environment
options, the DQN hyperparameters, the exploration schedule and the budget. The
``paper-*`` presets are the paper's settings (Section 3.3: replay 20,000 FIFO, batch
64, learning after 20 episodes, epsilon from 1.0 down by 0.05 per episode to 0,
gamma 0.5, Adam, learning rate 0.1, or 0.01 / 0.001 with the obstacle); the others are
ours, tuned to reach the README's targets.

Episode-based schedules (epsilon per episode, learning after N episodes) run in
:class:`EpisodeSchedule`, a callback. Outputs go to ``--out`` (default ``runs/NAME``):
``monitor.csv`` (one line per training episode: return ``r``, steps ``l``), SB3's
``progress.csv`` and TensorBoard events, ``eval.csv`` (periodic evaluation on a fixed
goal set), ``best_model.zip``, ``final_model.zip``, ``checkpoints/`` (model and replay
buffer, for ``--resume``) and ``config.json`` (the resolved preset and command).
"""

from __future__ import annotations

import json
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from gymnasium.wrappers import TimeLimit
from numpy.typing import NDArray
from stable_baselines3 import DQN
from stable_baselines3.common.callbacks import CallbackList
from stable_baselines3.common.logger import configure
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.utils import LinearSchedule, set_random_seed
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

from vine_mujoco.envs.nav import NavConfig, VineNavEnv
from vine_mujoco.envs.scenarios import SCENARIOS, sample_goals
from vine_mujoco.rl.agents import load_agent
from vine_mujoco.rl.buffers import MirroredReplayBuffer
from vine_mujoco.rl.callbacks import Checkpoints, EpisodeSchedule, GoalSetEval
from vine_mujoco.rl.curricula import (
    FailedGoalReplay,
    HardGoals,
    NearBaseGoals,
    ScaleReward,
    hard_goal_pool,
)
from vine_mujoco.rl.features import ObservationFeatures
from vine_mujoco.rl.presets import check_preset, load_preset


# --- training --------------------------------------------------------------------------
def env_config(preset: dict[str, Any], backend: str | None = None) -> NavConfig:
    """The training task of a preset."""
    spec = SCENARIOS[preset["scenario"]]
    env = dict(preset["env"])
    if backend is not None:
        env["backend"] = backend
    return NavConfig(goal=spec["goal"], obstacles=spec["obstacles"], **env)


def _make_env(
    config: NavConfig,
    max_steps: int,
    reward_scale: float,
    seed: int,
    monitor: str | None,
    near_base: float,
    distance_reward_scale: float,
    failed_goals: float = 0.0,
    potential: bool = False,
    gamma: float = 0.99,
    hard_goals: tuple[float, NDArray] | None = None,
):
    def thunk() -> gym.Env:
        env = VineNavEnv.from_config(config)
        if near_base > 0.0 and config.goal is None:
            env = NearBaseGoals(env, near_base, seed)
        if hard_goals is not None:  # only passed for sampled goals
            env = HardGoals(env, hard_goals[0], hard_goals[1], seed + 2)
        env = TimeLimit(env, max_episode_steps=max_steps)
        if failed_goals > 0.0 and config.goal is None:
            env = FailedGoalReplay(env, failed_goals, seed + 1)
        env = Monitor(env, monitor, info_keywords=("is_success",))
        if reward_scale != 1.0 or distance_reward_scale != reward_scale or potential:
            env = ScaleReward(env, reward_scale, distance_reward_scale, potential, gamma)
        env.reset(seed=seed)
        env.action_space.seed(seed)
        return env

    return thunk


def train(
    preset: str | dict[str, Any],
    out: str | Path | None = None,
    timesteps: int | None = None,
    n_envs: int | None = None,
    seed: int | None = None,
    backend: str | None = None,
    learning_rate: float | None = None,
    resume: bool = False,
    progress: bool = True,
) -> dict[str, Any]:
    """Train a DQN agent from a preset; returns a summary (paths, steps, seconds).

    Args:
        preset: Preset name, YAML path, or a preset mapping.
        out: Output directory (default ``runs/<preset name>``).
        timesteps: Override the preset's budget (environment steps).
        n_envs: Override the number of parallel environments.
        seed: Override the preset's seed (reaches numpy, torch and the envs).
        backend: Override the training backend (``mujoco`` or ``analytic``).
        learning_rate: Override the learning rate.
        resume: Continue from ``out/checkpoints/latest.zip`` and its replay buffer.
        progress: Show SB3's progress bar.
    """
    p = load_preset(preset) if isinstance(preset, str) else check_preset(dict(preset))
    p = json.loads(json.dumps(p))  # a private copy
    for key, value in (("timesteps", timesteps), ("n_envs", n_envs), ("seed", seed)):
        if value is not None:
            if isinstance(value, bool) or not isinstance(value, int) or value < (key != "seed"):
                raise ValueError(f"{key} must be an integer >= {int(key != 'seed')}, got {value!r}")
            p[key] = value
    if learning_rate is not None:
        if not (isinstance(learning_rate, (int, float)) and 0 < learning_rate < 10):
            raise ValueError(f"learning_rate must be in (0, 10), got {learning_rate!r}")
        p["dqn"]["learning_rate"] = float(learning_rate)
    config = env_config(p, backend)
    p["env"]["backend"] = config.backend
    out = Path(out) if out is not None else Path("runs") / p.get("name", "run")
    out.mkdir(parents=True, exist_ok=True)
    ckpt = out / "checkpoints" / "latest.zip"
    if resume and not ckpt.is_file():
        raise ValueError(f"resume: no checkpoint at {str(ckpt)!r}")
    if not resume:
        for stale in [out / "eval.csv", out / "progress.csv", *out.glob("*monitor.csv")]:
            stale.unlink(missing_ok=True)
    s = int(p["seed"])
    set_random_seed(s)
    torch.manual_seed(s)
    n = int(p["n_envs"])
    hard = None
    if p["hard_goals"] > 0.0 and config.goal is None:
        pool = hard_goal_pool(config, int(p["hard_goal_steps"]), seed=s)
        hard = (float(p["hard_goals"]), pool)
    thunks = [
        _make_env(
            config,
            p["max_episode_steps"],
            p["reward_scale"],
            s + 1000 * k,
            str(out / (f"env{k}.monitor.csv" if n > 1 else "monitor.csv")),
            float(p["near_base_goals"]),
            float(p["distance_reward_scale"]),
            float(p["failed_goal_replay"]),
            p["distance_reward"] == "potential",
            float(p["dqn"].get("gamma", 0.99)),
            hard,
        )
        for k in range(n)
    ]
    venv = DummyVecEnv(thunks) if n == 1 else SubprocVecEnv(thunks)
    kwargs = dict(p["dqn"])
    lr = kwargs.get("learning_rate", 1e-4)
    if isinstance(lr, list):  # [initial, final]: linear over the run
        kwargs["learning_rate"] = LinearSchedule(float(lr[0]), float(lr[1]), 1.0)
    kwargs["learning_starts"] = 0
    if p["mirror_transitions"]:
        kwargs["replay_buffer_class"] = MirroredReplayBuffer
    kwargs.setdefault("train_freq", 4)
    if resume:
        model = load_agent(ckpt, env=venv)
        model.load_replay_buffer(out / "checkpoints" / "latest_replay.pkl")
    else:
        model = DQN(
            "MlpPolicy",
            venv,
            seed=s,
            device="cpu",
            policy_kwargs={
                "net_arch": list(p["net_arch"]),
                "features_extractor_class": ObservationFeatures,
                "features_extractor_kwargs": {"features": p["features"]},
            },
            verbose=0,
            **kwargs,
        )
        if p["init_model"] is not None:  # fine-tuning: start from a trained agent's weights
            source = load_agent(p["init_model"])
            model.policy.load_state_dict(source.policy.state_dict())
    model.set_logger(configure(str(out), ["csv", "tensorboard"]))
    ex = p["exploration"]
    sched = EpisodeSchedule(
        p["learning_starts_episodes"],
        float(ex["initial"]),
        float(ex["final"]),
        per_episode=ex.get("per_episode"),
        fraction=ex.get("fraction"),
        total=int(p["timesteps"]),
    )
    eval_cfg = replace(config, goal_change_prob=0.0)
    if eval_cfg.goal is not None:
        goals = np.array([eval_cfg.goal])
    else:
        goals = sample_goals(
            eval_cfg, int(p["eval"]["episodes"]), 12345, p["eval"]["reachable_goals"]
        )
    evalcb = GoalSetEval(
        eval_cfg, goals, int(p["eval"]["freq"]), int(p["eval"]["max_steps"]), out, 12345
    )
    ckcb = Checkpoints(out, int(p["eval"]["freq"]))
    callbacks = [sched, evalcb, ckcb]
    p["command"] = {"resume": resume, "out": str(out)}
    (out / "config.json").write_text(json.dumps(p, indent=2))
    start = time.perf_counter()
    remaining = int(p["timesteps"]) - (model.num_timesteps if resume else 0)
    model.learn(
        total_timesteps=max(0, remaining),
        callback=CallbackList(callbacks),
        progress_bar=progress,
        reset_num_timesteps=not resume,
    )
    seconds = time.perf_counter() - start
    evalcb.evaluate()
    model.save(out / "final_model.zip")
    ckcb.save()
    venv.close()
    summary = {
        "out": str(out),
        "preset": p.get("name"),
        "backend": config.backend,
        "timesteps": int(model.num_timesteps),
        "episodes": sched.episodes,
        "train_seconds": seconds,
        "steps_per_s": (model.num_timesteps if not resume else remaining) / max(seconds, 1e-9),
        "best_eval": {"success_rate": evalcb.best[0], "mean_steps": -evalcb.best[1]},
        "best_model": str(out / "best_model.zip"),
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary
