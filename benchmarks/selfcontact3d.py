"""The cost of 3D self-contact: steps/s with ``self_contact`` on and off, alternating runs.

Two workloads, each run ``--rounds`` times with the option off then on (alternating, so
that a slow spell of a shared machine falls on both): ``random``, ``--steps`` random
discrete actions of ``VineNav3DEnv`` among random scenes (``RandomScene3D()``, new at
every reset; the same seed both ways, resets not timed), and ``coil``, a 5 m vine steered
from straight to ``k1 = 2`` 1/m in 40 steps of ``VineSim3D.step(0, (0.05, 0))``, which
coils onto itself (with the option its turns rest on each other). One process:

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/selfcontact3d.py --rounds 3

Prints JSON: per workload and setting the steps/s of each round and their median, and
the ratio of the medians (on / off).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np

from vine_mujoco.config.scene3d import RandomScene3D
from vine_mujoco.envs import VineNav3DEnv
from vine_mujoco.physics.sim3d import VineSim3D


def random_rate(self_contact: bool, steps: int, seed: int) -> float:
    """Steps/s of random discrete actions among random scenes (resets not timed)."""
    env = VineNav3DEnv(random_scene=RandomScene3D(), self_contact=self_contact)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    total = 0.0
    for _ in range(steps):
        t0 = time.perf_counter()
        obs, _, term, trunc, _ = env.step(int(rng.integers(18)))
        total += time.perf_counter() - t0
        if term or trunc or obs[0] >= env.config.s_max - 1e-9:
            env.reset()
    return steps / total


def coil_rate(self_contact: bool) -> float:
    """Steps/s of the 5 m coil (40 steering steps)."""
    sim = VineSim3D(length=5.0, self_contact=self_contact)
    t0 = time.perf_counter()
    for _ in range(40):
        sim.step(0.0, (0.05, 0.0))
    return 40 / (time.perf_counter() - t0)


def main() -> None:
    """Run the alternating rounds and print the JSON (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--steps", type=int, default=300, help="random steps per round")
    p.add_argument("--seed", type=int, default=1)
    args = p.parse_args()
    coil_rate(True)  # compile the kernels first
    rates: dict[str, dict[str, list[float]]] = {
        "random": {"off": [], "on": []},
        "coil": {"off": [], "on": []},
    }
    for _ in range(args.rounds):
        for name, on in (("off", False), ("on", True)):
            rates["random"][name].append(random_rate(on, args.steps, args.seed))
            rates["coil"][name].append(coil_rate(on))
    doc = {}
    for work, by in rates.items():
        med = {k: statistics.median(v) for k, v in by.items()}
        doc[work] = {
            "steps_per_s": by,
            "median": med,
            "on_over_off": med["on"] / med["off"],
        }
    print(json.dumps(doc, indent=2))


if __name__ == "__main__":
    main()
