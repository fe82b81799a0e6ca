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
    refuse_with,
)
from vine_mujoco.config import PAPER_OBSTACLE, ShapeQuery, SimConfig, VineConfig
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
    shape.add_argument(
        "--params",
        default=None,
        metavar="FILE",
        help="the vine (its segment length, bending weights, robot radius, tip friction), "
        "the solver's settings and the contact form from a parameter file, as replay "
        "--params reads (a file, or a shipped one's name: default, diffvine), in metres as "
        "written; not with --gamma1, --gamma2, --robot-radius or --contact",
    )
    # None: not typed (the defaults apply unless --params gives the values)
    shape.set_defaults(gamma1=None, gamma2=None, robot_radius=None, contact=None)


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


def _physical(args: argparse.Namespace) -> tuple[VineConfig, SimConfig | None, str]:
    """The vine, solver settings and contact form of ``--params`` or the options."""
    if args.params is None:
        d = VineConfig()
        vine = VineConfig(
            gamma1=d.gamma1 if args.gamma1 is None else args.gamma1,
            gamma2=d.gamma2 if args.gamma2 is None else args.gamma2,
            robot_radius=d.robot_radius if args.robot_radius is None else args.robot_radius,
        )
        return vine, None, args.contact or "ends"
    from vine_mujoco.config.replay_params import load_params

    typed = {"--gamma1": args.gamma1, "--gamma2": args.gamma2}
    typed |= {"--robot-radius": args.robot_radius, "--contact": args.contact}
    refuse_with(args, "--params", typed)
    params = load_params(args.params)
    return params.vine, params.sim, params.contact


def run_shape(args: argparse.Namespace) -> int:
    """Solve one equilibrium; print it as JSON or a one-line summary."""
    from vine_mujoco.validation.shape import solve_shape

    refuse_base(args, "shape")
    vine, sim, contact = _physical(args)
    query = ShapeQuery(
        length=args.length,
        kappa=args.kappa,
        obstacles=obstacles_from(args),
        segments=args.segments,
        vine=vine,
        ramp_steps=args.ramp_steps,
    )
    result = solve_shape(query, backend=args.backend, contact=contact, sim=sim)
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
