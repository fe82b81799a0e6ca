"""Measures self-contact on vines that coil under random actions, on both backends.

Quoted in docs/physics.md (self-contact: the table of coiled random-action episodes and
the ``--obstacles 2`` run).

    .venv/bin/python benchmarks/coil_stress.py --episodes 20 --seed 5 --kappa0 1.3
    .venv/bin/python benchmarks/coil_stress.py --episodes 20 --seed 5 --kappa0 1.3 --obstacles 2

`vine-mujoco stress --self-contact` rarely coils a vine (random steering seldom reaches
kappa s > 2 pi), so this starts every episode at ``kappa0`` (uniform random actions, 100
steps or s_max; ``--obstacles K`` random circles as the stress test's, also clear of the
start arc) and prints JSON per backend: steps, the worst overlap of two segment ends
SELF_SKIP or more apart (``2 r_r`` less their distance, m), the worst depth in an
obstacle's safe circle (m), unconverged steps, crossings of the vine through itself
between steps (:func:`vine_mujoco.validation.stress.self_crossed`), blocked steps, and the tip
disagreement between the backends (p50, p99, max, m). Public APIs only.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from vine_mujoco.core.geometry import deepest, polyline_clash
from vine_mujoco.core.zones import self_depth
from vine_mujoco.envs import VineNavEnv
from vine_mujoco.envs.episodes import run_episode
from vine_mujoco.reference.kinematics import planar_tip
from vine_mujoco.validation.stress import EPISODE_STEPS, random_obstacles, self_crossed


def main() -> None:
    """Run the episodes and print the JSON (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=20, help="episodes (>= 1)")
    p.add_argument("--seed", type=int, default=5, help="seed of obstacles and actions (>= 0)")
    p.add_argument("--kappa0", type=float, default=1.3, help="start curvature (1/m)")
    p.add_argument("--obstacles", type=int, default=0, help="random circles (0-12)")
    args = p.parse_args()
    if args.episodes < 1 or args.seed < 0 or not 0 <= args.obstacles <= 12:
        p.error("--episodes must be >= 1, --seed >= 0 and --obstacles within 0..12")
    rng = np.random.default_rng(args.seed)
    out = {
        b: {
            "steps": 0,
            "worst_overlap_m": 0.0,
            "worst_obstacle_depth_m": 0.0,
            "unconverged": 0,
            "crossings": 0,
            "blocked": 0,
        }
        for b in ("mujoco", "analytic")
    }
    gaps: list[float] = []
    for ep in range(args.episodes):
        start = planar_tip(np.linspace(0.0, 1.0, 21), args.kappa0)
        obstacles: list = []
        while len(obstacles) < args.obstacles:  # clear of the start arc by 5 cm
            (o,) = random_obstacles(rng, 1, 1.0, 0.05)
            if polyline_clash(start, np.array([o.center]), np.array([o.radius + 0.1])) is None:
                obstacles.append(o)
        centers = np.array([o.center for o in obstacles]).reshape(-1, 2)
        reach = np.array([o.radius + 0.05 for o in obstacles])
        actions = [int(a) for a in rng.integers(6, size=EPISODE_STEPS)]
        tips: dict[str, list] = {}
        for backend, rec in out.items():
            env = VineNavEnv(
                backend=backend,
                self_contact=True,
                kappa0=args.kappa0,
                goal=(9.0, 9.0),
                obstacles=obstacles,
            )
            last: list = []
            tips[backend] = []

            def on_step(
                env: VineNavEnv,
                info: dict,
                rec: dict = rec,
                last: list = last,
                tips: dict = tips,
                circles: tuple = (centers, reach),
            ) -> None:
                pts = env.backbone()
                if last:
                    rec["steps"] += 1
                    rec["worst_overlap_m"] = max(rec["worst_overlap_m"], self_depth(pts, 0.05))
                    depth = max(deepest(pts[1:], *circles), 0.0) if circles[1].size else 0.0
                    rec["worst_obstacle_depth_m"] = max(rec["worst_obstacle_depth_m"], depth)
                    rec["unconverged"] += not info["settled"]
                    rec["blocked"] += bool(info["blocked"])
                    prev = last[-1]
                    if prev.shape == pts.shape:  # a step that grew is not compared
                        rec["crossings"] += self_crossed(prev, pts, 0.05)
                    tips[env.config.backend].append(pts[-1].copy())
                last.append(pts)

            queue = iter(actions)
            run_episode(
                env,
                lambda obs, env, queue=queue: next(queue),
                None,
                args.seed + ep,
                len(actions),
                on_step=on_step,
                stop=lambda env, info: env.length >= env.config.s_max,
            )
            env.close()
        pairs = zip(tips["mujoco"], tips["analytic"], strict=False)
        gaps += [float(np.hypot(*(a - b))) for a, b in pairs]
    out["tip_disagreement_m"] = {
        "p50": float(np.percentile(gaps, 50)),
        "p99": float(np.percentile(gaps, 99)),
        "max": float(np.max(gaps)),
    }
    out.update(episodes=args.episodes, seed=args.seed, kappa0=args.kappa0, obstacles=args.obstacles)
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
