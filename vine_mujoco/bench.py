"""Throughput of the navigation environment: ``vine-mujoco bench``.

Each configuration steps :class:`~vine_mujoco.envs.VineNavEnv` for a fixed number of
steps with a fixed seed. For the obstacle configurations a policy keeps the vine on
the paper's obstacle (bend left and grow until it touches, then random actions) and
only the steps that end in contact are timed, so ``*_obstacle`` is the speed in
contact. ``overhead_ratio`` is the MuJoCo env step time in contact divided by
(substeps per env step x a bare ``mj_step`` in the same contact state), measured in
the same run.
"""

from __future__ import annotations

import time

import mujoco
import numpy as np

from vine_mujoco.config import PAPER_OBSTACLE
from vine_mujoco.envs.nav import VineNavEnv

CONFIGS = {
    "analytic_free": ("analytic", ()),
    "analytic_obstacle": ("analytic", (PAPER_OBSTACLE,)),
    "mujoco_free": ("mujoco", ()),
    "mujoco_obstacle": ("mujoco", (PAPER_OBSTACLE,)),
}


def _run(backend: str, obstacles: tuple, steps: int, seed: int) -> dict:
    env = VineNavEnv(backend=backend, obstacles=obstacles, goal=(4.0, 4.0))
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    times, substeps, in_contact, n_episode = [], [], False, 0
    state = None
    for _ in range(steps):
        if obstacles and not in_contact:
            action = 1
        else:
            action = int(rng.integers(6))
        t0 = time.perf_counter()
        _, _, terminated, _, info = env.step(action)
        elapsed = time.perf_counter() - t0
        in_contact = bool(info["contacts"])
        n_episode += 1
        if not obstacles or in_contact:
            times.append(elapsed)
            substeps.append(info["substeps"])
            if in_contact and backend == "mujoco" and state is None:
                state = env._backend.sim.get_state()
        if terminated or n_episode >= 100 or env._s >= env.config.s_max:
            env.reset()
            n_episode, in_contact = 0, False
    out = {
        "steps_timed": len(times),
        "steps_per_s": len(times) / float(np.sum(times)),
        "substeps_mean": float(np.mean(substeps)),
    }
    if backend == "mujoco" and obstacles and state is not None:
        sim = env._backend.sim
        sim.set_state(state)
        m, d = sim.model, sim.data
        q = d.qpos.copy()
        reps = 2000
        t0 = time.perf_counter()
        for _ in range(reps):
            d.qpos[:] = q
            d.qvel[:] = 0.0
            mujoco.mj_step(m, d)
        out["mj_step_us"] = (time.perf_counter() - t0) / reps * 1e6
    env.close()
    return out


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
    step_us = 1e6 / mj["steps_per_s"]
    return {
        "env_steps_per_s": {k: v["steps_per_s"] for k, v in results.items()},
        "mj_step_us": mj.get("mj_step_us"),
        "substeps_per_env_step": mj["substeps_mean"],
        "overhead_ratio": step_us / (mj["substeps_mean"] * mj["mj_step_us"])
        if mj.get("mj_step_us")
        else None,
        "details": results,
    }
