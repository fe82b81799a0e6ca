"""Where a MuJoCo env step's time goes beyond its bare ``mj_step`` calls.

Usage: python scripts/overhead_split.py [--scene clutter] [--steps 2000] [--seed 0]

Runs ``vine-mujoco bench``'s trajectory of a scene (its contact-seeking policy; without
``--scene``, the paper's obstacle with the obstacle policy) and times, on the same steps,
the env step (thread CPU time), the compiled settles inside it (the calls of
``vine_mujoco.physics.sim._advance`` through its entry point, a settle with its growth
writes and depth check, and of :func:`vine_mujoco.physics.sweep.settle_substeps`, each
wrapped here with a timer) and the bare ``mj_step`` calls of the same substeps (the bench's
``overhead_ratio`` measure). Prints JSON: ``overhead_ratio`` (env step over bare, every
step), ``settle_ratio`` (the compiled settles over bare: the tunnelling checks, the
final kinematics, the growth writes and the calls) and ``python_ratio`` (the rest: the
env, the growth rule's Python, over bare), and the same in microseconds a step. The
wrappers add well under a microsecond a settle.

With ``--scene`` the trajectory is the bench's ``mujoco_scene`` one (its contact-seeking
policy, every step timed); without, its ``mujoco_obstacle`` one (the paper's obstacle,
only the steps that end in contact timed): ``--scene paper`` is therefore not the
default's trajectory.
"""

from __future__ import annotations

import argparse
import json
import time

import vine_mujoco.physics.sim as sim_module
from vine_mujoco.config import PAPER_OBSTACLE
from vine_mujoco.config.scene import as_scene
from vine_mujoco.envs.nav import VineNavEnv
from vine_mujoco.validation import bench


def main() -> None:
    """The command line (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scene", default=None, help="a scene file or name (default: paper obstacle)")
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()
    seek = args.scene is not None
    try:
        obstacles = tuple(as_scene(args.scene).obstacles) if seek else (PAPER_OBSTACLE,)
    except ValueError as exc:
        p.error(str(exc))
    if not obstacles:
        p.error(f"--scene {args.scene}: the scene has no obstacles")
    env = VineNavEnv(backend="mujoco", obstacles=obstacles, goal=(4.0, 4.0))
    bench._steps(env, obstacles, args.steps, args.seed, None, seek)  # steady state first
    compiled = {"_advance": sim_module._advance, "settle_substeps": sim_module.settle_substeps}
    settle = [0.0]

    def timer(fn):
        def timed(*a):
            t0 = time.thread_time()
            out = fn(*a)
            settle[0] += time.thread_time() - t0
            return out

        return timed

    per_step: list[float] = []
    step = env.step

    def counted(action):
        settle[0] = 0.0
        out = step(action)
        per_step.append(settle[0])
        return out

    sim = env._backend.sim
    entries = sim._advance_entries  # the growth round calls _advance's entry point
    entry = entries.entry
    for name, fn in compiled.items():
        setattr(sim_module, name, timer(fn))
    entries.entry = lambda key, a: timer(entry(key, a))
    env.step = counted
    try:
        records = bench._steps(env, obstacles, args.steps, args.seed, sim, seek)
    finally:
        for name, fn in compiled.items():
            setattr(sim_module, name, fn)
        del entries.entry
    rows = [(r, s) for r, s in zip(records, per_step, strict=True) if r[0]]
    cpu, bare = sum(r[5] for r, _ in rows), sum(r[3] for r, _ in rows)
    settles = sum(s for _, s in rows)
    n = len(rows)
    print(
        json.dumps(
            {
                "scene": args.scene or "paper obstacle",
                "steps_timed": n,
                "bare_us_per_step": bare / n * 1e6,
                "overhead_ratio": cpu / bare,
                "settle_ratio": settles / bare,
                "python_ratio": (cpu - settles) / bare,
                "settle_overhead_us_per_step": (settles - bare) / n * 1e6,
                "python_us_per_step": (cpu - settles) / n * 1e6,
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
