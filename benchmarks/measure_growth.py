"""Measures growth by one segment: MjSpec recompilation against the preallocated pool.

Quoted in docs/physics.md ("Growth and steering": the pool against ``spec.recompile``)
and in docs/results.md ("Growth and settling").

    .venv/bin/python benchmarks/measure_growth.py

Prints JSON: for 10, 30 and 50 segments, the mean wall time (ms) of ``spec.recompile``
after adding one segment body (capsule, hinge, bending tendon) to the spec, and of
``VineSim.grow`` by one segment length on the preallocated pool. Public APIs only
(``build_spec``, ``VineSim``).
"""

from __future__ import annotations

import json
import time

import mujoco
import numpy as np

from vine_mujoco.config import VineConfig
from vine_mujoco.physics.mjcf import build_spec
from vine_mujoco.physics.sim import VineSim


def recompile_ms(n: int, repeats: int = 20) -> float:
    """Mean ``spec.recompile`` time (ms) after adding a segment to an ``n``-segment spec."""
    vine = VineConfig(segment_length=0.1, max_length=0.1 * n)
    spec = build_spec(vine, (), length=0.1 * n)
    model = spec.compile()
    data = mujoco.MjData(model)
    times = []
    for k in range(repeats):
        parent = spec.body("tip").parent
        body = parent.add_body(name=f"extra_{k}", pos=[0.1, 0, 0])
        body.add_joint(name=f"extra_joint_{k}", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1])
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[0.05, 0.05, 0], pos=[0.05, 0, 0])
        tendon = spec.add_tendon(name=f"extra_bend_{k}", stiffness=[1, 0, 0], springlength=[0, 0])
        tendon.wrap_joint(f"extra_joint_{k}", 1.0)
        tendon.wrap_joint("joint_0", -1.0)
        t0 = time.perf_counter()
        model, data = spec.recompile(model, data)
        times.append(time.perf_counter() - t0)
    return 1e3 * float(np.mean(times))


def pool_grow_ms(n: int, repeats: int = 200) -> float:
    """Mean ``VineSim.grow`` time (ms) of one segment on an ``n``-segment pooled vine."""
    vine = VineConfig(segment_length=0.1, max_length=0.1 * (n + 1))
    sim = VineSim(vine, length=0.1 * n - 0.05)
    state = sim.get_state()
    times = []
    for _ in range(repeats):
        sim.set_state(state)
        t0 = time.perf_counter()
        sim.grow(0.1)
        times.append(time.perf_counter() - t0)
    return 1e3 * float(np.mean(times))


def main() -> None:
    """Print the JSON (see the module docstring)."""
    out = {}
    for n in (10, 30, 50):
        out[str(n)] = {"recompile_ms": recompile_ms(n), "pool_grow_ms": pool_grow_ms(n)}
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
