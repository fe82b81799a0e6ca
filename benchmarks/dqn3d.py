"""A short 3D DQN run beside the 3D clone: the measured choice of the shipped agents' method.

    .venv/bin/python benchmarks/dqn3d.py [--timesteps 100000] [--seed 0]
        [--scenario 3d-varying-goal] [--goals 300] [--goal-seed 500]

Trains SB3's DQN on VineNav3D (the scenario's obstacles and goal ranges, goals drawn by the
env, 100-step episodes, rewards x 0.01, the planar DQN presets' settings: gamma 0.99,
learning rate 3e-4, buffer 100,000, batch 128, train_freq 4, target update 2,000,
epsilon 1 -> 0.05 over the first 10% of steps, learning after 2,000 steps) on the same
network as the clones (a 256x256 MLP on
:class:`~vine_mujoco.rl.features3d.Arc3DFeatures`), then scores it as ``train --preset
3d-...`` chooses its rounds: the goals of ``--goal-seed`` the planner reaches, reached
and median step ratio (:func:`vine_mujoco.rl.clone3d.score`). Prints JSON (with the
training's seconds). One process; torch on one thread.
"""

from __future__ import annotations

import argparse
import json
import time

import gymnasium as gym
import torch
from stable_baselines3 import DQN

from vine_mujoco.config.clone3d import Clone3DConfig
from vine_mujoco.envs.nav3d import VineNav3DEnv
from vine_mujoco.rl.clone3d import collect, q_actor, score, task3d
from vine_mujoco.rl.evaluate3d import sample_goals3d
from vine_mujoco.rl.expert3d import Expert3D
from vine_mujoco.rl.features3d import Arc3DFeatures
from vine_mujoco.rl.planning3d import cached_search3d, make_env3d


def main() -> None:
    """Train, score and print the JSON."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--timesteps", type=int, default=100_000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--scenario", default="3d-varying-goal")
    p.add_argument("--goals", type=int, default=300)
    p.add_argument("--goal-seed", type=int, default=500)
    args = p.parse_args()
    torch.set_num_threads(1)
    c = task3d(Clone3DConfig(scenario=args.scenario, mirror=()))
    env = gym.wrappers.TimeLimit(
        VineNav3DEnv(
            obstacles=c.obstacles,
            goal_x_range=c.goal_x_range,
            goal_y_range=c.goal_y_range,
            goal_z_range=c.goal_z_range,
            goal_weight=0.01,
            distance_weight=0.01,
        ),
        100,
    )
    model = DQN(
        "MlpPolicy",
        env,
        policy_kwargs={
            "features_extractor_class": Arc3DFeatures,
            "features_extractor_kwargs": {"growth_step": 0.1, "steer_step": 0.02},
            "net_arch": [256, 256],
        },
        learning_rate=3e-4,
        buffer_size=100_000,
        learning_starts=2_000,
        batch_size=128,
        gamma=0.99,
        train_freq=4,
        target_update_interval=2_000,
        exploration_fraction=0.1,
        exploration_final_eps=0.05,
        seed=args.seed,
        device="cpu",
    )
    t0 = time.perf_counter()
    model.learn(args.timesteps)
    seconds = time.perf_counter() - t0
    table = cached_search3d(c, 100)
    goals = sample_goals3d(c, args.goals, args.goal_seed, c.obstacles)
    result = score(collect(make_env3d(c), Expert3D(table, c), goals, q_actor(model), label=False))
    print(
        json.dumps(
            {
                "scenario": args.scenario,
                "algorithm": "DQN",
                "timesteps": args.timesteps,
                "seed": args.seed,
                "train_seconds": round(seconds, 1),
                "goal_seed": args.goal_seed,
                **result,
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
