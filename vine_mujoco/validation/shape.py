"""One equilibrium shape, on either backend, by the same quasi-static protocol.

Both backends start from a straight vine of length L and ramp the target curvature
0 -> K in ``ShapeQuery.ramp_steps`` equal increments at fixed length, settling after
each: MuJoCo by stepping its physics to equilibrium (:class:`vine_mujoco.physics.sim.VineSim`),
the reference by solving the paper's Eq. 3-4 warm-started from the previous solution
(:func:`vine_mujoco.reference.interaction.quasi_static_shape`). Both use the same sub-segment
count and the same constraint form. This module is where the two models meet.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import ShapeQuery, SimConfig
from vine_mujoco.config.physical import check_backend, check_contact
from vine_mujoco.physics.sim import VineSim
from vine_mujoco.reference.interaction import quasi_static_shape


@dataclass(frozen=True)
class ShapeResult:
    """An equilibrium shape from either backend."""

    backend: str
    """``"mujoco"`` or ``"analytic"`` (the reference optimiser)."""
    points: NDArray[np.float64]
    """Segment ends (N + 1, 2), base first (m)."""
    curvatures: NDArray[np.float64]
    """Per-segment curvature (1/m): the reference's arc curvatures kappa_i, MuJoCo's
    joint curvatures q_i / w_i."""
    contacts: list[dict] = field(default_factory=list)
    """Contacts (segment i touches with its end i + 1 in the ``"ends"`` form)."""
    seconds: float = 0.0
    """Wall time of the protocol's solves (s): the ramp of settles or of optimisations."""
    build_seconds: float = 0.0
    """Wall time spent building the model before the protocol (s): MuJoCo's MjSpec
    build and compile (a one-off per scene, reused across solves); ~0 for the reference."""

    @property
    def tip(self) -> NDArray[np.float64]:
        """Tip position (m)."""
        return self.points[-1]

    def to_json(self) -> dict:
        """The ``vine-mujoco shape --json`` document."""
        return {
            "backend": self.backend,
            "tip": [float(v) for v in self.tip],
            "points": [[float(x), float(y)] for x, y in self.points],
            "curvatures": [float(k) for k in self.curvatures],
            "contacts": self.contacts,
        }


def solve_shape(
    query: ShapeQuery,
    backend: str = "mujoco",
    contact: str = "ends",
    sim: SimConfig | None = None,
) -> ShapeResult:
    """Run the quasi-static protocol of ``query`` on one backend.

    Args:
        query: Length, final curvature, obstacles, segment count, parameters.
        backend: ``"mujoco"`` or ``"analytic"`` (``"reference"`` is read as it).
        contact: Constraint form on both backends: ``"ends"`` (the paper's Eq. 4) or
            ``"chords"``.
        sim: MuJoCo numerical settings.

    Raises:
        ValueError: For an unknown backend or contact form, or a start that
            intersects an obstacle.
    """
    backend = check_backend(backend)
    check_contact(contact)
    t0 = time.perf_counter()
    if backend == "analytic":
        final, _ = quasi_static_shape(query, contact=contact)
        return ShapeResult(
            "analytic", final.points, final.kappas, final.contacts, time.perf_counter() - t0
        )
    n = query.n_segments
    vine = replace(query.vine, segment_length=query.length / n, max_length=query.length)
    vine_sim = VineSim(
        vine, query.obstacles, length=query.length, kappa=0.0, sim=sim, contact=contact
    )
    t1 = time.perf_counter()
    vine_sim.ramp_target_curvature(query.kappa, query.ramp_steps)
    seconds = time.perf_counter() - t1
    return ShapeResult(
        "mujoco",
        vine_sim.points(),
        vine_sim.curvatures(),
        vine_sim.contacts(),
        seconds,
        build_seconds=t1 - t0,
    )
