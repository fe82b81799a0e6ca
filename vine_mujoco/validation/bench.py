"""Throughput of the navigation environment: ``vine-mujoco bench``.

Each configuration steps :class:`~vine_mujoco.envs.VineNavEnv` for a fixed number of
steps with a fixed seed. For the obstacle configurations a policy keeps the vine on
the paper's obstacle (bend left and grow until it touches, then random actions) and
only the steps that end in contact are timed, so ``*_obstacle`` is the speed in
contact. Each MuJoCo trajectory runs once untimed first on the same env: the timed run
is the steady state (stage models compiled, constants cached). ``overhead_ratio`` is
the time of the timed MuJoCo env steps divided by the time of the same substeps run as
bare ``mj_step`` calls (substeps x bare ``mj_step``): right after each timed env step, the
step is redone untimed logging every substep's starting state (joint angles and the
solver's warm start), and a bare ``mj_step`` is timed from each start (it reproduces the
env's substep to rounding, 1e-15), so that both are timed in the same moments of a
machine whose speed drifts. (The timed env step settles in one compiled loop where the
direct calls can be trusted: ``details.settle_loop`` says which loop ran, ``"compiled"``
or ``"python"``, and ``details.settle_loop_reason`` why, ``details.compiled_settle``
whether it was the compiled one; see :mod:`vine_mujoco.physics.libmujoco`. The untimed
redo runs the Python loop, which logs, and takes the same substeps: tested.) Both are
timed in CPU time of the thread (``time.thread_time``): on these shared 2-core machines
a step is now and then descheduled for a time slice (a few ms, ten or more steps), which
wall time would charge to whatever ran (``overhead_ratio_wall`` in ``details`` is the
wall-time ratio, every step); stalls of the virtual CPU still land in thread time, so
``overhead_ratio`` leaves out the few steps that carried one (see :data:`STALL_S`;
``overhead_ratio_all_steps`` in ``details`` keeps them). ``mj_step_us`` is their mean
CPU time (a vine of 2-5 m in contact: the cost grows with the pool stage and the
solver's work). Steps per second are wall time.

With a scene (``--scene``), ``mujoco_scene`` steps the MuJoCo env among its obstacles
(circles and walls) with a policy that seeks contact: while the vine touches nothing it
bends towards the obstacle surface nearest its tip and grows, in contact it acts at
random. Every step is timed there; ``contact_fraction`` is the share of them that end
in contact, and ``steps_per_s_in_contact`` the rate of those alone.
"""

from __future__ import annotations

import math
import time
from typing import Any

import mujoco
import numpy as np

from vine_mujoco.config import PAPER_OBSTACLE
from vine_mujoco.core.geometry import axis_distance, axis_points
from vine_mujoco.core.zones import safe_zones
from vine_mujoco.envs.episodes import run_episode
from vine_mujoco.envs.nav import VineNavEnv
from vine_mujoco.physics.libmujoco import COMPILED, direct
from vine_mujoco.physics.sim import VineSim, VineState

STALL_S = 1e-3
"""Overhead (env step CPU time less its bare substeps) above which a step counts as stalled.

The Python around one env step costs about 0.1 ms (99th percentile about 0.35 ms), but
now and then a step shows 2-60 ms of thread CPU time on these virtual machines, with no
page fault or context switch in it and also with Python's garbage collector off: a
stall of the virtual CPU that the guest counts as the thread's time.
``overhead_ratio`` leaves out the steps over this bound (``details.steps_stalled`` counts
them); ``details.overhead_ratio_all_steps`` keeps them.
"""

CONFIGS = {
    "analytic_free": ("analytic", ()),
    "analytic_obstacle": ("analytic", (PAPER_OBSTACLE,)),
    "mujoco_free": ("mujoco", ()),
    "mujoco_obstacle": ("mujoco", (PAPER_OBSTACLE,)),
}


