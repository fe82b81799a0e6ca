"""``vine-mujoco fidelity``, ``bench`` and ``stress``: the physics checked and timed."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from vine_mujoco.cli.common import (
    BACKEND_CHOICES,
    add_command,
    add_json_out,
    add_no_progress,
    count,
    obstacle_count,
    path,
    positive,
    refuse_base,
    seed,
    write_json_doc,
)
from vine_mujoco.config.outputs import check_output_file
from vine_mujoco.config.physical import BACKENDS, VineConfig

BENCH_MIN_STEPS = 50
"""Fewest ``bench --steps``: each obstacle run must time some steps in contact."""


def register_fidelity(sub: argparse._SubParsersAction) -> None:
    """Add ``fidelity`` to the subparsers ``sub``."""
    fid = add_command(
        sub,
        "fidelity",
        run_fidelity,
        help="MuJoCo against the closed-form arc and the interaction optimiser",
        description="Free-vine sweep, segment convergence and contact sweep; writes JSON and "
        "the fidelity figure.",
    )
    add_json_out(fid)
    fid.add_argument(
        "--figure",
        type=path,
        default=None,
        metavar="PNG",
        help="the figure (default runs/fidelity.png, with --3d runs/fidelity3d.png; "
        "media/fidelity.png is the README's)",
    )
    fid.add_argument(
        "--quick",
        action="store_true",
        help="each contact and wall scene in one bending direction, alternating (27 of the "
        "54 cases, about half the time); the full sweep is the docs' reference. With --3d: "
        "every other 3D contact case (19 of 38) and the 15 quick planar cases",
    )
    fid.add_argument(
        "--3d",
        dest="three_d",
        action="store_true",
        help="the spatial vine instead: free tip over lengths, curvatures and bending planes, "
        "convergence, MuJoCo against the 3D optimiser (38 contact cases), phi = 0 against "
        "the planar vine, and its figure (about a minute)",
    )
    add_no_progress(fid)


def register_bench(sub: argparse._SubParsersAction) -> None:
    """Add ``bench`` to the subparsers ``sub``."""
    bench = add_command(
        sub,
        "bench",
        run_bench,
        help="environment throughput (steps/s) on both backends",
        description="Steps VineNav on both backends, with and without the paper's obstacle "
        "(in contact), and VineNav3D on MuJoCo in contact with a post (mujoco_3d), and "
        "compares the MuJoCo env step with bare mj_step. The top-level "
        "mj_step_us and overhead_ratio are the paper obstacle's; with --scene, the scene's "
        "are in details.mujoco_scene (steps_per_s_in_contact, contact_fraction, "
        "overhead_ratio).",
    )
    add_json_out(bench)
    bench.add_argument(
        "--steps",
        type=int,
        default=2000,
        help=f"steps per configuration (>= {BENCH_MIN_STEPS})",
    )
    bench.add_argument(
        "--seed", type=seed, default=0, help="seed of the first reset and the actions"
    )
    bench.add_argument(
        "--scene",
        default=None,
        metavar="FILE",
        help="also step the MuJoCo env in this scene (YAML or a shipped name), seeking "
        "contact: env_steps_per_s.mujoco_scene, details.mujoco_scene",
    )
    add_no_progress(bench)


def register_stress(sub: argparse._SubParsersAction) -> None:
    """Add ``stress`` to the subparsers ``sub``."""
    st = add_command(
        sub,
        "stress",
        run_stress,
        help="the physics' invariants under random actions among random obstacles",
        description="Random-action episodes among K random circles (and W walls), the same "
        "actions on "
        "both backends; prints JSON: per backend worst_penetration_m, unconverged_settles, "
        "nonfinite_steps, mujoco_warnings, jumps, releases, snaps, pass_throughs, chord_crossings, "
        "blocked_steps, and tip_disagreement_m (p50, p99, max).",
    )
    st.add_argument("--episodes", type=count, default=100, help="random-action episodes")
    st.add_argument(
        "--obstacles",
        type=obstacle_count,
        default=3,
        metavar="K|LO-HI",
        help="random circles per episode, or a range drawn per episode (e.g. 1-6)",
    )
    st.add_argument(
        "--walls",
        type=obstacle_count,
        default=0,
        metavar="K|LO-HI",
        help="random walls per episode, or a range drawn per episode (default 0)",
    )
    st.add_argument(
        "--seed", type=seed, default=0, help="seed of the obstacles, the goals and the actions"
    )
    st.add_argument(
        "--backend", choices=BACKEND_CHOICES, default=None, help="one backend only (default: both)"
    )
    st.add_argument(
        "--self-contact",
        action="store_true",
        help="the vine collides with itself too (NavConfig.self_contact); its own overlap "
        "counts as penetration and its passes through itself as pass-throughs",
    )
    d = VineConfig()
    st.add_argument(
        "--segment-length",
        type=positive,
        default=d.segment_length,
        metavar="M",
        help=f"the vine's segment length (m, default {d.segment_length})",
    )
    st.add_argument(
        "--robot-radius",
        type=positive,
        default=d.robot_radius,
        metavar="M",
        help=f"the vine's robot radius (m, default {d.robot_radius})",
    )
    st.add_argument(
        "--3d",
        dest="three_d",
        action="store_true",
        help="the spatial vine instead: VineNav3D-v0's 18 random actions among --obstacles "
        "random spheres, posts and boxes, on both backends (the tips compared) or --backend; "
        "no --walls; --self-contact on MuJoCo only; the same counters, plus swings and "
        "straight_pass_throughs",
    )
    add_json_out(st)
    add_no_progress(st)


def run_fidelity(args: argparse.Namespace) -> int:
    """Run the fidelity study; write its JSON and figure, print the summary."""
    from vine_mujoco.validation.fidelity import run_fidelity as fidelity

    if args.json is not None:
        check_output_file(args.json, "--json")
    if args.three_d:
        return _run_fidelity3d(args)
    args.figure = Path("runs/fidelity.png") if args.figure is None else args.figure
    check_output_file(args.figure, "--figure", (".png", ".pdf", ".svg"))
    report = fidelity(args.json, args.figure, show_progress=not args.no_progress, quick=args.quick)
    summary = {
        "quick": report["quick"],
        "free": {k: report["free"][k] for k in ("cases", "tip_error_m", "tip_error_3m_m")},
        "convergence": report["convergence"],
        "contact": {k: v for k, v in report["contact"].items() if k != "rows"},
        "step": report["step"],
    }
    print(json.dumps(summary, indent=2))
    return 0


def _run_fidelity3d(args: argparse.Namespace) -> int:
    """``fidelity --3d``: the spatial studies; write the JSON and figure, print the summary."""
    from vine_mujoco.validation.fidelity3d import run_fidelity3d
    from vine_mujoco.validation.figure3d import plot_fidelity3d

    figure = Path("runs/fidelity3d.png") if args.figure is None else args.figure
    check_output_file(figure, "--figure", (".png", ".pdf", ".svg"))
    report = run_fidelity3d(args.json, quick=args.quick)
    plot_fidelity3d(report, figure)
    summary = {
        "quick": report["quick"],
        "free": report["free"]["tip_error_m"],
        "convergence": report["convergence"]["rows"],
        "contact": {k: v for k, v in report["contact"].items() if k != "rows"},
        "reduction": report["reduction"]["in_plane_m"],
        "step": report["step"],
    }
    print(json.dumps(summary, indent=2))
    return 0


def run_bench(args: argparse.Namespace) -> int:
    """Time the envs; print (and write) the JSON, warn when the scene gave no contact."""
    from vine_mujoco.validation.bench import run_bench as bench
    from vine_mujoco.validation.bench3d import add_bench3d

    if args.steps < BENCH_MIN_STEPS:
        raise ValueError(
            f"--steps must be an integer >= {BENCH_MIN_STEPS} (the obstacle runs reach the "
            f"obstacle after about 30 steps), got {args.steps}"
        )
    if args.json is not None:
        check_output_file(args.json, "--json")
    scene = ()
    if args.scene is not None:
        from vine_mujoco.config.obstacles import check_obstacles
        from vine_mujoco.config.physical import VineConfig
        from vine_mujoco.config.scene import as_scene

        refuse_base(args, "bench")
        scene = check_obstacles(as_scene(args.scene).obstacles, VineConfig().robot_radius)
        if not scene:
            raise ValueError(f"--scene {args.scene}: the scene has no obstacles")
    report = bench(args.steps, args.seed, progress=not args.no_progress, scene=scene)
    add_bench3d(report, args.steps, args.seed)
    print(write_json_doc(report, args.json))
    if scene and report["details"]["mujoco_scene"]["contact_fraction"] == 0.0:
        print(
            f"vine-mujoco bench: warning: the vine touched no obstacle of --scene "
            f"{args.scene} in {args.steps} steps, so nothing was timed in contact "
            "(steps_per_s_in_contact is null)",
            file=sys.stderr,
        )
    return 0


def run_stress(args: argparse.Namespace) -> int:
    """Run the stress episodes; print (and write) the JSON."""
    from vine_mujoco.validation.stress import run_stress as stress

    if args.json is not None:
        check_output_file(args.json, "--json")
    backends = (args.backend,) if args.backend else BACKENDS
    d = VineConfig()
    vine = None  # the default: the report as it was
    if (args.segment_length, args.robot_radius) != (d.segment_length, d.robot_radius):
        vine = VineConfig(segment_length=args.segment_length, robot_radius=args.robot_radius)
    if args.three_d:
        return _run_stress3d(args, vine)
    report = stress(
        args.episodes,
        args.obstacles,
        args.seed,
        backends,
        progress=not args.no_progress,
        self_contact=args.self_contact,
        walls=args.walls,
        vine=vine,
    )
    print(write_json_doc(report, args.json))
    return 0


def _run_stress3d(args: argparse.Namespace, vine: VineConfig | None) -> int:
    """``stress --3d``: the spatial vine's episodes; print (and write) the JSON."""
    from vine_mujoco.validation.stress3d import run_stress3d

    if args.walls != 0:
        raise ValueError("--walls: no walls in 3D (boxes are among --obstacles); drop --walls")
    if args.self_contact and args.backend == "analytic":
        raise ValueError(
            "--self-contact: the 3D analytic backend has no self-contact; drop --backend "
            "analytic (--self-contact --3d runs the MuJoCo vine)"
        )
    if args.backend:
        backends: tuple[str, ...] = (args.backend,)
    else:  # both, but the analytic vine has no self-contact in 3D
        backends = ("mujoco",) if args.self_contact else ("mujoco", "analytic")
    report = run_stress3d(
        args.episodes,
        args.obstacles,
        args.seed,
        progress=not args.no_progress,
        vine=vine,
        backends=backends,
        self_contact=args.self_contact,
    )
    print(write_json_doc(report, args.json))
    return 0
