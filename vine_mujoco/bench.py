"""Throughput of the navigation environment: ``vine-mujoco bench``.

Each configuration steps :class:`~vine_mujoco.envs.VineNavEnv` for a fixed number of
steps with a fixed seed. For the obstacle configurations a policy keeps the vine on
the paper's obstacle (bend left and grow until it touches, then random actions) and
only the steps that end in contact are timed, so ``*_obstacle`` is the speed in
contact. Each trajectory runs once untimed first on the same env: the timed run is the
steady state (stage models compiled, constants cached). ``overhead_ratio`` is the time of
the timed MuJoCo env steps divided by the time of the same substeps run as bare
``mj_step`` calls (substeps x bare ``mj_step``): the run is replayed deterministically
with every substep's starting state logged (joint angles and the solver's warm start),
and a bare ``mj_step`` is timed from each, in the same process; it reproduces the
env's substep (to rounding, 1e-15). ``mj_step_us`` is their mean (a vine of 2-5 m in
contact: the cost grows with the pool stage and the solver's work).
"""

from __future__ import annotations

import time

import mujoco
import numpy as np

from vine_mujoco.config import PAPER_OBSTACLE
from vine_mujoco.envs.nav import VineNavEnv
from vine_mujoco.sim import VineSim, VineState

CONFIGS = {
    "analytic_free": ("analytic", ()),
    "analytic_obstacle": ("analytic", (PAPER_OBSTACLE,)),
    "mujoco_free": ("mujoco", ()),
    "mujoco_obstacle": ("mujoco", (PAPER_OBSTACLE,)),
}


def _trajectory(
    backend: str, obstacles: tuple, steps: int, seed: int, log_substeps: bool = False
) -> tuple[list[tuple], VineNavEnv]:
    """Step the bench trajectory; per step ``(timed, seconds, substeps, substep_starts)``.

    Obstacle runs bend left and grow until the vine touches, then act at random; only
    the steps that end in contact are timed there. With ``log_substeps`` (MuJoCo) every
    substep's start is kept (``VineSim.substep_log``). The trajectory is first run once
    untimed on the same env: the timed run is the steady state of a long training run,
    without its one-time costs (each pool stage's model compiled on first use, the
    per-length chain constants computed once, numba's compiled code loaded).
    """
    env = VineNavEnv(backend=backend, obstacles=obstacles, goal=(4.0, 4.0))
    _steps(env, obstacles, steps, seed, None)
    sim = env._backend.sim if log_substeps else None
    return _steps(env, obstacles, steps, seed, sim), env


def _steps(
    env: VineNavEnv, obstacles: tuple, steps: int, seed: int, sim: VineSim | None
) -> list[tuple]:
    """The bench trajectory on ``env`` (see :func:`_trajectory`); ``sim`` logs substeps."""
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    records, in_contact, n_episode = [], False, 0
    for _ in range(steps):
        action = 1 if obstacles and not in_contact else int(rng.integers(6))
        if sim is not None:
            sim.substep_log = []
        t0 = time.perf_counter()
        _, _, terminated, _, info = env.step(action)
        elapsed = time.perf_counter() - t0
        in_contact = bool(info["contacts"])
        starts = sim.substep_log if sim is not None else None
        records.append((not obstacles or in_contact, elapsed, info["substeps"], starts))
        n_episode += 1
        if terminated or n_episode >= 100 or env._s >= env.config.s_max:
            env.reset()
            n_episode, in_contact = 0, False
    if sim is not None:
        sim.substep_log = None
    return records


def _run(backend: str, obstacles: tuple, steps: int, seed: int) -> dict:
    records, env = _trajectory(backend, obstacles, steps, seed)
    env.close()
    timed = [r for r in records if r[0]]
    times = np.array([r[1] for r in timed])
    substeps = np.array([r[2] for r in timed])
    out = {
        "steps_timed": len(timed),
        "steps_per_s": len(timed) / float(times.sum()),
        "substeps_mean": float(substeps.mean()),
    }
    if backend == "mujoco" and obstacles:
        out.update(_bare_physics(obstacles, steps, seed, records))
    return out


def _bare_physics(obstacles: tuple, steps: int, seed: int, timed_run: list[tuple]) -> dict:
    """Replay the run logging every substep's start, and time a bare ``mj_step`` from each.

    The replay is deterministic (same seed, same actions: checked step by step), so the
    logged substeps are exactly those of the timed steps and ``overhead_ratio`` compares
    the env steps with the same MuJoCo steps run bare from the same states (joint
    angles, rest velocities and the solver's warm start: with it a bare step reproduces
    the env's substep to rounding). ``*_repeated`` (in ``details``) times each start
    stepped repeatedly without restoring the warm start, as this bench did before:
    every repetition after the first then starts the solver at its own answer, an
    easier step than the env's.
    """
    replay, env = _trajectory("mujoco", obstacles, steps, seed, log_substeps=True)
    if [r[2] for r in replay] != [r[2] for r in timed_run]:
        raise RuntimeError("bench replay diverged from the timed run (substep counts differ)")
    sim = env._backend.sim
    reps = 5
    bare_s, repeated_s, n_bare = 0.0, 0.0, 0
    for timed, _, _, starts in replay:
        if not timed:
            continue
        for length, kappa, qpos, warmstart in starts:
            sim.set_state(VineState(length, kappa, qpos))
            m, d = sim.model, sim.data
            t0 = time.perf_counter()
            for _ in range(reps):
                d.qpos[:] = qpos
                d.qvel[:] = 0.0
                d.qacc_warmstart[:] = warmstart  # the env's substep (to rounding)
                mujoco.mj_step(m, d)
            bare_s += (time.perf_counter() - t0) / reps
            t0 = time.perf_counter()
            for _ in range(reps):  # without the warm start: reps 2.. start at their answer
                d.qpos[:] = qpos
                d.qvel[:] = 0.0
                mujoco.mj_step(m, d)
            repeated_s += (time.perf_counter() - t0) / reps
            n_bare += 1
    env.close()
    env_s = sum(r[1] for r in timed_run if r[0])
    return {
        "mj_step_us": bare_s / n_bare * 1e6,
        "overhead_ratio": env_s / bare_s,
        "mj_step_us_repeated": repeated_s / n_bare * 1e6,
        "overhead_ratio_vs_repeated": env_s / repeated_s,
    }


def run_bench(steps: int = 2000, seed: int = 0, progress: bool = True) -> dict:
    """Run every configuration and return the report of ``vine-mujoco bench``."""
    results = {}
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(CONFIGS), desc="bench", unit="config", leave=False)
    for name, (backend, obstacles) in CONFIGS.items():
        results[name] = _run(backend, obstacles, steps, seed)
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    mj = results["mujoco_obstacle"]
    return {
        "env_steps_per_s": {k: v["steps_per_s"] for k, v in results.items()},
        "mj_step_us": mj.get("mj_step_us"),
        "substeps_per_env_step": mj["substeps_mean"],
        "overhead_ratio": mj.get("overhead_ratio"),
        "details": results,
    }