def _trajectory(
    backend: str,
    obstacles: tuple,
    steps: int,
    seed: int,
    bare: bool = False,
    seek: bool = False,
) -> tuple[list[tuple], tuple[str, str] | None]:
    """The bench trajectory, and the settle loop it ran (MuJoCo; ``None`` otherwise).

    Per step: ``(timed, seconds, substeps, bare, repeated, cpu, in_contact)``; the loop
    is :attr:`VineSim.settle_loop` (which loop, why). With ``seek`` (a scene) the policy
    seeks contact (:func:`_seek`) and every step is timed.

    Obstacle runs bend left and grow until the vine touches, then act at random; only
    the steps that end in contact are timed there. On MuJoCo the trajectory is first
    run once untimed on the same env: the timed run is the steady state of a long
    training run, without its one-time costs (each pool stage's model compiled on first
    use, the per-length chain constants computed once, numba's compiled code loaded).
    With ``bare`` (MuJoCo), right after each timed step its substeps are timed again as
    bare ``mj_step`` calls (:func:`_time_bare`).
    """
    env = VineNavEnv(backend=backend, obstacles=obstacles, goal=(4.0, 4.0))
    if backend == "mujoco":
        _steps(env, obstacles, steps, seed, None, seek)
    records = _steps(env, obstacles, steps, seed, env._backend.sim if bare else None, seek)
    loop = env._backend.sim.settle_loop if backend == "mujoco" else None
    env.close()
    return records, loop


def compiled_settle() -> bool:
    """Whether MuJoCo settles run as one compiled loop here (see vine_mujoco.physics.libmujoco)."""
    return direct() is not None


def _seek(env: VineNavEnv) -> int:
    """Bend towards the obstacle surface nearest the tip, and grow (actions 1, 3, 5)."""
    pts = env.backbone()
    tip, heading = pts[-1], math.atan2(*(pts[-1] - pts[-2])[::-1])
    axes, reach = safe_zones(env.config.obstacles, env.config.vine.robot_radius)
    gap = axis_distance(tip[None, :], axes)[0] - reach
    k = int(np.argmin(gap))
    target = axis_points(tip[None, :], axes[k : k + 1])[0, 0] - tip
    turn = (math.atan2(target[1], target[0]) - heading + math.pi) % (2.0 * math.pi) - math.pi
    return 1 if turn > 0.1 else 5 if turn < -0.1 else 3


def _steps(
    env: VineNavEnv,
    obstacles: tuple,
    steps: int,
    seed: int,
    sim: VineSim | None,
    seek: bool = False,
) -> list[tuple]:
    """The bench trajectory on ``env`` (see :func:`_trajectory`); ``sim``: time bare steps.

    Episodes of at most 100 steps through the package's one episode loop
    (:func:`~vine_mujoco.envs.episodes.run_episode`), the first reset seeded, each ending
    at the goal or at ``s_max``; a policy bends left and grows until the vine touches an
    obstacle, then acts at random, and each env step is timed where it is taken.
    """
    rng = np.random.default_rng(seed)
    records: list[tuple] = []
    touched = [False]

    def policy(obs: np.ndarray, env: VineNavEnv) -> int:
        if seek and not touched[0]:
            return _seek(env)
        return 1 if obstacles and not touched[0] else int(rng.integers(6))

    def timed_step(env: VineNavEnv, action: int) -> tuple:
        if sim is not None:
            before = (sim.get_state(), sim.data.qacc_warmstart.copy())
            asked = env._action_deltas(action)  # (ds, dkappa) asked of the sim
        # the wall clock inside the CPU clock's reads: each read of the thread's CPU time
        # is a system call here (about 2.4 us, 0.7% of a step in contact), not the env's
        c0 = time.thread_time()
        t0 = time.perf_counter()
        out = env.step(action)
        elapsed = time.perf_counter() - t0
        cpu = time.thread_time() - c0
        info = out[4]
        touched[0] = bool(info["contacts"])
        timed = seek or not obstacles or touched[0]
        bare = repeated = 0.0
        if sim is not None and timed:
            bare, repeated = _time_bare(sim, before, info["substeps"], asked)
        records.append((timed, elapsed, info["substeps"], bare, repeated, cpu, touched[0]))
        return out

    episodes_until(env, policy, timed_step, records, steps, seed, touched)
    return records


