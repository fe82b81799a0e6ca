"""Per-step tip gaps between the backends over the stress test's episodes.

Usage: python scripts/tip_gaps.py [--episodes 150] [--obstacles 1-6] [--seed 11]

Replays ``vine-mujoco stress``'s random-action episodes among random circles (the same
draws as ``stress --obstacles LO-HI --seed S``, no walls) on both backends and prints
JSON: the steps compared, the gap's 50th and 99th percentiles and maximum (m), and the
share of steps more than 3 mm and 5 mm apart (the stress test reports the percentiles
only).
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace

import numpy as np

from vine_mujoco.config.physical import SimConfig
from vine_mujoco.config.task import NavConfig
from vine_mujoco.envs.nav import VineNavEnv
from vine_mujoco.validation import stress


def main() -> None:
    """The command line (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=150)
    p.add_argument("--obstacles", default="1-6", help="K or LO-HI circles per episode")
    p.add_argument("--seed", type=int, default=11)
    args = p.parse_args()
    try:
        lo, hi = (int(v) for v in (args.obstacles.split("-") * 2)[:2])
    except ValueError:
        p.error(f"--obstacles must be K or LO-HI, got {args.obstacles!r}")
    if args.episodes < 1 or not 0 <= lo <= hi <= 12:
        p.error("--episodes must be >= 1 and --obstacles within 0..12")
    rng = np.random.default_rng(args.seed)
    task = NavConfig(goal=(9.0, 9.0), sim=SimConfig())  # as run_stress: a goal never reached
    rr = task.vine.robot_radius
    gaps: list[float] = []
    draws = stress.episode_draws(rng, args.episodes, (lo, hi), (0, 0), task.s0, rr)
    for ep, (obstacles, actions) in enumerate(draws):
        tips = []
        for backend in ("mujoco", "analytic"):
            env = VineNavEnv.from_config(replace(task, backend=backend, obstacles=tuple(obstacles)))
            tips.append(
                np.array(
                    stress._episode(env, actions, args.seed + ep, obstacles, rr, stress._empty())
                )
            )
            env.close()
        n = min(len(tips[0]), len(tips[1]))
        if n:
            gaps += np.hypot(*(tips[0][:n] - tips[1][:n]).T).tolist()
    g = np.array(gaps)
    print(
        json.dumps(
            {
                "steps": int(g.size),
                "p50": float(np.percentile(g, 50)),
                "p99": float(np.percentile(g, 99)),
                "max": float(g.max()),
                "share_over_3mm": float(np.mean(g > 3e-3)),
                "share_over_5mm": float(np.mean(g > 5e-3)),
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
