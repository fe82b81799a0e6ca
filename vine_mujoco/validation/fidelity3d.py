"""Physics fidelity in 3D: the spatial MuJoCo vine against Eq. 1-2 and the 3D optimiser.

The studies, all with the quasi-static protocol (the target curvature vector ramped from
0 to ``kappa (cos phi, sin phi)`` in 20 steps at fixed length, equal segments of about
8 cm, as :func:`vine_mujoco.validation.shape.solve_shape` does in 2D):

* :func:`free_study3d` -- no obstacle: MuJoCo's tip against the closed form of Eq. 1-2
  over lengths, curvatures and bending planes;
* :func:`convergence_study3d` -- the same error as the segment count grows;
* :func:`contact_study3d` -- MuJoCo against the 3D optimiser
  (:func:`~vine_mujoco.reference.interaction3d.quasi_static_shape3d`, ``"ends"``) on
  :func:`contact_cases3d`: spheres beside the bending plane, vertical and slanted posts,
  turned boxes, two obstacles at once; the distance between corresponding segment ends;
* :func:`reduction_study3d` -- ``phi = 0`` among vertical posts against the planar MuJoCo
  vine on the planar contact cases;
* :func:`step_study3d` -- the wall time of a warm control step in contact.

Lengths in m, curvatures in 1/m, angles in rad; results are JSON-ready dicts.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from vine_mujoco.config import VineConfig
from vine_mujoco.config.obstacles3d import Box, Cylinder, SceneObstacle3D, Sphere
from vine_mujoco.config.outputs import write_json
from vine_mujoco.config.shape3d import ShapeQuery3D
from vine_mujoco.physics.sim import VineSim
from vine_mujoco.physics.sim3d import VineSim3D
from vine_mujoco.reference.interaction3d import (
    InteractionModel3D,
    InteractionResult3D,
    quasi_static_shape3d,
)
from vine_mujoco.reference.kinematics3d import arc_points, curvature_vector, tip3d
from vine_mujoco.validation.fidelity import contact_cases

FREE_LENGTHS3D = (1.0, 2.0, 3.0, 4.0, 5.0)
FREE_CURVATURES3D = (0.3, 0.7, 1.3, 2.0)
PLANES = (0.0, math.pi / 4, math.pi / 2, math.pi, -math.pi / 3)
CONVERGENCE_SEGMENTS3D = (10, 20, 40, 80, 120)
RAMP_STEPS = 20
JUMP = 0.2
"""A reference path whose tip moves in one ramp step more than the free arc's tip does, by
this (m), jumped (a snap-through to another equilibrium), where two solvers may land apart."""


@dataclass(frozen=True)
class ContactCase3D:
    """One 3D contact comparison: the protocol's inputs."""

    name: str
    length: float
    kappa: float
    phi: float
    obstacles: tuple[SceneObstacle3D, ...]


def mujoco_shape3d(
    length: float, kappa: float, phi: float, obstacles=(), segments: int | None = None
) -> tuple[VineSim3D, float]:
    """The protocol on the MuJoCo 3D vine of ``segments`` equal segments; its seconds."""
    n = segments if segments is not None else math.ceil(length / 0.08 - 1e-9)
    vine = replace(VineConfig(), segment_length=length / n, max_length=length)
    sim = VineSim3D(obstacles, vine=vine, length=length)
    t0 = time.perf_counter()
    infos = sim.ramp_target_curvature(curvature_vector(kappa, phi), RAMP_STEPS)
    if not all(i.converged for i in infos):
        raise RuntimeError(f"a settle did not converge (length {length}, kappa {kappa})")
    return sim, time.perf_counter() - t0


def _summary(values: list[float]) -> dict:
    if not values:
        return {"cases": 0, "median": None, "max": None}
    return {"cases": len(values), "median": float(np.median(values)), "max": float(max(values))}