def episodes_until(  # noqa: PLR0913
    env: Any,
    policy: Any,
    step: Any,
    records: list,
    steps: int,
    seed: int,
    touched: list,
    length: Any = lambda e: e.length,
) -> None:
    """Run episodes of at most 100 steps on ``env`` until ``records`` holds ``steps``.

    Through the package's one episode loop, the first reset seeded with ``seed``, each
    episode ending at ``s_max`` (``length(env)``: the vine's length); ``step`` times and
    records each step, and ``touched[0]`` is reset to False at each episode's start.
    """
    first = True
    while len(records) < steps:
        touched[0] = False
        run_episode(
            env,
            policy,
            None,
            seed if first else None,
            min(100, steps - len(records)),
            step=step,
            stop=lambda e, info: length(e) >= e.config.s_max,
        )
        first = False


def _time_bare(
    sim: VineSim,
    before: tuple[VineState, np.ndarray],
    substeps: int,
    asked: tuple[float, float],
) -> tuple[float, float]:
    """CPU seconds of the last control step's substeps run as bare ``mj_step`` calls.

    The step is redone untimed from ``before`` (its starting state and warm start; the
    dynamics are deterministic), asking the sim for the same ``(ds, dkappa)`` as the env
    did (a blocked step grows less than it asked: asking for what it grew would take
    other rounds of the growth rule), with every substep's start logged
    (``VineSim.substep_log``), then each substep is set up from its start (joint
    angles, rest velocities, the solver's warm start: the bare step then reproduces the
    env's substep to rounding, tested) and stepped 5 times; the mean counts. The sim is
    left as the env step left it. ``repeated`` steps each start 5 times without
    restoring the warm start, as this bench did before: every repetition after the
    first starts the solver at its own answer, an easier step than the env's.
    """
    after = (sim.get_state(), sim.data.qacc_warmstart.copy())
    state, warm = before
    sim.set_state(state)  # the stage the step started in (a step may grow into the next)
    sim.data.qacc_warmstart[:] = warm
    sim.substep_log = []
    sim.step(ds=asked[0], dkappa=asked[1])
    starts, sim.substep_log = sim.substep_log, None
    if len(starts) != substeps:
        raise RuntimeError("bench: the redone step took other substeps than the env step")
    reps = 5
    bare = repeated = 0.0
    for length, kappa, qpos, warmstart in starts:
        sim.set_state(VineState(length, kappa, qpos))
        b, r = time_substep(sim.model, sim.data, qpos, warmstart, reps)
        bare, repeated = bare + b, repeated + r
    sim.set_state(after[0])
    sim.data.qacc_warmstart[:] = after[1]
    return bare, repeated


def time_substep(
    m: mujoco.MjModel, d: mujoco.MjData, qpos: np.ndarray, warmstart: np.ndarray, reps: int
) -> tuple[float, float]:
    """Mean CPU seconds of a bare ``mj_step`` from ``qpos`` at rest, over ``reps`` steps.

    Returns ``(bare, repeated)``: each step from ``qpos`` with zero velocities and the
    solver's warm start ``warmstart``, and each without restoring the warm start.
    """
    t0 = time.thread_time()
    for _ in range(reps):
        d.qpos[:] = qpos
        d.qvel[:] = 0.0
        d.qacc_warmstart[:] = warmstart
        mujoco.mj_step(m, d)
    bare = (time.thread_time() - t0) / reps
    t0 = time.thread_time()
    for _ in range(reps):
        d.qpos[:] = qpos
        d.qvel[:] = 0.0
        mujoco.mj_step(m, d)
    return bare, (time.thread_time() - t0) / reps


