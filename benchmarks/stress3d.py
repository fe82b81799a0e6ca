"""Random actions among random 3D obstacles on the spatial MuJoCo vine: its invariants.

A smoke test of ``VineSim3D`` (not yet ``vine-mujoco stress --3d``): per episode 2-6
random spheres, cylinders (any axis) and turned boxes with centres in x 0.6-2.5 m, y and
z within 0.8 m, a vine of 0.3 m at the origin heading +x; then random steps: grow 0 or
0.05 m, steer each curvature component by -0.1, 0 or +0.1 1/m (kept within |k| <= 3).

    .venv/bin/python benchmarks/stress3d.py --episodes 40 --seed 1   # about a minute

Prints JSON: steps, the deepest a collision point ended inside a safe zone
(``worst_penetration_m``), unconverged steps, steps that raised, blocked steps, and
``moves_beyond_free_bound``: steps whose tip moved more than ``ds + |dk| s^2 / 2 + 5 cm``
(the free arc's bound; a slip off an obstacle exceeds it too, so these are places to look,
not errors). Scenes that cover the base or cut the starting vine are drawn again.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from vine_mujoco.config import VineConfig
from vine_mujoco.config.obstacles3d import Box, Cylinder, Sphere
from vine_mujoco.physics.sim3d import VineSim3D


def random_scene(rng: np.random.Generator) -> list:
    """2-6 random obstacles in front of the base."""
    obstacles = []
    for _ in range(rng.integers(2, 7)):
        kind, c = rng.integers(3), rng.uniform([0.6, -0.8, -0.8], [2.5, 0.8, 0.8])
        if kind == 0:
            obstacles.append(Sphere(*c, rng.uniform(0.1, 0.4)))
        elif kind == 1:
            d = rng.normal(size=3)
            d /= np.linalg.norm(d)
            obstacles.append(Cylinder(*(c - d), *(c + d), rng.uniform(0.05, 0.3)))
        else:
            obstacles.append(Box(*c, *rng.uniform(0.05, 0.4, 3), rng.uniform(-3.0, 3.0)))
    return obstacles


def main() -> None:
    """Run the episodes and print the JSON (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=40)
    p.add_argument("--steps", type=int, default=100, help="steps per episode")
    p.add_argument("--seed", type=int, default=1)
    args = p.parse_args()
    rng = np.random.default_rng(args.seed)
    out = {"episodes": args.episodes, "steps": 0, "worst_penetration_m": -np.inf}
    out.update(unconverged=0, errors=0, blocked=0, moves_beyond_free_bound=0)
    for _ in range(args.episodes):
        while True:
            try:
                sim = VineSim3D(random_scene(rng), vine=VineConfig(), length=0.3)
                break
            except ValueError:
                continue
        k = np.zeros(2)
        for _ in range(args.steps):
            dk = rng.choice([-0.1, 0.0, 0.1], 2)
            ds = float(rng.choice([0.0, 0.05]))
            if np.linalg.norm(k + dk) > 3.0:
                dk = -dk
            if sim.length + ds > sim.vine.max_length:
                ds = 0.0
            tip = sim.tip()
            try:
                step = sim.step(ds, (float(dk[0]), float(dk[1])))
            except Exception:  # noqa: BLE001 (counted, the episode ends)
                out["errors"] += 1
                break
            k = k + dk
            out["steps"] += 1
            out["blocked"] += int(step.blocked)
            out["unconverged"] += int(not step.converged)
            bound = ds + 0.5 * float(np.linalg.norm(dk)) * sim.length**2 + 0.05
            out["moves_beyond_free_bound"] += int(np.linalg.norm(sim.tip() - tip) > bound)
            out["worst_penetration_m"] = max(out["worst_penetration_m"], sim.penetration())
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
