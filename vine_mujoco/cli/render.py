"""``vine-mujoco render``: rollout videos of a policy, in one scene or in several."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from vine_mujoco.cli.common import (
    BACKEND_CHOICES,
    GOALS_PER_SCENE,
    add_command,
    add_no_progress,
    add_obstacle_args,
    add_scene_set_args,
    base_from,
    count,
    finite,
    hint_3d_agent,
    need,
    obstacles_from,
    path,
    refuse_3d_agent,
    refuse_with,
    seed,
)
from vine_mujoco.cli.render3d import run_render3d
from vine_mujoco.cli.shape import refuse_scene3d
from vine_mujoco.config.checks import check_frame_size, check_positive
from vine_mujoco.config.outputs import check_output_file
from vine_mujoco.config.task import POLICIES
from vine_mujoco.config.task3d import SCENARIOS3D

SCENE_DRAWS = 20
"""``render --scenes N`` looks for its N scenes among the first ``SCENE_DRAWS * N``."""


def register_render(sub: argparse._SubParsersAction) -> None:
    """Add ``render`` to the subparsers ``sub``."""
    ren = add_command(
        sub,
        "render",
        run_render,
        aliases=lambda args: {"d_max": "--success-radius", "count": "--scenes"},
        help="record rollouts of a policy as a video",
        description="Runs --episodes rollouts of the policy in VineNav and writes one video. "
        "--scenes N instead records one episode in each of N random scenes, those of "
        "evaluate --scenes with the same --seed (scene i from --seed + i, --scene-preset's "
        "generator), each towards the first of its --goals-per-scene goals the planner "
        "reaches in 200 steps (scenes where it reaches none are passed over; --walled "
        "passes over those without a wall); --scenes FILE one in each scene of a scene list. "
        "--3d records the spatial env VineNav3D instead, in a perspective view (docs/env3d.md).",
    )
    ren.add_argument(
        "--policy",
        default="greedy",
        help=f"{', '.join(POLICIES)} (optimal search, one-step look-ahead, uniform), a shipped "
        "agent's name (obstacle, clutter, ...) or PATH.zip",
    )
    ren.add_argument(
        "--goal",
        type=finite,
        nargs="+",
        metavar="C",
        default=None,
        help="a fixed goal X Y (m; with --3d X Y Z) for every episode (default: a goal "
        "sampled per episode)",
    )
    add_obstacle_args(ren)
    ren.add_argument(
        "--episodes", type=count, default=1, help="episodes recorded, one after another"
    )
    add_scene_set_args(
        ren,
        "one episode in each of N random scenes (evaluate --scenes' scenes), or in each "
        "scene of a scene list (YAML)",
    )
    ren.add_argument(
        "--walled",
        action="store_true",
        help="with --scenes: pass over the scenes without a wall (the README's GIF)",
    )
    ren.add_argument(
        "--max-steps", type=count, default=None, help="episode limit (steps; 200, with --3d 100)"
    )
    ren.add_argument(
        "--seed",
        type=seed,
        default=0,
        help="episode k resets with seed + k (with --scenes, scene i's episode: seed + i)",
    )
    ren.add_argument(
        "--backend", choices=BACKEND_CHOICES, default="mujoco", help="simulator backend"
    )
    ren.add_argument(
        "--success-radius",
        type=finite,
        default=None,
        metavar="R",
        help="success radius (the env's d_max, default 0.1 m): episodes end within R",
    )
    ren.add_argument("--fps", type=count, default=10, help="frames per second (a frame a step)")
    ren.add_argument("--width", type=int, default=640, help="frame width (pixels)")
    ren.add_argument("--height", type=int, default=480, help="frame height (pixels)")
    ren.add_argument(
        "--out",
        type=path,
        default=Path("runs/rollout.mp4"),
        help=".mp4 or .gif; with --3d also .png (the last frame)",
    )
    ren.add_argument(
        "--3d",
        dest="three_d",
        action="store_true",
        help="the spatial env VineNav3D: --policy planner, greedy, random or PATH.zip, "
        "--scene a 3D scene file (dimension: 3) or --scenario, a perspective view with floor "
        "and shadows",
    )
    ren.add_argument(
        "--scenario",
        choices=tuple(SCENARIOS3D),
        default=None,
        help="with --3d: a 3D scenario's obstacles and goal ranges (3d-obstacle: a sphere of "
        "radius 0.5 m about (1, 2, 0))",
    )
    ren.add_argument(
        "--random-scene",
        action="store_true",
        help="with --3d: random obstacles (RandomScene3D's defaults), new at every episode",
    )
    add_no_progress(ren)


def run_render(args: argparse.Namespace) -> int:
    """Record the video; print its summary.

    The arguments' values are checked (one-line errors) before the policy's libraries
    (SB3, torch) are imported.
    """
    check_frame_size(args.width, args.height)
    if args.success_radius is not None:  # NavConfig's check of d_max, before the policy loads
        check_positive("success_radius", args.success_radius)
    if args.three_d:
        return run_render3d(args)
    need("--3d", {"--random-scene": args.random_scene, "--scenario": args.scenario})
    refuse_3d_agent(str(args.policy), "--policy", "add --3d")
    refuse_scene3d(args, "render")
    if args.goal is not None and len(args.goal) != 2:
        raise ValueError(f"--goal: give X Y (with --3d X Y Z), got {len(args.goal)} values")
    if args.max_steps is None:
        args.max_steps = 200
    if args.scenes is not None:
        return _run_scenes(args)
    need(
        "--scenes",
        {
            "--goals-per-scene": args.goals_per_scene,
            "--scene-preset": args.scene_preset,
            "--walled": args.walled,
        },
    )
    check_output_file(args.out, "--out", (".mp4", ".gif"))
    obstacles, base = obstacles_from(args), base_from(args)
    from vine_mujoco.render import record_rollouts
    from vine_mujoco.rl.evaluate import resolve_policy
    from vine_mujoco.rl.policies import policy_env_options

    with hint_3d_agent():
        policy = resolve_policy(
            args.policy,
            args.seed,
            obstacles=obstacles,
            base=base,
            max_steps=args.max_steps,
            backend=args.backend,
            progress=not args.no_progress,
        )
        options = policy_env_options(args.policy)
        summary = record_rollouts(
            policy,
            args.out,
            episodes=args.episodes,
            seed=args.seed,
            max_steps=args.max_steps,
            fps=args.fps,
            width=args.width,
            height=args.height,
            progress=not args.no_progress,
            backend=args.backend,
            goal=tuple(args.goal) if args.goal else None,
            obstacles=obstacles,
            **({} if base is None else {"base": base}),
            **options,
            **({} if args.success_radius is None else {"d_max": args.success_radius}),
        )
    print(json.dumps(summary))
    return 0


def _run_scenes(args: argparse.Namespace) -> int:
    """``render --scenes``: one episode per scene."""
    refuse_with(
        args,
        "--scenes",
        {
            "--goal": args.goal,
            "--obstacle": args.obstacle,
            "--scene": args.scene,
            "--success-radius": args.success_radius,
        },
    )
    if args.episodes != 1:
        raise ValueError("--scenes: --episodes is not allowed with it (one episode a scene)")
    if isinstance(args.scenes, Path):
        refuse_with(args, "--scenes FILE", {"--scene-preset": args.scene_preset})
    check_output_file(args.out, "--out", (".mp4", ".gif"))
    from vine_mujoco.render import record_scene_rollouts
    from vine_mujoco.rl.scene_eval import DEFAULT_SCENE_PRESET, preset_scenes, read_scene_list

    if isinstance(args.scenes, Path):
        scenes, wanted = read_scene_list(args.scenes), None
    else:
        preset = args.scene_preset or DEFAULT_SCENE_PRESET
        scenes, wanted = preset_scenes(preset, SCENE_DRAWS * args.scenes, args.seed), args.scenes
    with hint_3d_agent():
        summary = record_scene_rollouts(
            args.policy,
            scenes,
            args.out,
            count=wanted,
            walled=args.walled,
            goals_per_scene=args.goals_per_scene or GOALS_PER_SCENE,
            seed=args.seed,
            max_steps=args.max_steps,
            fps=args.fps,
            width=args.width,
            height=args.height,
            progress=not args.no_progress,
            backend=args.backend,
        )
    print(json.dumps(summary))
    return 0
