"""A short 3D DQN (or SAC) run beside the 3D clone: the measured choice of the agents' method.

    .venv/bin/python benchmarks/dqn3d.py [--timesteps 100000] [--seed 0] [--algorithm DQN|SAC]
        [--scenario 3d-varying-goal] [--goals 300] [--goal-seed 500]

``--algorithm SAC`` trains SB3's SAC on the continuous actions (``Box(-1, 1, (3,))``) with
the planar SAC presets' settings (learning rate 3e-4, buffer 300,000, batch 256, gamma
0.99, one gradient step every 4 environment steps, learning after 2,000 steps), the same
network and rewards; it is scored on the same goals, acting deterministically.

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
from dataclasses import replace

import gymnasium as gym
import torch
from stable_baselines3 import DQN, SAC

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
    p.add_argument("--algorithm", choices=("DQN", "SAC"), default="DQN")
    args = p.parse_args()
    torch.set_num_threads(1)
    c = task3d(Clone3DConfig(scenario=args.scenario, mirror=()))
    env = gym.wrappers.TimeLimit(
        VineNav3DEnv(
            obstacles=c.obstacles,
            goal_x_range=c.goal_x_range,
            goal_y_range=c.goal_y_range,
            goal_z_range=c.goal_z_range,
            action_space="continuous" if args.algorithm == "SAC" else "discrete",
            goal_weight=0.01,
            distance_weight=0.01,
        ),
        100,
    )
    kwargs = {
        "policy_kwargs": {
            "features_extractor_class": Arc3DFeatures,
            "features_extractor_kwargs": {"growth_step": 0.1, "steer_step": 0.02},
            "net_arch": [256, 256],
        },
        "learning_rate": 3e-4,
        "learning_starts": 2_000,
        "gamma": 0.99,
        "train_freq": 4,
        "seed": args.seed,
        "device": "cpu",
    }
    if args.algorithm == "SAC":
        model = SAC("MlpPolicy", env, buffer_size=300_000, batch_size=256, **kwargs)
    else:
        model = DQN(
            "MlpPolicy",
            env,
            buffer_size=100_000,
            batch_size=128,
            target_update_interval=2_000,
            exploration_fraction=0.1,
            exploration_final_eps=0.05,
            **kwargs,
        )
    t0 = time.perf_counter()
    model.learn(args.timesteps)
    seconds = time.perf_counter() - t0
    table = cached_search3d(c, 100)
    goals = sample_goals3d(c, args.goals, args.goal_seed, c.obstacles)
    if args.algorithm == "SAC":

        def actor(obs):
            return model.predict(obs, deterministic=True)[0]

        run_env = make_env3d(replace(c, action_space="continuous"))
    else:
        actor, run_env = q_actor(model), make_env3d(c)
    result = score(collect(run_env, Expert3D(table, c), goals, actor, label=False))
    print(
        json.dumps(
            {
                "scenario": args.scenario,
                "algorithm": args.algorithm,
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
