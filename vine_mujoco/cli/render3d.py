"""``vine-mujoco render --3d``: rollout videos of the spatial env (VineNav3D)."""

from __future__ import annotations

import argparse
import json

from vine_mujoco.cli.common import refuse_with
from vine_mujoco.cli.shape import scene3d_from
from vine_mujoco.config.checks import check_frame_size, check_positive

OUT_SUFFIXES3D = (".mp4", ".gif", ".png")
"""``--out``'s suffixes with ``--3d`` (``report.video3d.OUTPUT_SUFFIXES3D``, checked before
that module's SB3 and torch are imported)."""

MAX_STEPS3D = 100
"""``render --3d``'s default episode limit: ``VineNav3D-v0``'s."""


def run_render3d(args: argparse.Namespace) -> int:
    """Record the 3D video (or picture); print its summary as JSON.

    Raises:
        ValueError: One line, for an option that has no 3D form, a planar ``--scene``, a
            goal that is not X Y Z, or a bad value (before any rollout).
    """
    from vine_mujoco.config.outputs import check_output_file
    from vine_mujoco.config.scene3d import RandomScene3D
    from vine_mujoco.config.task3d import SCENARIOS3D

    refuse_with(
        args,
        "--3d",
        {
            "--obstacle": args.obstacle,
            "--scenes": args.scenes,
            "--scene-preset": args.scene_preset,
            "--goals-per-scene": args.goals_per_scene,
            "--walled": args.walled,
        },
    )
    if args.random_scene and args.scene is not None:
        raise ValueError("--random-scene: --scene is not allowed with it")
    if args.scenario is not None:
        refuse_with(
            args, "--scenario", {"--scene": args.scene, "--random-scene": args.random_scene}
        )
    if args.goal is not None and len(args.goal) != 3:
        raise ValueError(f"--goal: with --3d give X Y Z, got {len(args.goal)} values")
    out = check_output_file(args.out, "--out", OUT_SUFFIXES3D)
    check_frame_size(args.width, args.height)
    if args.success_radius is not None:
        check_positive("success_radius", args.success_radius)
    env: dict = {"backend": args.backend}
    if args.scene is not None:
        env["scene"] = scene3d_from(args, "render")
    if args.random_scene:
        env["random_scene"] = RandomScene3D()
    if args.scenario is not None:
        sc = SCENARIOS3D[args.scenario]
        env["obstacles"] = sc.obstacles
        env.update(
            goal_x_range=sc.goal_x_range, goal_y_range=sc.goal_y_range, goal_z_range=sc.goal_z_range
        )
    if args.goal is not None:
        env["goal"] = tuple(args.goal)
    if args.success_radius is not None:
        env["d_max"] = args.success_radius
    from vine_mujoco.report.video3d import record_rollouts3d  # SB3 and torch: checked first

    summary = record_rollouts3d(
        args.policy,
        out,
        episodes=args.episodes,
        seed=args.seed,
        max_steps=args.max_steps or MAX_STEPS3D,
        fps=args.fps,
        width=args.width,
        height=args.height,
        progress=not args.no_progress,
        **env,
    )
    print(json.dumps(summary))
    return 0


__all__ = ["MAX_STEPS3D", "OUT_SUFFIXES3D", "run_render3d"]
