"""Throughput of the spatial env in contact: ``mujoco_3d`` of ``vine-mujoco bench``.

``vine_mujoco/VineNav3D-v0`` (:class:`~vine_mujoco.envs.nav3d.VineNav3DEnv`) with one
obstacle, :data:`POST3D`: the paper's obstacle (a circle of radius 0.5 m at (1, 2)) as a
vertical post across the plane, the planar bench's contact case in space. The policy of
the planar ``mujoco_obstacle`` run: bend toward +y and grow (action 3) until the vine
touches, then random unit-rate actions (0-17); only the steps that end in contact are timed,
after one untimed run of the same trajectory on the same env. The overhead ratio is
the planar bench's (:mod:`vine_mujoco.validation.bench`): each timed step is redone
untimed from its start with its substeps logged (``VineSim3D.substep_log``), and a bare
``mj_step`` is timed from each substep's start (joint angles, zero velocities, the
solver's warm start, the constants of its length), 5 times each, the mean counting; both
in thread CPU time. ``settle_loop`` says which settle loop ran (``VineSim3D.settle_loop``:
compiled where the direct MuJoCo calls can be trusted). A step counts as stalled when its
overhead exceeds the run's median overhead by more than
:data:`~vine_mujoco.validation.bench.STALL_S` (the 3D step's Python, around the settle,
is a larger share of a step than the planar one's).
"""

from __future__ import annotations

import time

import numpy as np

from vine_mujoco.config.obstacles3d import Cylinder
from vine_mujoco.envs.nav3d import VineNav3DEnv
from vine_mujoco.envs.spaces3d import N_COARSE3D, action_deltas3d, check_action3d
from vine_mujoco.physics.sim3d import VineSim3D, VineState3D
from vine_mujoco.validation.bench import STALL_S, episodes_until, summarise, time_substep

POST3D = Cylinder(1.0, 2.0, -1.0, 1.0, 2.0, 1.0, 0.5)
"""The paper's obstacle as a vertical post (m): axis from z = -1 to 1, radius 0.5."""
SEEK = 3
"""The action that bends toward +y (k1 up) and grows."""


def _steps(env: VineNav3DEnv, steps: int, seed: int, bare: bool) -> list[tuple]:
    """The trajectory on ``env``: per step the planar bench's record tuple.

    ``(timed, seconds, substeps, bare, repeated, cpu, in_contact)``; with ``bare``, each
    timed step's substeps are timed as bare ``mj_step`` calls (:func:`_time_bare`).
    """
    rng = np.random.default_rng(seed)
    records: list[tuple] = []
    touched = [False]
    sim = env.sim

    def policy(obs: np.ndarray, env: VineNav3DEnv) -> int:
        return int(rng.integers(N_COARSE3D)) if touched[0] else SEEK

    def timed_step(env: VineNav3DEnv, action: int) -> tuple:
        before = (sim.get_state(), sim.data.qacc_warmstart.copy())
        asked = action_deltas3d(
            env.config, check_action3d(action, False), env._s, sim.target_curvature
        )
        c0 = time.thread_time()
        t0 = time.perf_counter()
        out = env.step(action)
        elapsed = time.perf_counter() - t0
        cpu = time.thread_time() - c0
        info = out[4]
        touched[0] = bool(info["contacts"])
        b = rep = 0.0
        if bare and touched[0]:
            b, rep = _time_bare(sim, before, info["substeps"], asked)
        records.append((touched[0], elapsed, info["substeps"], b, rep, cpu, touched[0]))
        return out

    episodes_until(env, policy, timed_step, records, steps, seed, touched, lambda e: e.sim.length)
    return records


def _time_bare(
    sim: VineSim3D, before: tuple[VineState3D, np.ndarray], substeps: int, asked: tuple
) -> tuple[float, float]:
    """CPU seconds of a step's substeps as bare ``mj_step`` calls: ``(bare, repeated)``.

    As the planar bench's ``_time_bare``: the step is redone from ``before`` asking the
    same ``(ds, dk)``, its substeps' starts logged; each is stepped 5 times from its start
    (``bare``), and 5 times without restoring the warm start (``repeated``). The sim is
    left as the step left it.

    Raises:
        RuntimeError: If the redone step took other substeps than the env step.
    """
    after = (sim.get_state(), sim.data.qacc_warmstart.copy())
    sim.set_state(before[0])
    sim.data.qacc_warmstart[:] = before[1]
    sim.substep_log = []
    try:
        sim.step(*asked)
        starts = [e for e in sim.substep_log if e.stepped]
    finally:
        sim.substep_log = None
    if len(starts) != substeps:
        raise RuntimeError("bench: the redone 3D step took other substeps than the env step")
    reps, bare, repeated = 5, 0.0, 0.0
    for e in starts:
        sim.set_state(VineState3D(e.length, e.k, e.qpos))
        b, r = time_substep(sim.model, sim.data, e.qpos, e.warmstart, reps)
        bare, repeated = bare + b, repeated + r
    sim.set_state(after[0])
    sim.data.qacc_warmstart[:] = after[1]
    return bare, repeated


def run_bench3d(steps: int, seed: int) -> dict:
    """``details["mujoco_3d"]``: the planar figures of a MuJoCo contact run, and in contact.

    ``steps_per_s_in_contact`` equals ``steps_per_s`` (only steps in contact are timed);
    ``settle_loop`` and ``settle_loop_reason`` are the env's ``VineSim3D.settle_loop``.

    Raises:
        ValueError: If no step ended in contact.
    """
    env = VineNav3DEnv(obstacles=(POST3D,), goal=(4.0, 4.0, 0.0))
    try:
        _steps(env, steps, seed, bare=False)  # the untimed first run
        records = _steps(env, steps, seed, bare=True)
        loop = env.sim.settle_loop
    finally:
        env.close()
    overheads = [r[5] - r[3] for r in records if r[0]]
    stall = float(np.median(overheads)) + STALL_S if overheads else STALL_S
    out = summarise("mujoco_3d", records, steps, loop, True, stall_s=stall)
    out["steps_per_s_in_contact"] = out["steps_per_s"]
    return out


def add_bench3d(report: dict, steps: int, seed: int) -> dict:
    """Add ``mujoco_3d`` to a :func:`~vine_mujoco.validation.bench.run_bench` report.

    ``env_steps_per_s["mujoco_3d"]`` and ``details["mujoco_3d"]`` (:func:`run_bench3d`),
    with ``vs_planar_in_contact``: its steps/s over ``mujoco_obstacle``'s of the same run
    (the issue's target: at least 0.5). Returns ``report``.
    """
    out = run_bench3d(steps, seed)
    out["vs_planar_in_contact"] = out["steps_per_s"] / report["env_steps_per_s"]["mujoco_obstacle"]
    report["env_steps_per_s"]["mujoco_3d"] = out["steps_per_s"]
    report["details"]["mujoco_3d"] = out
    return report
