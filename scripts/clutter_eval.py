"""Evaluate policies over random scenes they never saw, beside the planner.

Each scene is drawn by the random-scene generator of a preset (default ``clutter``) from
``seed + i``; in it ``--goals`` uniform goals outside every obstacle (from the same
seed) are evaluated with
``vine_mujoco.rl.evaluate.evaluate`` (the policy and the optimal planner of that scene,
searched once and cached). "Reachable" goals are the planner's. Prints and writes JSON:
per policy the share of reachable goals reached, the median step ratio to the planner
(over goals both reach) and the per-scene rows.

    python scripts/clutter_eval.py --policy models/agents/clutter.zip --policy greedy \\
        --scenes 20 --goals 20 --seed 5000 --json runs/clutter-test.json
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from vine_mujoco.config.outputs import check_output_file, write_json
from vine_mujoco.config.physical import point_axis_distance
from vine_mujoco.config.task import NavConfig
from vine_mujoco.core.scenes import sample_scene
from vine_mujoco.reference.interaction import free_arc_points
from vine_mujoco.rl.evaluate import evaluate
from vine_mujoco.rl.presets import load_preset


def scenes(preset: str, n: int, seed: int) -> list[tuple]:
    """The ``n`` scenes of ``preset``'s random-scene generator, scene i from ``seed + i``."""
    cfg = load_preset(preset)
    task = cfg.env
    start = free_arc_points(task.s0, task.kappa0, max(2, math.ceil(task.s0 / 0.05)))
    rr = task.vine.robot_radius
    return [
        sample_scene(cfg.random_scene, np.random.default_rng(seed + i), start, rr).obstacles
        for i in range(n)
    ]


def clear_goals(obstacles: tuple, n: int, seed: int) -> np.ndarray:
    """``n`` goals uniform over the task's ranges (x, then y), outside every safe zone."""
    task = NavConfig(obstacles=obstacles)
    rng, out = np.random.default_rng(seed), []
    rr = task.vine.robot_radius
    while len(out) < n:
        x, y = rng.uniform(*task.goal_x_range), rng.uniform(*task.goal_y_range)
        if all(point_axis_distance(x, y, o) > o.radius + rr for o in obstacles):
            out.append((x, y))
    return np.array(out)


def main() -> None:
    """The command line (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--policy", action="append", required=True, help="zip, greedy, planner")
    p.add_argument("--preset", default="clutter", help="whose random_scene draws the scenes")
    p.add_argument("--scenes", type=int, default=20)
    p.add_argument("--goals", type=int, default=20, help="uniform goals per scene")
    p.add_argument("--seed", type=int, default=5000, help="scene i and its goals: seed + i")
    p.add_argument("--max-steps", type=int, default=200)
    p.add_argument("--json", type=Path, default=None)
    args = p.parse_args()
    if args.json is not None:
        check_output_file(args.json, "--json")
    out: dict = {"preset": args.preset, "seed": args.seed, "scenes": args.scenes, "policies": {}}
    for policy in args.policy:
        rows, hits, reach, ratios = [], 0, 0, []
        for i, obstacles in enumerate(scenes(args.preset, args.scenes, args.seed)):
            goals = clear_goals(obstacles, args.goals, args.seed + i)
            res = evaluate(
                policy,
                scenario=None,
                obstacles=obstacles,
                goals=goals,
                max_steps=args.max_steps,
                seed=args.seed + i,
                progress=False,
                keep_trajectories=False,
            )
            runs, plans = res["episodes"], res["planner_episodes"]
            ok = [r["success"] for r, q in zip(runs, plans, strict=True) if q["success"]]
            hits, reach = hits + sum(ok), reach + len(ok)
            ratios += [
                r["steps"] / q["steps"]
                for r, q in zip(runs, plans, strict=True)
                if r["success"] and q["success"] and q["steps"] > 0
            ]
            rows.append(
                {
                    "scene": i,
                    "obstacles": res["obstacles"],
                    "reachable": len(ok),
                    "reached": int(sum(ok)),
                }
            )
        out["policies"][policy] = {
            "reachable_goals": reach,
            "success_rate_reachable": hits / reach if reach else None,
            "step_ratio_to_planner": float(np.median(ratios)) if ratios else None,
            "rows": rows,
        }
        short = {k: v for k, v in out["policies"][policy].items() if k != "rows"}
        print(policy, json.dumps(short))
    if args.json is not None:
        write_json(args.json, out, name="--json")


if __name__ == "__main__":
    main()
