"""Random actions in ``vine_mujoco/VineNav3D-v0`` among random 3D scenes: counters and speed.

Each reset draws a scene of ``RandomScene3D()`` (1-3 spheres, 0-2 posts, 0-2 boxes) and a
goal; the actions are the action space's own samples (seeded). One process, one thread:

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/env3d.py --steps 1500 --seed 1

Prints JSON per action space: steps, episodes, ``steps_per_s`` (resets and their model
builds included), observations outside the space, unconverged and blocked steps, steps
in contact, the deepest a collision point ended inside a safe zone
(``worst_penetration_m``), and steps whose reward was not exactly its two terms' sum.
"""

from __future__ import annotations

import argparse
import json
import time

import gymnasium as gym

import vine_mujoco  # noqa: F401  (registers the ids)
from vine_mujoco.config.scene3d import RandomScene3D
from vine_mujoco.envs import ENV3D_ID


def run(kind: str, steps: int, seed: int) -> dict:
    """Random steps in the env with ``action_space=kind``; the counters."""
    env = gym.make(ENV3D_ID, random_scene=RandomScene3D(), action_space=kind)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    out = dict(steps=steps, episodes=0, out_of_space=0, unconverged=0, blocked=0)
    out.update(in_contact=0, reward_not_sum=0, worst_penetration_m=-1.0)
    t0 = time.perf_counter()
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        out["out_of_space"] += not env.observation_space.contains(obs)
        out["unconverged"] += not info["settled"]
        out["blocked"] += bool(info["blocked"])
        out["in_contact"] += bool(info["contacts"])
        out["reward_not_sum"] += r != info["reward_goal"] + info["reward_distance"]
        pen = env.unwrapped.sim.penetration()
        out["worst_penetration_m"] = max(out["worst_penetration_m"], pen)
        if term or trunc:
            out["episodes"] += 1
            env.reset()
    out["steps_per_s"] = steps / (time.perf_counter() - t0)
    return out


def main() -> None:
    """Run both action spaces and print the JSON (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=1500, help="steps per action space")
    p.add_argument("--seed", type=int, default=1)
    args = p.parse_args()
    doc = {kind: run(kind, args.steps, args.seed) for kind in ("discrete", "continuous")}
    print(json.dumps(doc, indent=2))


if __name__ == "__main__":
    main()
