"""The paper's interaction model (Eq. 3-4) solved with SLSQP, and its quasi-static protocol.

:class:`InteractionModel` minimises the strain energy of an
:class:`~vine_mujoco.reference.problem.InteractionProblem` subject to its contact
constraints with scipy's SLSQP (analytic gradients), from a warm start. The problem is
non-convex (the vine can rest on either side of an obstacle), so its answer depends on
the path. :func:`quasi_static_shape` implements the paper's obstacle figure protocol: a
straight vine of fixed length whose target curvature is ramped from 0 to ``kappa_t``,
each solve warm-started from the previous equilibrium. It follows the local minimum that
the gradually bending vine reaches first: the vine stays on the side of the obstacle it
first touched. Lengths in m, curvatures in 1/m, energies in J.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import ShapeQuery, check_finite
from vine_mujoco.core.contacts import contact_record
from vine_mujoco.reference.arcs import segment_ends
from vine_mujoco.reference.problem import InteractionProblem
from vine_mujoco.reference.slsqp import ScaledSLSQP

ACTIVE_TOL = 1e-6
"""A constraint within this (m) of its bound is active: a contact of the result, and a
warm start with one is in contact (it iterates; only a warm start clear of every
obstacle by more than this may take the free arc without iterating)."""

SELF_ROUNDS = 4
"""Most solves of one self-contact problem (each adds the pairs the last one violated)."""


@dataclass(frozen=True)
class InteractionResult:
    """The solution of one interaction problem."""

    kappas: NDArray[np.float64]
    """Sub-segment curvatures kappa_i (1/m), base first."""
    points: NDArray[np.float64]
    """Segment ends (N + 1, 2), base first, tip last (m)."""
    kappa_target: float
    """Target curvature kappa_t (1/m)."""
    energy: float
    """The objective of Eq. 3 at the solution (J)."""
    contacts: list[dict] = field(default_factory=list)
    """Active constraints within 1e-6 m (times ``VineConfig.length_scale``) of their bound, as
    :func:`~vine_mujoco.core.contacts.contact_record` (the keys of MuJoCo's contacts;
    ``segment`` i is the element ending at end i + 1 (or a point inside its chord),
    ``point`` on the obstacle's surface, ``normal_force_N`` None)."""
    iterations: int = 0
    """SLSQP iterations spent (0 when the free arc is feasible)."""
    success: bool = True
    """Whether the optimiser reported convergence."""

    @property
    def tip(self) -> NDArray[np.float64]:
        """The tip position (x, y) in metres."""
        return self.points[-1]


class InteractionModel(InteractionProblem):
    """Solver of the paper's interaction problem for a fixed length and segment count.

    Its arguments are :class:`~vine_mujoco.reference.problem.InteractionProblem`'s.
    """

    def solve(
        self,
        kappa_target: float,
        x0: NDArray | None = None,
        maxiter: int = 3000,
        ftol: float = 1e-10,
        free_shortcut: bool = True,
    ) -> InteractionResult:
        """Minimise Eq. 3 subject to Eq. 4 for one target curvature.

        Args:
            kappa_target: Target curvature kappa_t (1/m).
            x0: Warm start (the previous equilibrium); default the free arc. If the
                warm start is itself free of contact (every constraint above
                :data:`ACTIVE_TOL`) and the free arc is feasible, the free arc is
                returned exactly, without iterating.
            maxiter: SLSQP iteration limit (a converging solve stops long before it).
            ftol: SLSQP tolerance on the (normalised) objective.
            free_shortcut: Return the free arc when the warm start is clear and the free
                arc feasible (else always iterate from the warm start: the free arc may
                lie across an obstacle from it).

        Returns:
            The equilibrium shape.
        """
        kt = check_finite("kappa_target", kappa_target)
        sc = self.vine.length_scale  # lengths in units of sc m, curvatures of 1 / (sc m)
        free = np.full(self.n, kt)
        warm_free = (
            x0 is None
            or not (self.obstacles or self.self_contact)
            or bool(np.all(self.constraint_values(x0) > ACTIVE_TOL * sc))
        )
        if free_shortcut and warm_free and self.free_feasible(kt):
            return self._result(free, kt, iterations=0, success=True)
        x0 = free if x0 is None else np.asarray(x0, dtype=float)
        objective = self.scaled_objective(kt)  # Eq. 3, scaled, with its gradient

        solver = ScaledSLSQP(objective, self._values_and_jacobian, sc, maxiter, ftol)

        def slsqp(start: NDArray) -> object:
            """SLSQP from ``start`` on the current constraints (a fresh constraint cache)."""
            has = bool(self.obstacles) or (self.self_contact and self._pairs[0].size > 0)
            return solver.run(start, has)

        if self.self_contact:  # the pairs near touching at the start or on the free arc
            self._pairs = (self._all_pairs[0][:0], self._all_pairs[1][:0])
            self._add_pairs(self._near_pairs(x0))
            self._add_pairs(self._near_pairs(free))
        for _ in range(SELF_ROUNDS if self.self_contact else 1):
            res = slsqp(x0)
            # a pair SLSQP did not see but its answer violates: add it (and its near ones)
            if not (self.self_contact and np.any(self.constraint_values(res.x) < -1e-6 * sc)):
                break
            if not self._add_pairs(self._near_pairs(res.x)):
                break
            x0 = res.x
        # SLSQP's status 8 ("positive directional derivative in line search") is its
        # precision floor near the optimum: accepted when the result is feasible.
        success, iterations = self._succeeded(res), int(res.nit)
        if not success:
            # Stopped short (status 8 while still infeasible, or another failure): once
            # more from where it stopped, with a fresh quasi-Newton matrix.
            again = slsqp(res.x)
            iterations += int(again.nit)
            if self._succeeded(again):
                res, success = again, True
        return self._result(res.x, kt, iterations=iterations, success=success)

    def _succeeded(self, res: object) -> bool:
        """Whether an SLSQP result is an equilibrium (converged, or status 8 and feasible)."""
        if res.success:
            return True
        tol = 1e-6 * self.vine.length_scale
        return res.status == 8 and bool(np.all(self.constraint_values(res.x) >= -tol))

    def _result(
        self, kappas: NDArray, kt: float, iterations: int, success: bool
    ) -> InteractionResult:
        points, _ = segment_ends(kappas, self.deltas)
        active = ACTIVE_TOL * self.vine.length_scale  # within this of its bound (m), active
        contacts = []
        if self.self_contact:
            i, j = self._all_pairs
            vals = self._pair_values(points, self._all_pairs)
            for a, b in zip(i[vals < active], j[vals < active], strict=True):
                gap = float(np.hypot(*(points[a] - points[b]))) - 2.0 * self.vine.robot_radius
                mid = 0.5 * (points[a] + points[b])
                contacts.append(
                    contact_record(a - 1, None, gap, (mid[0], mid[1]), with_segment=b - 1)
                )
        if self.obstacles:
            q, _, c = self._clearance(points)
            diff = q - c
            dist = np.sqrt(np.sum(diff * diff, axis=2))
            vals = (dist**2 - self._safe[:, None] ** 2) / (2 * self._safe[:, None])
            for o, i in zip(*np.nonzero(vals < active), strict=False):
                ob = self.obstacles[o]
                unit = diff[o, i] / max(dist[o, i], 1e-300)
                contacts.append(
                    contact_record(
                        segment=int(self.element_segment[i]),
                        obstacle=o,
                        distance_m=dist[o, i] - self._safe[o],
                        point=(
                            c[o, i, 0] + ob.radius * unit[0],
                            c[o, i, 1] + ob.radius * unit[1],
                        ),
                    )
                )
        return InteractionResult(
            kappas=np.asarray(kappas, dtype=float).copy(),
            points=points,
            kappa_target=kt,
            energy=self.energy(kappas, kt),
            contacts=contacts,
            iterations=iterations,
            success=success,
        )


def quasi_static_shape(
    query: ShapeQuery, contact: str = "chords"
) -> tuple[InteractionResult, list[InteractionResult]]:
    """The paper's quasi-static protocol on the reference model.

    A straight vine of length ``query.length`` has its target curvature ramped
    0 -> ``query.kappa`` in ``query.ramp_steps`` equal increments at fixed length;
    each equilibrium is warm-started from the previous one.

    Returns:
        ``(final, path)``: the final equilibrium and every intermediate one.

    Raises:
        ValueError: If the straight starting vine intersects an obstacle.
    """
    model = InteractionModel(
        query.length, query.n_segments, query.obstacles, query.vine, contact=contact
    )
    straight = np.zeros(model.n)
    if query.obstacles:
        vals = model.constraint_values(straight)[
            : len(query.obstacles) * model.element_segment.size
        ]
        hit = np.nonzero(np.any(vals.reshape(len(query.obstacles), -1) < 0.0, axis=1))[0]
        if hit.size:
            raise ValueError(
                f"obstacles[{hit[0]}]: the straight starting vine of the quasi-static protocol "
                f"(length {query.length} m) intersects it; move the obstacle off the x axis "
                "segment [0, length]"
            )
    x = straight
    path = []
    for k in range(1, query.ramp_steps + 1):
        kt = query.kappa * k / query.ramp_steps
        res = model.solve(kt, x0=x)
        path.append(res)
        x = res.kappas
    return path[-1], path


__all__ = [
    "InteractionModel",
    "InteractionResult",
    "quasi_static_shape",
]
