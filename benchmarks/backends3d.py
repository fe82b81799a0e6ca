"""``VineNav3D-v0``'s two backends: their speed, and their tips step by step.

Speed: random discrete actions in the env on each backend without obstacles, and among
one post beside the start arc (:data:`POST`, with actions that mostly bend toward it),
timing each step (resets not included); the steps in contact (some contact record after
the step) and those without are reported apart. Agreement: ``--episodes`` episodes of
``--steps`` random actions among random 3D scenes (``RandomScene3D()``: 1-3 spheres, 0-2
posts, 0-2 boxes; the env's seed draws the same scene and goal on both backends), the
same actions on both; the distance between the backends' tips after every step. One
process, one thread:

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/backends3d.py --episodes 20 --seed 1

Prints JSON: ``speed`` per backend (steps/s free, and overall, in contact and out of
contact among the post) and ``agreement`` (steps, steps in contact on either backend, the
tip distance's median, 99th percentile and max in m, the episode and step of the max,
and the steps whose contact counts or stalls differ).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from vine_mujoco.config.obstacles3d import Cylinder
from vine_mujoco.config.scene3d import RandomScene3D
from vine_mujoco.envs import VineNav3DEnv

POST = Cylinder(1.6, 0.5, -1.0, 1.6, 0.5, 1.0, 0.3)
"""The post of tests/test_env3d.py's golden run: beside the start arc, reached by +k1."""


def speed(backend: str, obstacles: tuple, steps: int, seed: int) -> dict:
    """Random discrete steps of the env; steps/s overall, in and out of contact."""
    env = VineNav3DEnv(backend=backend, obstacles=obstacles, goal=(3.0, 0.0, 1.0))
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    times = {True: [], False: []}
    for _ in range(steps):
        a = int(rng.choice([3, 3, 9, 15, 2, 8])) if obstacles else int(rng.integers(18))
        t0 = time.perf_counter()
        obs, _, term, trunc, info = env.step(a)
        times[bool(info["contacts"])].append(time.perf_counter() - t0)
        if term or trunc or obs[0] >= env.config.s_max - 1e-9:
            env.reset()
    total = sum(map(sum, times.values()))

    def rate(ts: list) -> float | None:
        return len(ts) / sum(ts) if ts else None

    return dict(
        steps=steps,
        in_contact=len(times[True]),
        steps_per_s=steps / total,
        steps_per_s_in_contact=rate(times[True]),
        steps_per_s_free=rate(times[False]),
    )


def agreement(episodes: int, steps: int, seed: int) -> dict:
    """The backends' tip distances over random episodes among random scenes."""
    gaps, where, contact_steps, contact_diff, stall_diff = [], [], 0, 0, 0
    for ep in range(episodes):
        actions = np.random.default_rng(seed + ep).integers(18, size=steps)
        rows = {}
        for backend in ("mujoco", "analytic"):
            env = VineNav3DEnv(backend=backend, random_scene=RandomScene3D())
            env.reset(seed=seed + ep)
            out = []
            for a in actions:
                obs, _, term, _, info = env.step(int(a))
                out.append((info["tip"].copy(), len(info["contacts"]), info["blocked"]))
                if term or obs[0] >= env.config.s_max - 1e-9:
                    break
            rows[backend] = out
        for k, (m, a) in enumerate(zip(rows["mujoco"], rows["analytic"], strict=False)):
            gaps.append(float(np.linalg.norm(m[0] - a[0])))
            where.append((ep, k))
            contact_steps += bool(m[1] or a[1])
            contact_diff += m[1] != a[1]
            stall_diff += m[2] != a[2]
    g = np.array(gaps)
    worst = int(np.argmax(g))
    return dict(
        episodes=episodes,
        steps=len(gaps),
        steps_in_contact=contact_steps,
        tip_distance_median_m=float(np.median(g)),
        tip_distance_p99_m=float(np.percentile(g, 99)),
        tip_distance_max_m=float(g[worst]),
        max_at_episode_step=list(where[worst]),
        contact_count_differs=contact_diff,
        stall_differs=stall_diff,
    )


def main() -> None:
    """Run both measurements and print the JSON (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=20, help="agreement episodes")
    p.add_argument("--steps", type=int, default=100, help="steps per agreement episode")
    p.add_argument("--speed-steps", type=int, default=300, help="steps per speed run")
    p.add_argument("--seed", type=int, default=1)
    args = p.parse_args()
    doc = {
        "speed": {
            backend: {
                "free": speed(backend, (), args.speed_steps, args.seed),
                "post": speed(backend, (POST,), args.speed_steps, args.seed),
            }
            for backend in ("analytic", "mujoco")
        },
        "agreement": agreement(args.episodes, args.steps, args.seed),
    }
    print(json.dumps(doc, indent=2))


if __name__ == "__main__":
    main()