def free_study3d() -> dict:
    """MuJoCo's free tip against Eq. 1-2 (m) over lengths, curvatures and planes."""
    rows = []
    for length in FREE_LENGTHS3D:
        for kappa in FREE_CURVATURES3D:
            for phi in PLANES:
                sim, _ = mujoco_shape3d(length, kappa, phi)
                err = float(np.linalg.norm(sim.tip() - tip3d(length, kappa, phi)))
                rows.append({"length": length, "kappa": kappa, "phi": phi, "tip_error_m": err})
    return {"tip_error_m": _summary([r["tip_error_m"] for r in rows]), "rows": rows}


def convergence_study3d(length: float = 3.0, kappa: float = 1.3, phi: float = 0.7) -> dict:
    """The free tip error (m) as the segment count grows."""
    rows = []
    for n in CONVERGENCE_SEGMENTS3D:
        sim, _ = mujoco_shape3d(length, kappa, phi, segments=n)
        rows.append(
            {
                "segments": n,
                "tip_error_m": float(np.linalg.norm(sim.tip() - tip3d(length, kappa, phi))),
            }
        )
    return {"length": length, "kappa": kappa, "phi": phi, "rows": rows}


def _beside(phi: float) -> np.ndarray:
    """The unit vector across the bending plane of ``phi`` (the base's n1-n2 plane)."""
    return np.array([0.0, -math.sin(phi), math.cos(phi)])


def contact_cases3d() -> list[ContactCase3D]:
    """The 3D contact sweep (38 cases): each obstacle where the final free arc would pass.

    Spheres of radius 0.3 and 0.4 centred on the free arc at 0.6 and 0.8 of its length,
    0.1 m beside its plane (a sphere centred in the plane is a saddle); vertical posts
    through the free arc's point; posts slanted across the plane; boxes turned by a yaw;
    a post and a sphere at once, a box and a sphere. Bending planes and curvatures vary
    across the cases; then the six cases of the 3D optimiser's benchmark
    (:data:`REFERENCE_CASES`).
    """
    cases = []
    for i, (length, kappa, phi) in enumerate(
        [(3.0, 1.2, math.pi / 3), (3.0, 1.0, -math.pi / 4), (4.0, 0.9, 2.0), (2.5, 1.4, 0.5)]
    ):
        k = curvature_vector(kappa, phi)
        for frac, r in ((0.6, 0.3), (0.8, 0.4)):
            c = arc_points(np.array([frac * length]), k)[0] + 0.1 * _beside(phi)
            cases.append(
                ContactCase3D(f"sphere {i} at {frac}", length, kappa, phi, (Sphere(*c, r),))
            )
        p = arc_points(np.array([0.7 * length]), k)[0]
        cases.append(
            ContactCase3D(
                f"post {i}",
                length,
                kappa,
                phi,
                (Cylinder(p[0], p[1], -3.0, p[0], p[1], 3.0, 0.25),),
            )
        )
        tilt = 0.6 * _beside(phi)
        cases.append(
            ContactCase3D(
                f"slanted post {i}",
                length,
                kappa,
                phi,
                (Cylinder(*(p - tilt), *(p + tilt + [0.0, 0.0, 0.3]), 0.25),),
            )
        )
        for yaw in (0.4, -0.7):
            q = arc_points(np.array([0.75 * length]), k)[0]
            cases.append(
                ContactCase3D(
                    f"box {i} yaw {yaw}", length, kappa, phi, (Box(*q, 0.3, 0.3, 0.2, yaw),)
                )
            )
        a = arc_points(np.array([0.55 * length]), k)[0]
        b = arc_points(np.array([0.85 * length]), k)[0] - 0.1 * _beside(phi)
        cases.append(
            ContactCase3D(
                f"post and sphere {i}",
                length,
                kappa,
                phi,
                (Cylinder(a[0], a[1], -3.0, a[0], a[1], 3.0, 0.2), Sphere(*b, 0.3)),
            )
        )
        cases.append(
            ContactCase3D(
                f"box and sphere {i}",
                length,
                kappa,
                phi,
                (Box(*a, 0.25, 0.25, 0.25, 0.3), Sphere(*b, 0.3)),
            )
        )
    return cases + REFERENCE_CASES


