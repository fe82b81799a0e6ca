"""``vine-mujoco distill``: planner labels over random scenes, sharded, resumable."""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

from vine_mujoco.cli.common import (
    add_command,
    add_json_out,
    add_no_progress,
    count,
    interrupted,
    obstacle_count,
    path,
    seed,
    write_json_doc,
)
from vine_mujoco.config.outputs import check_output_file

DEFAULT_OUT = "runs/distill"
"""Default ``--out``."""


def register_distill(sub: argparse._SubParsersAction) -> None:
    """Add ``distill`` to the subparsers ``sub``."""
    p = add_command(
        sub,
        "distill",
        run_distill_command,
        aliases=lambda args: {"goals_per_scene": "--goals-per-scene", "out": "--out"},
        help="label random scenes with the optimal planner (behaviour-cloning data)",
        description="Draws --scenes random scenes (scene i from --seed + i; by default the "
        "test distribution: 2-6 circles of radius 0.2-0.5 m, 0-2 walls 0.6-1.5 m long, "
        "centres x in [0.6, 4], y in [-3.5, 3.5]; or --scene-preset's generator), "
        "--goals-per-scene uniform goals in each (x in [0, 4], y in [-4, 4], outside the "
        "safe zones, from the same seed), searches each scene once with the lattice "
        "planner up to --max-steps and replays every goal's plan on MuJoCo, labelling each "
        "state on it with the planner's action (an unreachable goal: the way to its "
        "closest approach). Writes one shard per scene (scene-SEED.npz: the states as "
        "joint angles, s, kappa, rates and tip, so any observation can be computed later; "
        "the labels: state, goal, action, steps left, reachable) atomically into --out, "
        "beside distill.json (the settings) and summary.json, and prints the summary "
        "JSON: scenes, labels, plans and labels per second, seconds, and the cost per "
        "obstacle count. A folder that holds a run is refused unless --resume (label the "
        "missing scenes; the same settings) or --overwrite; Ctrl-C loses no finished "
        "shard (exit code 130), --resume continues.",
    )
    p.add_argument(
        "--scenes", type=count, required=True, metavar="N", help="random scenes to label"
    )
    p.add_argument(
        "--seed", type=seed, default=0, help="seed of scene 0 and its goals (scene i: seed + i)"
    )
    p.add_argument(
        "--goals-per-scene",
        type=count,
        default=60,
        metavar="K",
        help="goals per scene (default 60)",
    )
    p.add_argument(
        "--max-steps",
        type=count,
        default=200,
        help="the planner's depth limit and episode limit (steps, default 200)",
    )
    p.add_argument(
        "--scene-preset",
        default=None,
        metavar="PRESET",
        help="draw the scenes with this preset's random-scene generator (a preset with "
        "scene: random; its generator only, the task stays the default one: the scenes "
        "and goals are those of evaluate --scenes with that preset and seed)",
    )
    p.add_argument(
        "--circles",
        type=obstacle_count,
        default=None,
        metavar="K|LO-HI",
        help="circles per scene instead of the generator's count range",
    )
    p.add_argument(
        "--walls",
        type=obstacle_count,
        default=None,
        metavar="K|LO-HI",
        help="walls per scene instead of the generator's count range",
    )
    p.add_argument("--out", type=path, default=None, help=f"run folder (default {DEFAULT_OUT})")
    p.add_argument(
        "--workers",
        type=count,
        default=2,
        help="processes labelling scenes (default 2; 1: this process)",
    )
    again = p.add_mutually_exclusive_group()
    again.add_argument(
        "--resume", action="store_true", help="label the scenes --out does not hold yet"
    )
    again.add_argument(
        "--overwrite", action="store_true", help="replace the run in --out (its shards removed)"
    )
    add_json_out(p)
    add_no_progress(p)


def _range(value: int | tuple[int, int]) -> tuple[int, int]:
    return (value, value) if isinstance(value, int) else value


def run_distill_command(args: argparse.Namespace) -> int:
    """Label the scenes; print the summary JSON (also ``--json``)."""
    from vine_mujoco.rl.distill import DISTILL_SCENES, DistillSpec
    from vine_mujoco.rl.distill_run import run_distill

    if args.json is not None:
        check_output_file(args.json, "--json", (".json",))
    generator, source = DISTILL_SCENES, "distill"
    if args.scene_preset is not None:
        from vine_mujoco.rl.presets import load_preset

        cfg = load_preset(args.scene_preset)
        if cfg.scene != "random":
            raise ValueError(
                f"--scene-preset: {args.scene_preset!r} draws no random scenes (its scene is "
                f"{cfg.scene!r}, not 'random')"
            )
        generator, source = cfg.random_scene, Path(args.scene_preset).stem
    counts = {}
    if args.circles is not None:
        counts["circles"] = _range(args.circles)
    if args.walls is not None:
        counts["walls"] = _range(args.walls)
    if counts:
        generator = replace(generator, **counts)
    spec = DistillSpec(
        scenes=args.scenes,
        seed=args.seed,
        goals_per_scene=args.goals_per_scene,
        max_steps=args.max_steps,
        generator=generator,
        source=source,
    )
    summary = run_distill(
        spec,
        args.out if args.out is not None else DEFAULT_OUT,
        workers=args.workers,
        resume=args.resume,
        overwrite=args.overwrite,
        progress=not args.no_progress,
    )
    if summary["interrupted"]:
        return interrupted(
            f"vine-mujoco distill: interrupted with {summary['shards']} of {spec.scenes} "
            f"scenes labelled in {summary['out']}; continue with --resume"
        )
    write_json_doc(summary, args.json)
    print(json.dumps(summary, indent=2))
    return 0
