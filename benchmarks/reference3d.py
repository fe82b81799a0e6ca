"""Measures the spatial reference model: the phi = 0 reduction and 3D contact cases.

Quoted in docs/physics3d.md.

    .venv/bin/python benchmarks/reference3d.py
    .venv/bin/python benchmarks/reference3d.py --contact chords --skip-reduction  # etc.

Prints JSON with three parts:

* ``closed_form``: the largest distance between the 3D closed form and the paper's Eq. 1-2
  turned into the package's frame, over lengths, curvatures (1e-9 to 6 1/m) and planes;
* ``reduction``: the planar fidelity cases (``validation.fidelity.contact_cases`` and
  ``wall_cases``, the quasi-static protocol, 20 steps, the ``--contact`` form: ``ends``
  by default, or ``chords``) solved by the planar optimiser and by the 3D one with ``phi
  = 0``, circles as vertical posts through ``z = 0`` and walls either as in-plane
  capsules (``rod``) or as boxes (``box``): the
  largest in-plane distance between the two shapes' segment ends (m), the largest
  ``|z|``, whether the contact counts agree, and the wall time per case on each side;
* ``contacts``: 3D cases (spheres, posts, boxes, two at once): success, contacts, the KKT
  residual (``InteractionModel3D.kkt_residual``), the worst constraint (m), SLSQP
  iterations and wall time. Public APIs only; one process.
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np

from vine_mujoco.config import Obstacle, ShapeQuery
from vine_mujoco.config.obstacles3d import Box, Cylinder
from vine_mujoco.config.shape3d import ShapeQuery3D
from vine_mujoco.reference.interaction import quasi_static_shape
from vine_mujoco.reference.interaction3d import InteractionModel3D, quasi_static_shape3d
from vine_mujoco.reference.kinematics import pose
from vine_mujoco.reference.kinematics3d import PAPER_TO_OURS, tip3d
from vine_mujoco.validation.fidelity import contact_cases, wall_cases
from vine_mujoco.validation.fidelity3d import REFERENCE_CASES


def _to_3d(ob: object, walls: str) -> object:
    if isinstance(ob, Obstacle):
        return Cylinder(ob.x, ob.y, -2.0, ob.x, ob.y, 2.0, ob.radius)
    if walls == "rod":
        return Cylinder(ob.x1, ob.y1, 0.0, ob.x2, ob.y2, 0.0, ob.half_thickness)
    yaw = math.atan2(ob.y2 - ob.y1, ob.x2 - ob.x1)
    mid = ((ob.x1 + ob.x2) / 2, (ob.y1 + ob.y2) / 2, 0.0)
    return Box(*mid, ob.length / 2, ob.half_thickness, 2.0, yaw)


def closed_form() -> dict:
    """The 3D closed form against the paper's pose (its last column turned by P)."""
    worst = 0.0
    for s in (0.5, 1.0, 3.0, 5.0):
        for kappa in (1e-9, 1e-4, 0.3, 1.3, 6.0):
            for phi in np.linspace(-math.pi, math.pi, 13):
                paper = PAPER_TO_OURS @ pose(s, kappa, phi)[:3, 3]
                worst = max(worst, float(np.linalg.norm(tip3d(s, kappa, phi) - paper)))
    return {"cases": 4 * 5 * 13, "max_error_m": worst}


def reduction(contact: str = "ends") -> dict:
    """The planar fidelity cases on both optimisers (see the module docstring)."""
    rows = []
    for case in contact_cases() + wall_cases():
        has_wall = any(not isinstance(o, Obstacle) for o in case.obstacles)
        t0 = time.perf_counter()
        planar, _ = quasi_static_shape(
            ShapeQuery(case.length, case.kappa, case.obstacles), contact=contact
        )
        t_planar = time.perf_counter() - t0
        for walls in ("rod", "box") if has_wall else ("rod",):
            t0 = time.perf_counter()
            obstacles = tuple(_to_3d(o, walls) for o in case.obstacles)
            query = ShapeQuery3D(case.length, case.kappa, 0.0, obstacles)
            spatial, _ = quasi_static_shape3d(query, contact=contact)
            rows.append(
                {
                    "case": case.name,
                    "walls": walls if has_wall else None,
                    "max_in_plane_m": float(
                        np.max(np.linalg.norm(spatial.points[:, :2] - planar.points, axis=1))
                    ),
                    "max_abs_z_m": float(np.max(np.abs(spatial.points[:, 2]))),
                    "contacts_agree": len(spatial.contacts) == len(planar.contacts),
                    "planar_s": t_planar,
                    "spatial_s": time.perf_counter() - t0,
                }
            )
    exact = [r for r in rows if r["walls"] in (None, "rod")]
    boxes = [r for r in rows if r["walls"] == "box"]
    return {
        "posts_and_rods": {
            "cases": len(exact),
            "max_in_plane_m": max(r["max_in_plane_m"] for r in exact),
            "max_abs_z_m": max(r["max_abs_z_m"] for r in exact),
            "contacts_agree": all(r["contacts_agree"] for r in exact),
        },
        "walls_as_boxes": {
            "cases": len(boxes),
            "within_0.1mm": sum(r["max_in_plane_m"] < 1e-4 for r in boxes),
            "differing": sorted({r["case"] for r in boxes if r["max_in_plane_m"] >= 1e-4}),
        },
        "median_s_per_case": {
            "planar": float(np.median([r["planar_s"] for r in rows])),
            "spatial": float(np.median([r["spatial_s"] for r in rows])),
        },
        "rows": rows,
    }


CONTACT_CASES = [(c.name, c.length, c.kappa, c.phi, c.obstacles) for c in REFERENCE_CASES]
"""The 3D cases (``validation.fidelity3d.REFERENCE_CASES``, which the MuJoCo sweep shares)."""


def contacts() -> list[dict]:
    """The 3D contact cases (see the module docstring)."""
    out = []
    for name, length, kappa, phi, obstacles in CONTACT_CASES:
        t0 = time.perf_counter()
        res, path = quasi_static_shape3d(ShapeQuery3D(length, kappa, phi, obstacles))
        seconds = time.perf_counter() - t0
        model = InteractionModel3D(length, res.kvecs.shape[0], obstacles)
        out.append(
            {
                "case": name,
                "success": res.success,
                "contacts": [[c["obstacle"], c["segment"]] for c in res.contacts],
                "kkt_residual": model.kkt_residual(res.kvecs, res.k_target),
                "worst_constraint_m": float(model.constraint_values(res.kvecs).min()),
                "tip_moved_m": float(np.linalg.norm(res.tip - tip3d(length, kappa, phi))),
                "iterations": sum(p.iterations for p in path),
                "seconds": seconds,
            }
        )
    return out


def main() -> None:
    """Run the measurements and print the JSON (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--skip-reduction", action="store_true", help="leave out the reduction")
    p.add_argument(
        "--contact", choices=("ends", "chords"), default="ends", help="the reduction's form"
    )
    args = p.parse_args()
    doc = {"closed_form": closed_form(), "contacts": contacts()}
    if not args.skip_reduction:
        doc["reduction"] = {"contact": args.contact, **reduction(args.contact)}
    print(json.dumps(doc, indent=1))


if __name__ == "__main__":
    main()