def _run(
    name: str, backend: str, obstacles: tuple, steps: int, seed: int, seek: bool = False
) -> dict:
    bare = backend == "mujoco" and bool(obstacles)
    records, loop = _trajectory(backend, obstacles, steps, seed, bare, seek)
    return summarise(name, records, steps, loop, bare, seek)


def summarise(
    name: str,
    records: list[tuple],
    steps: int,
    loop: tuple[str, str] | None,
    bare: bool,
    seek: bool = False,
    stall_s: float | None = None,
) -> dict:
    """One configuration's figures from its trajectory's ``records`` (see :func:`_trajectory`).

    ``stall_s``: the overhead (CPU time less the bare substeps, s) above which a step counts
    as stalled; default :data:`STALL_S`.

    Raises:
        ValueError: If no step was timed.
    """
    timed = [r for r in records if r[0]]
    if not timed:
        raise ValueError(
            f"none of the {steps} steps of {name} ended in contact, so none was "
            "timed (the vine reaches the obstacle after about 30 steps); take more steps"
        )
    env_s = float(sum(r[1] for r in timed))
    substeps = np.array([r[2] for r in timed])
    out = {
        "steps_timed": len(timed),
        "steps_per_s": len(timed) / env_s,
        "substeps_mean": float(substeps.mean()),
    }
    if seek:
        touching = [r for r in timed if r[6]]
        out["contact_fraction"] = len(touching) / len(timed)
        out["steps_per_s_in_contact"] = (
            len(touching) / float(sum(r[1] for r in touching)) if touching else None
        )
    if loop is not None:
        out["settle_loop"], out["settle_loop_reason"] = loop
    if bare:
        cpu_s = float(sum(r[5] for r in timed))
        bare_s = float(sum(r[3] for r in timed))
        repeated_s = float(sum(r[4] for r in timed))
        # Steps whose CPU time exceeds their bare physics by more than STALL_S carried a
        # stall of the machine, not Python (see STALL_S): the ratio leaves them out.
        limit = STALL_S if stall_s is None else stall_s
        kept = [r for r in timed if r[5] - r[3] <= limit]
        out.update(
            {
                "mj_step_us": bare_s / substeps.sum() * 1e6,
                "overhead_ratio": sum(r[5] for r in kept) / sum(r[3] for r in kept),
                "overhead_ratio_all_steps": cpu_s / bare_s,
                "steps_stalled": len(timed) - len(kept),
                "overhead_ratio_wall": env_s / bare_s,
                "mj_step_us_repeated": repeated_s / substeps.sum() * 1e6,
                "overhead_ratio_vs_repeated": cpu_s / repeated_s,
            }
        )
    return out


def run_bench(steps: int = 2000, seed: int = 0, progress: bool = True, scene: tuple = ()) -> dict:
    """Run every configuration and return the report of ``vine-mujoco bench``.

    ``scene``: obstacles (circles and walls) of an extra configuration ``mujoco_scene``
    (see the module docstring); none: only the paper's configurations.

    Raises:
        ValueError: If a configuration times no step (too few ``steps`` to reach the
            obstacle).
    """
    results = {}
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(CONFIGS) + bool(scene), desc="bench", unit="config", leave=False)
    configs = dict(CONFIGS)
    if scene:
        configs["mujoco_scene"] = ("mujoco", tuple(scene))
    try:
        for name, (backend, obstacles) in configs.items():
            results[name] = _run(name, backend, obstacles, steps, seed, name == "mujoco_scene")
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    mj = results["mujoco_obstacle"]
    return {
        "env_steps_per_s": {k: v["steps_per_s"] for k, v in results.items()},
        "mj_step_us": mj.get("mj_step_us"),
        "substeps_per_env_step": mj["substeps_mean"],
        "overhead_ratio": mj.get("overhead_ratio"),
        "details": {
            **results,
            "settle_loop": mj["settle_loop"],
            "settle_loop_reason": mj["settle_loop_reason"],
            "compiled_settle": mj["settle_loop"] == COMPILED,
        },
    }