REFERENCE_CASES = [
    ContactCase3D(
        "sphere beside the plane",
        3.0,
        1.2,
        math.pi / 3,
        (Sphere(*(tip3d(2.0, 1.2, math.pi / 3) + [0.0, -0.1 * math.sqrt(0.75), 0.05]), 0.4),),
    ),
    ContactCase3D("slanted post", 3.0, 1.2, 0.3, (Cylinder(0.6, 2.0, -1.5, 1.6, 1.6, 1.5, 0.3),)),
    ContactCase3D("turned box", 3.0, 1.2, 1.0, (Box(1.2, 1.0, 1.4, 0.8, 0.5, 0.2, 0.4),)),
    ContactCase3D("slab above", 3.0, 1.2, math.pi / 2, (Box(1.5, 0.0, 1.3, 1.0, 1.0, 0.2),)),
    ContactCase3D(
        "post and sphere",
        4.0,
        1.0,
        0.6,
        (Cylinder(1.8, 0.9, -2.0, 1.8, 0.9, 2.0, 0.3), Sphere(1.4, 1.6, 1.6, 0.4)),
    ),
    ContactCase3D(
        "sphere and box",
        4.0,
        1.0,
        0.8,
        (Sphere(1.5, 0.9, 0.7, 0.3), Box(1.2, 1.9, 1.9, 0.6, 0.6, 0.1)),
    ),
]
"""The six spatial cases of ``benchmarks/reference3d.py`` (the 3D optimiser's own)."""


def cross_check(sim: VineSim3D, ref: InteractionResult3D, case: ContactCase3D) -> dict:
    """Whether each solver's answer is an equilibrium of the other (for a jumped case).

    MuJoCo is put on the optimiser's backbone (:meth:`VineSim3D.set_backbone`) and settled
    at the final target; the optimiser is started from MuJoCo's curvature vectors. Returns
    the largest distances (m) each moved from the answer it started on, and the energies
    (Eq. 3, J) of the optimiser's answer and of the one it reached from MuJoCo's.
    """
    mujoco_pts, state = sim.points(), sim.get_state()
    sim.set_backbone(ref.points)
    sim.settle()
    moved_mujoco = float(np.linalg.norm(sim.points() - ref.points, axis=1).max())
    sim.set_state(state)
    model = InteractionModel3D(case.length, ref.kvecs.shape[0], case.obstacles)
    other = model.solve(ref.k_target, x0=sim.curvatures().ravel())
    return {
        "mujoco_from_optimiser_m": moved_mujoco,
        "optimiser_from_mujoco_m": float(np.linalg.norm(other.points - mujoco_pts, axis=1).max()),
        "energy_optimiser_J": float(ref.energy),
        "energy_from_mujoco_J": float(other.energy),
    }


def contact_study3d(cases: list[ContactCase3D] | None = None) -> dict:
    """MuJoCo against the 3D optimiser: the largest and median end-to-end distance per case (m)."""
    rows = []
    for case in contact_cases3d() if cases is None else cases:
        query = ShapeQuery3D(
            case.length, case.kappa, case.phi, case.obstacles, ramp_steps=RAMP_STEPS
        )
        try:
            t0 = time.perf_counter()
            ref, path = quasi_static_shape3d(query)
            ref_s = time.perf_counter() - t0
        except ValueError as err:  # the straight start meets the obstacle: not a case
            rows.append({"case": case.name, "skipped": str(err)})
            continue
        sim, mj_s = mujoco_shape3d(case.length, case.kappa, case.phi, case.obstacles)
        gap = np.linalg.norm(sim.points() - ref.points, axis=1)
        tips = np.array([tip3d(case.length, 0.0, 0.0)] + [p.tip for p in path])
        free = np.array(
            [
                tip3d(case.length, case.kappa * i / RAMP_STEPS, case.phi)
                for i in range(RAMP_STEPS + 1)
            ]
        )
        step = np.linalg.norm(np.diff(tips, axis=0), axis=1)
        free_step = np.linalg.norm(np.diff(free, axis=0), axis=1)
        rows.append(
            {
                "case": case.name,
                "max_m": float(gap.max()),
                "median_m": float(np.median(gap)),
                "tip_m": float(gap[-1]),
                "penetration_m": float(sim.penetration()),
                "contacts_mujoco": sorted([c["obstacle"], c["segment"]] for c in sim.contacts()),
                "contacts_optimiser": sorted([c["obstacle"], c["segment"]] for c in ref.contacts),
                "tip_moved_m": float(
                    np.linalg.norm(ref.tip - tip3d(case.length, case.kappa, case.phi))
                ),
                "jumped": bool(np.any(step > free_step + JUMP)),
                "optimiser_s": ref_s,
                "mujoco_s": mj_s,
            }
        )
        if rows[-1]["jumped"]:
            rows[-1]["cross_check"] = cross_check(sim, ref, case)
    done = [r for r in rows if "max_m" in r]
    touched = [r for r in done if r["contacts_optimiser"]]
    steady = [r for r in touched if not r["jumped"]]
    return {
        "max_m": _summary([r["max_m"] for r in touched]),
        "max_m_without_jumps": _summary([r["max_m"] for r in steady]),
        "cases_in_contact": len(touched),
        "rows": rows,
    }


