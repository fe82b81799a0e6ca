"""``vine-mujoco shape`` (one equilibrium) and ``export-model`` (MJCF for MuJoCo's viewer)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from vine_mujoco.cli.common import (
    BACKEND_CHOICES,
    add_command,
    add_obstacle_args,
    add_vine_args,
    finite,
    obstacles_from,
    path,
    refuse_base,
    vine_from,
)
from vine_mujoco.config import PAPER_OBSTACLE, ShapeQuery
from vine_mujoco.config.outputs import check_output_dir
from vine_mujoco.config.physical import CONTACT_FORMS


def register_shape(sub: argparse._SubParsersAction) -> None:
    """Add ``shape`` to the subparsers ``sub``."""
    shape = add_command(
        sub,
        "shape",
        run_shape,
        help="equilibrium shape of one configuration",
        description="Straight vine of --length, target curvature ramped 0 -> --kappa at fixed "
        "length, settled after each increment; prints the final equilibrium.",
    )
    shape.add_argument("--length", type=finite, required=True, help="vine length L (m)")
    shape.add_argument("--kappa", type=finite, required=True, help="final curvature K (1/m)")
    add_obstacle_args(shape, without="the vine grows in an empty plane)")
    shape.add_argument("--segments", type=int, default=None, help="sub-segment count N")
    shape.add_argument("--ramp-steps", type=int, default=20, help="curvature increments")
    shape.add_argument(
        "--backend",
        choices=BACKEND_CHOICES,
        default="mujoco",
        help="mujoco, or analytic (the reference optimiser; 'reference' is read as it)",
    )
    shape.add_argument(
        "--contact",
        choices=CONTACT_FORMS,
        default="ends",
        help="constraint form: segment ends (paper Eq. 4) or closest points of chords",
    )
    shape.add_argument("--json", action="store_true", help="print JSON (default: a summary)")
    add_vine_args(shape)


def register_export(sub: argparse._SubParsersAction) -> None:
    """Add ``export-model`` to the subparsers ``sub``."""
    exp = add_command(
        sub,
        "export-model",
        run_export,
        help="write standalone MJCF files for MuJoCo's viewer",
        description="Writes vine_free.xml (3 m, kappa 0.5 1/m) and vine_obstacle.xml (3 m, "
        "kappa 1.0 1/m against the paper's obstacle (1, 2, 0.5)), each at its settled "
        "equilibrium (keyframe 'current').",
    )
    exp.add_argument(
        "--out-dir",
        type=path,
        default=Path("runs/models"),
        help="output folder (default runs/models)",
    )


def run_shape(args: argparse.Namespace) -> int:
    """Solve one equilibrium; print it as JSON or a one-line summary."""
    from vine_mujoco.validation.shape import solve_shape

    refuse_base(args, "shape")
    query = ShapeQuery(
        length=args.length,
        kappa=args.kappa,
        obstacles=obstacles_from(args),
        segments=args.segments,
        vine=vine_from(args),
        ramp_steps=args.ramp_steps,
    )
    result = solve_shape(query, backend=args.backend, contact=args.contact)
    doc = result.to_json()
    if args.json:
        print(json.dumps(doc))
    else:
        x, y = doc["tip"]
        print(
            f"{doc['backend']}: tip ({x:.4f}, {y:.4f}) m, {len(doc['points']) - 1} segments, "
            f"{len(doc['contacts'])} contacts, solved in {result.seconds * 1e3:.1f} ms"
        )
    return 0


def run_export(args: argparse.Namespace) -> int:
    """Write the two settled models; print their paths."""
    from vine_mujoco.physics.sim import VineSim

    out = check_output_dir(args.out_dir, "--out-dir")
    free = VineSim(length=3.0, kappa=0.0)
    free.ramp_target_curvature(0.5)
    print(free.export(str(out / "vine_free.xml")))
    obst = VineSim(obstacles=[PAPER_OBSTACLE], length=3.0, kappa=0.0)
    obst.ramp_target_curvature(1.0)
    print(obst.export(str(out / "vine_obstacle.xml")))
    return 0
