"""One spatial equilibrium shape, on either backend, by the quasi-static protocol.

The 3D counterpart of :mod:`vine_mujoco.validation.shape`: a straight vine of length L
has its target curvature vector ramped from 0 to ``kappa (cos phi, sin phi)`` (paper
Eq. 1-2 with its bending plane) in ``ShapeQuery3D.ramp_steps`` equal increments at fixed
length, settling after each: MuJoCo by stepping :class:`~vine_mujoco.physics.sim3d.VineSim3D`
to equilibrium, the reference by solving Eq. 3-4 over the spatial backbone
(:func:`~vine_mujoco.reference.interaction3d.quasi_static_shape3d`), with the same
sub-segment count. Positions are in the world frame (m).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import SimConfig
from vine_mujoco.config.physical import check_backend, check_contact
from vine_mujoco.config.shape3d import ShapeQuery3D
from vine_mujoco.physics.sim3d import VineSim3D
from vine_mujoco.reference.interaction3d import quasi_static_shape3d
from vine_mujoco.reference.kinematics3d import curvature_vector


@dataclass(frozen=True)
class ShapeResult3D:
    """A spatial equilibrium shape from either backend."""

    backend: str
    """``"mujoco"`` or ``"analytic"`` (the reference optimiser)."""
    robot_radius: float
    """The robot radius r_r (m)."""
    points: NDArray[np.float64]
    """Segment ends (N + 1, 3) in the world, base first (m)."""
    curvatures: NDArray[np.float64]
    """Per-segment curvature vectors (N, 2) (1/m): the reference's arc curvatures,
    MuJoCo's discrete curvatures of its backbone."""
    contacts: list[dict] = field(default_factory=list)
    """Contacts, with the planar records' keys and a 3D ``point`` (m)."""
    seconds: float = 0.0
    """Wall time of the protocol's solves (s)."""

    @property
    def tip(self) -> NDArray[np.float64]:
        """Tip position (3,) (m)."""
        return self.points[-1]

    def to_json(self) -> dict:
        """The ``vine-mujoco shape --3d --json`` document."""
        return {
            "backend": self.backend,
            "robot_radius": float(self.robot_radius),
            "tip": [float(v) for v in self.tip],
            "points": [[float(v) for v in p] for p in self.points],
            "curvatures": [[float(v) for v in k] for k in self.curvatures],
            "contacts": self.contacts,
        }


def shape_sim3d(query: ShapeQuery3D, sim: SimConfig | None = None) -> VineSim3D:
    """The straight MuJoCo vine of ``query`` (its arc count of equal segments), unsettled ramp.

    The vine is built at ``query.length`` with ``segment_length = length / n_segments`` and
    no room to grow, at the query's base among its obstacles.
    """
    n = query.n_segments
    vine = replace(query.vine, segment_length=query.length / n, max_length=query.length)
    return VineSim3D(query.obstacles, vine=vine, base=query.base, length=query.length, sim=sim)


def solve_shape3d(
    query: ShapeQuery3D,
    backend: str = "mujoco",
    contact: str = "ends",
    sim: SimConfig | None = None,
) -> ShapeResult3D:
    """Run the quasi-static protocol of ``query`` on one backend.

    Args:
        query: Length, final curvature and bending plane, obstacles, segments, base.
        backend: ``"mujoco"`` or ``"analytic"`` (``"reference"`` is read as it).
        contact: The reference's constraint form, ``"ends"`` (Eq. 4) or ``"chords"``; the
            MuJoCo vine has the ``"ends"`` form only (its chord points included).
        sim: MuJoCo numerical settings.

    Raises:
        ValueError: For an unknown backend or contact form, ``"chords"`` on MuJoCo, or a
            start that meets an obstacle.
    """
    backend = check_backend(backend)
    check_contact(contact)
    if not isinstance(query, ShapeQuery3D):
        raise ValueError(f"query must be a ShapeQuery3D, got {query!r}")
    r_r = query.vine.robot_radius
    if backend == "analytic":
        t0 = time.perf_counter()
        final, _ = quasi_static_shape3d(query, contact=contact)
        return ShapeResult3D(
            "analytic", r_r, final.points, final.kvecs, final.contacts, time.perf_counter() - t0
        )
    if contact != "ends":
        raise ValueError(
            f"contact must be 'ends' on the 3D MuJoCo vine (the chords form is the "
            f"reference's only), got {contact!r}"
        )
    vine_sim = shape_sim3d(query, sim)
    t0 = time.perf_counter()
    vine_sim.ramp_target_curvature(curvature_vector(query.kappa, query.phi), query.ramp_steps)
    seconds = time.perf_counter() - t0
    return ShapeResult3D(
        "mujoco", r_r, vine_sim.points(), vine_sim.curvatures(), vine_sim.contacts(), seconds
    )


__all__ = ["ShapeResult3D", "shape_sim3d", "solve_shape3d"]
