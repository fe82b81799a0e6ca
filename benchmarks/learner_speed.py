"""Measures the environment steps per second of an SB3 learner on VineNav.

Quoted in docs/training.md (the continuous algorithms: "The learner caps the speed").

    .venv/bin/python benchmarks/learner_speed.py [--algo SAC] [--steps 1200] [--threads 1]

Prints JSON: steps/s of the algorithm (256x256 network, batch 256, learning from step
200) with one gradient step per environment step and one per four, on the analytic
backend's continuous (or, for DQN, discrete) task without obstacles. Public APIs only.
"""

import argparse
import json
import time

import torch
from gymnasium.wrappers import TimeLimit

from vine_mujoco.envs import VineNavEnv
from vine_mujoco.rl.agents import ALGORITHM_CLASSES


def main() -> None:
    """Time the learner (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--algo", default="SAC", choices=sorted(ALGORITHM_CLASSES), help="algorithm")
    p.add_argument("--steps", type=int, default=1200, help="environment steps timed (>= 201)")
    p.add_argument("--threads", type=int, default=1, help="torch threads (>= 1)")
    args = p.parse_args()
    if args.steps <= 200 or args.threads < 1:
        p.error("--steps must be > 200 (learning starts at step 200) and --threads >= 1")
    torch.set_num_threads(args.threads)
    space = "discrete" if args.algo == "DQN" else "continuous"
    out = {"algo": args.algo, "threads": args.threads, "steps": args.steps}
    for train_freq in (1, 4):
        env = TimeLimit(VineNavEnv(backend="analytic", action_space=space), 200)
        model = ALGORITHM_CLASSES[args.algo](
            "MlpPolicy",
            env,
            policy_kwargs={"net_arch": [256, 256]},
            batch_size=256,
            train_freq=train_freq,
            learning_starts=200,
            device="cpu",
            seed=0,
        )
        start = time.perf_counter()
        model.learn(args.steps)
        out[f"steps_per_s_train_freq_{train_freq}"] = args.steps / (time.perf_counter() - start)
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