def reduction_study3d(quick: bool = False) -> dict:
    """``phi = 0`` among vertical posts against the planar MuJoCo vine (planar contact cases).

    With ``quick``, the 15 quick planar cases (each scene in one direction).
    """
    rows = []
    for case in contact_cases(quick):
        n = math.ceil(case.length / 0.08 - 1e-9)
        vine = replace(VineConfig(), segment_length=case.length / n, max_length=case.length)
        planar = VineSim(vine, case.obstacles, length=case.length)
        planar.ramp_target_curvature(case.kappa, RAMP_STEPS)
        posts = tuple(Cylinder(o.x, o.y, -2.0, o.x, o.y, 2.0, o.radius) for o in case.obstacles)
        sim, _ = mujoco_shape3d(case.length, case.kappa, 0.0, posts)
        pts = sim.points()
        rows.append(
            {
                "case": case.name,
                "in_plane_m": float(np.abs(pts[:, :2] - planar.points()).max()),
                "out_of_plane_m": float(np.abs(pts[:, 2]).max()),
            }
        )
    return {"in_plane_m": _summary([r["in_plane_m"] for r in rows]), "rows": rows}


def step_study3d(steps: int = 200) -> dict:
    """Wall time (s) of one warm control step in contact: steer by 0.002 1/m and settle.

    The vine of "post and sphere 1" (3 m, resting on both), steered back and forth along
    ``k1`` every 50 steps.
    """
    case = next(c for c in contact_cases3d() if c.name == "post and sphere 1")
    sim, _ = mujoco_shape3d(case.length, case.kappa, case.phi, case.obstacles)
    seconds = []
    for i in range(steps):
        t0 = time.perf_counter()
        sim.step(0.0, (0.002 * (-1) ** (i // 50), 0.0))
        seconds.append(time.perf_counter() - t0)
    return {
        "case": case.name,
        "steps": steps,
        "contacts": len(sim.contacts()),
        "median_s": float(np.median(seconds)),
        "mean_s": float(np.mean(seconds)),
        "p90_s": float(np.percentile(seconds, 90)),
    }


def run_fidelity3d(json_path: str | Path | None = None, quick: bool = False) -> dict:
    """All the studies; the report, also written atomically to ``json_path`` if given.

    With ``quick``, every other contact case (19 of 38) and the quick reduction; the free
    sweep and the convergence are whole. Its figure:
    :func:`vine_mujoco.validation.figure3d.plot_fidelity3d`.
    """
    cases = contact_cases3d()
    report = {
        "quick": quick,
        "free": free_study3d(),
        "convergence": convergence_study3d(),
        "contact": contact_study3d(cases[::2] if quick else cases),
        "reduction": reduction_study3d(quick),
        "step": step_study3d(),
    }
    if json_path is not None:
        write_json(json_path, report, name="--json")
    return report


__all__ = [
    "ContactCase3D",
    "contact_cases3d",
    "contact_study3d",
    "convergence_study3d",
    "free_study3d",
    "mujoco_shape3d",
    "reduction_study3d",
    "run_fidelity3d",
    "step_study3d",
]
