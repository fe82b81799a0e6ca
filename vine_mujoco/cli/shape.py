"""``vine-mujoco shape`` (one equilibrium) and ``export-model`` (MJCF for MuJoCo's viewer)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from vine_mujoco.cli.common import (
    BACKEND_CHOICES,
    add_command,
    add_obstacle_args,
    add_vine_args,
    finite,
    need,
    obstacles_from,
    path,
    refuse_base,
    refuse_with,
)
from vine_mujoco.config import PAPER_OBSTACLE, ShapeQuery, SimConfig, VineConfig
from vine_mujoco.config.outputs import check_output_dir
from vine_mujoco.config.physical import CONTACT_FORMS
from vine_mujoco.config.scene import SHIPPED_SCENES, is_bare_name
from vine_mujoco.config.scene3d import (
    SHIPPED_SCENES3D,
    Scene3D,
    load_scene3d,
    scene_dimension,
)


def scene3d_from(args: argparse.Namespace, command: str) -> Scene3D:
    """The :class:`~vine_mujoco.config.scene3d.Scene3D` of ``--scene`` (empty without one).

    Raises:
        ValueError: For a planar scene file (naming the fix) or an invalid 3D one.
    """
    if args.scene is None:
        return Scene3D()
    name = str(args.scene)
    if is_bare_name(name) and name not in SHIPPED_SCENES + SHIPPED_SCENES3D:
        raise ValueError(
            f"--scene {name!r}: no such scene ({command} --3d reads a 3D scene file, e.g. "
            f"scene.yaml, or a shipped 3D scene: {list(SHIPPED_SCENES3D)}; the shipped scenes "
            f"{list(SHIPPED_SCENES)} are planar)"
        )
    if scene_dimension(args.scene) == 2:
        raise ValueError(
            f"--scene {str(args.scene)!r}: a planar scene (no 'dimension: 3'); {command} --3d "
            "reads a 3D scene file (spheres, cylinders, boxes), or drop --3d"
        )
    rr = getattr(args, "robot_radius", None) or VineConfig().robot_radius
    return load_scene3d(args.scene, rr)


def refuse_scene3d(args: argparse.Namespace, command: str) -> None:
    """Refuse a 3D ``--scene`` file in the planar form of ``command`` (which has ``--3d``).

    Raises:
        ValueError: ``--scene 'FILE': a 3D scene file ...; add --3d``.
    """
    if args.scene is not None and scene_dimension(args.scene) == 3:
        raise ValueError(
            f"--scene {str(args.scene)!r}: a 3D scene file (dimension: 3); run {command} --3d "
            "for it"
        )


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
    shape.add_argument(
        "--3d",
        dest="three_d",
        action="store_true",
        help="the spatial vine: --scene is a 3D scene file (dimension: 3), the JSON's points "
        "are [x, y, z] and its curvatures [k1, k2]; no --obstacle",
    )
    shape.add_argument(
        "--phi",
        type=finite,
        default=None,
        help="with --3d: the bending plane (rad; default 0 bends toward +y, pi/2 toward +z)",
    )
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
        "equilibrium (keyframe 'current'); with --3d, one file of the spatial vine.",
    )
    exp.add_argument(
        "--out-dir",
        type=path,
        default=None,
        help="output folder (default runs/models); not with --3d",
    )
    exp.add_argument(
        "--3d",
        dest="three_d",
        action="store_true",
        help="write one MJCF of the spatial vine instead: --length, ramped to --kappa in the "
        "plane --phi among --scene's obstacles (a 3D scene file), settled (keyframe "
        "'current'), to --out",
    )
    exp.add_argument("--out", type=path, default=None, help="with --3d: the MJCF file (.xml)")
    exp.add_argument(
        "--scene",
        default=None,
        metavar="FILE",
        help="with --3d: the obstacles and base of a 3D scene file (default none)",
    )
    exp.add_argument("--length", type=finite, default=None, help="with --3d: length (m; 3)")
    exp.add_argument("--kappa", type=finite, default=None, help="with --3d: curvature (1/m; 1)")
    exp.add_argument("--phi", type=finite, default=None, help="with --3d: bending plane (rad; 0.5)")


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

    if args.three_d:
        return _run_shape3d(args)
    need("--3d", {"--phi": args.phi})
    refuse_scene3d(args, "shape")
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
    return _print_shape(solve_shape(query, backend=args.backend, contact=contact, sim=sim), args)


def _print_shape(result: Any, args: argparse.Namespace) -> int:
    """Print a shape result (planar or 3D) as ``--json`` asks: its document or one line."""
    doc = result.to_json()
    if args.json:
        print(json.dumps(doc))
    else:
        tip = ", ".join(f"{v:.4f}" for v in doc["tip"])
        print(
            f"{doc['backend']}: tip ({tip}) m, {len(doc['points']) - 1} segments, "
            f"{len(doc['contacts'])} contacts, solved in {result.seconds * 1e3:.1f} ms"
        )
    return 0


def _run_shape3d(args: argparse.Namespace) -> int:
    """``shape --3d``: one spatial equilibrium, printed as JSON or a one-line summary."""
    from vine_mujoco.config.shape3d import ShapeQuery3D
    from vine_mujoco.validation.shape3d import solve_shape3d

    if args.obstacle:
        raise ValueError(
            "--obstacle: a planar circle; with --3d give the obstacles in a 3D --scene file "
            "(a vertical post is cylinder: [x, y, z1, x, y, z2, r])"
        )
    scene = scene3d_from(args, "shape")
    vine, sim, contact = _physical(args)
    query = ShapeQuery3D(
        length=args.length,
        kappa=args.kappa,
        phi=0.0 if args.phi is None else args.phi,
        obstacles=scene.obstacles,
        segments=args.segments,
        vine=vine,
        ramp_steps=args.ramp_steps,
        base=scene.base,
    )
    return _print_shape(solve_shape3d(query, args.backend, contact, sim), args)


def run_export(args: argparse.Namespace) -> int:
    """Write the two settled planar models, or the one 3D model; print their paths."""
    from vine_mujoco.physics.sim import VineSim

    if args.three_d:
        return _run_export3d(args)
    need("--3d", {"--out": args.out, "--scene": args.scene, "--length": args.length})
    need("--3d", {"--kappa": args.kappa, "--phi": args.phi})
    out = check_output_dir(args.out_dir or Path("runs/models"), "--out-dir")
    free = VineSim(length=3.0, kappa=0.0)
    free.ramp_target_curvature(0.5)
    print(free.export(str(out / "vine_free.xml")))
    obst = VineSim(obstacles=[PAPER_OBSTACLE], length=3.0, kappa=0.0)
    obst.ramp_target_curvature(1.0)
    print(obst.export(str(out / "vine_obstacle.xml")))
    return 0


def _run_export3d(args: argparse.Namespace) -> int:
    """``export-model --3d``: the settled spatial vine as one MJCF file."""
    from vine_mujoco.config.outputs import check_output_file
    from vine_mujoco.config.shape3d import ShapeQuery3D
    from vine_mujoco.reference.kinematics3d import curvature_vector
    from vine_mujoco.validation.shape3d import shape_sim3d

    refuse_with(args, "--3d", {"--out-dir": args.out_dir})
    if args.out is None:
        raise ValueError("--out: required with --3d (the MJCF file to write, P.xml)")
    out = check_output_file(args.out, "--out", (".xml",))
    scene = scene3d_from(args, "export-model")
    query = ShapeQuery3D(
        length=3.0 if args.length is None else args.length,
        kappa=1.0 if args.kappa is None else args.kappa,
        phi=0.5 if args.phi is None else args.phi,
        obstacles=scene.obstacles,
        base=scene.base,
    )
    sim = shape_sim3d(query)
    sim.ramp_target_curvature(curvature_vector(query.kappa, query.phi), query.ramp_steps)
    print(sim.export(out))
    return 0
