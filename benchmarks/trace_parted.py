"""Traces one `vine-mujoco stress` episode step by step on both backends.

Quoted in docs/results.md (the episodes that part over 1,000 stress episodes).

    .venv/bin/python benchmarks/trace_parted.py --seed 11 --episode 218 --obstacles 1-6 \
        --walls 0-3 --steps 27

Replays episode ``--episode`` (from 0) of ``vine-mujoco stress --seed S --obstacles A-B
--walls C-D`` (the same scene and actions, :func:`vine_mujoco.validation.stress.episode_draws`)
on the MuJoCo and the analytic env, and prints JSON: per step the action, the tips' gap
(m) and per backend, before the step, the tip's depth in the nearest safe zone (m,
negative inside), the angle between its heading and that zone's outward normal reversed
(degrees: 0 is head-on; the friction cone's edge is at ``atan(tip_friction)``), and after
it the length (m) and whether growth was blocked. Public APIs only.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math

import numpy as np

from vine_mujoco.cli.common import obstacle_count
from vine_mujoco.config.task import NavConfig
from vine_mujoco.core.geometry import axis_distance
from vine_mujoco.core.sliding import normals_at
from vine_mujoco.core.zones import safe_zones
from vine_mujoco.envs.make import make_env
from vine_mujoco.validation.stress import episode_draws


def _span(value: int | tuple[int, int]) -> tuple[int, int]:
    return value if isinstance(value, tuple) else (value, value)


def _contact(env, axes: np.ndarray, reach: np.ndarray) -> dict:
    """The tip's nearest safe zone: its index, depth (m) and angle from head-on (deg)."""
    points = np.asarray(env.unwrapped.backbone(), dtype=float)
    tip = points[-1]
    gaps = axis_distance(tip[None], axes)[0] - reach
    k = int(np.argmin(gaps))
    n = normals_at(float(tip[0]), float(tip[1]), axes, np.array([k], dtype=np.int64))[0]
    d = points[-1] - points[-2]
    heading = d / np.hypot(*d)
    cos = float(np.clip(-heading @ n, -1.0, 1.0))
    return {"zone": k, "depth_m": float(gaps[k]), "from_head_on_deg": math.degrees(math.acos(cos))}


def main() -> None:
    """Parse the arguments, replay the episode on both backends, print the JSON."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=11)
    ap.add_argument("--episode", type=int, required=True)
    ap.add_argument("--obstacles", type=obstacle_count, default=(1, 6))
    ap.add_argument("--walls", type=obstacle_count, default=(0, 3))
    ap.add_argument("--steps", type=int, default=100)
    args = ap.parse_args()
    task = NavConfig(goal=(9.0, 9.0))  # out of reach: no episode ends at a goal
    rng = np.random.default_rng(args.seed)
    draws = episode_draws(
        rng,
        args.episode + 1,
        _span(args.obstacles),
        _span(args.walls),
        task.s0,
        task.vine.robot_radius,
    )
    *_, (obstacles, actions) = draws  # the episodes before it only advance the draws
    axes, reach = safe_zones(obstacles, task.vine.robot_radius)
    envs = {
        b: make_env(dataclasses.replace(task, backend=b, obstacles=tuple(obstacles)))
        for b in ("mujoco", "analytic")
    }
    for env in envs.values():
        env.reset(seed=args.seed + args.episode)
    rows = []
    for t, action in enumerate(actions[: args.steps]):
        row: dict = {"step": t, "action": int(action)}
        for name, env in envs.items():
            before = _contact(env, axes, reach)
            _, _, _, _, info = env.step(action)
            row[name] = {
                **before,
                "length_m": float(env.unwrapped.length),
                "blocked": bool(info["blocked"]),
            }
        row["gap_m"] = float(
            np.hypot(*(envs["mujoco"].unwrapped.tip - envs["analytic"].unwrapped.tip))
        )
        rows.append(row)
    out = {
        "seed": args.seed,
        "episode": args.episode,
        "cone_edge_deg": math.degrees(math.atan(task.vine.tip_friction)),
        "steps": rows,
    }
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
