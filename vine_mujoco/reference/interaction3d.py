"""The spatial interaction model (Eq. 3-4) solved with SLSQP, and its quasi-static protocol.

:class:`InteractionModel3D` minimises the energy of an
:class:`~vine_mujoco.reference.problem3d.InteractionProblem3D` subject to its contact
constraints with scipy's SLSQP (analytic gradients), from a warm start, exactly as the
planar :class:`~vine_mujoco.reference.interaction.InteractionModel` does (the same
scaling, tolerances, free-arc shortcut and retry). :func:`quasi_static_shape3d` is the
paper's protocol: a straight vine of fixed length whose target curvature vector is ramped
from 0 to ``kappa (cos phi, sin phi)`` at fixed ``phi``, each solve warm-started from the
previous equilibrium. :meth:`InteractionModel3D.kkt_residual` measures how far a shape is
from a stationary point. Lengths in m, curvatures in 1/m, energies in J.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import nnls

from vine_mujoco.config import check_finite, check_int_at_least, check_positive
from vine_mujoco.config.shape3d import ShapeQuery3D
from vine_mujoco.core.contacts import contact_record
from vine_mujoco.core.geometry3d import surface_distances
from vine_mujoco.reference.interaction import ACTIVE_TOL
from vine_mujoco.reference.kinematics3d import curvature_vector
from vine_mujoco.reference.problem3d import InteractionProblem3D
from vine_mujoco.reference.slsqp import ScaledSLSQP

KKT_TOL = 1e-7
"""A feasible iterate whose KKT residual (:meth:`InteractionModel3D.kkt_residual`: the
energy gradient less its best non-negative combination of the active constraints'
gradients, over the straight vine's energy gradient) is at most this is an equilibrium:
SLSQP stops there. Its own test (the change of the objective and the step below
``ftol``) can take hundreds of iterations in the tail on 2N variables; at this residual
the shape is within about 0.1 um of SLSQP's final one."""

FEASIBLE_TOL = 1e-9
"""Most violation (m, in SLSQP's scaled units) of an iterate that may stop as stationary."""


@dataclass(frozen=True)
class InteractionResult3D:
    """The solution of one spatial interaction problem."""

    kvecs: NDArray[np.float64]
    """Curvature vectors (N, 2) of the arcs (1/m), base first (body-frame components)."""
    points: NDArray[np.float64]
    """Segment ends (N + 1, 3) in the world, base first, tip last (m)."""
    k_target: NDArray[np.float64]
    """Target curvature vector (2,) (1/m)."""
    energy: float
    """Eq. 3 at the solution (J)."""
    contacts: list[dict] = field(default_factory=list)
    """Active constraints (within 1e-6 m, times the length scale, of their bound), with the
    keys of :func:`~vine_mujoco.core.contacts.contact_record` and a 3D ``point`` (the
    nearest point of the obstacle's surface)."""
    iterations: int = 0
    """SLSQP iterations spent (0 when the free arc is feasible)."""
    success: bool = True
    """Whether the optimiser reported convergence."""

    @property
    def tip(self) -> NDArray[np.float64]:
        """The tip position (3,) in metres."""
        return self.points[-1]


class InteractionModel3D(InteractionProblem3D):
    """Solver of the spatial interaction problem; its arguments are the problem's."""

    def solve(
        self,
        k_target: Sequence[float] | NDArray,
        x0: NDArray | None = None,
        maxiter: int = 3000,
        ftol: float = 1e-10,
        free_shortcut: bool = True,
        field: NDArray | None = None,
    ) -> InteractionResult3D:
        """Minimise Eq. 3 subject to Eq. 4 for one target curvature vector.

        Args:
            k_target: Target curvature vector ``(k1, k2)`` (1/m), finite.
            x0: Warm start, curvature vectors (N, 2) or flat (2N,); default the free arc.
                A warm start clear of contact (every constraint above 1e-6 m) with the
                free arc feasible returns the free arc without iterating.
            maxiter: SLSQP iteration limit, >= 1.
            ftol: SLSQP tolerance on the normalised objective, > 0.
            free_shortcut: Whether to take that shortcut.
            field: Optional targets per arc (N, 2) (1/m) in place of ``k_target`` in Eq.
                3's first sum (the proximal steps of ``AnalyticVine3D``'s settle flow);
                ``k_target`` still scales the stationarity test and is the result's
                target. No free-arc shortcut with a field.

        Raises:
            ValueError: For a target that is not two finite numbers, a warm start of
                another size, a field that is not (N, 2) finite numbers, or a bad
                ``maxiter`` or ``ftol``.
        """
        kt = np.asarray(k_target, dtype=float).ravel()
        if kt.size != 2:
            raise ValueError(f"k_target must be (k1, k2), got {k_target!r}")
        kt = np.array([check_finite(f"k_target[{i}]", float(v)) for i, v in enumerate(kt)])
        check_int_at_least("maxiter", maxiter, 1)
        check_positive("ftol", ftol)
        if field is not None:
            field = np.asarray(field, dtype=float)
            if field.shape != (self.n, 2) or not np.all(np.isfinite(field)):
                raise ValueError(f"field must be ({self.n}, 2) finite numbers, got {field!r}")
            free_shortcut = False
        aim = kt if field is None else field  # Eq. 3's target, uniform or per arc
        sc = self.vine.length_scale
        free = np.tile(kt, self.n)
        if x0 is not None:
            x0 = np.asarray(x0, dtype=float).ravel()
            if x0.size != 2 * self.n:
                raise ValueError(f"x0 must hold {2 * self.n} numbers, got {x0.size}")
        warm_free = (
            x0 is None
            or not self.obstacles
            or bool(np.all(self.constraint_values(x0) > ACTIVE_TOL * sc))
        )
        if free_shortcut and warm_free and self.free_feasible(kt):
            return self._result(free, kt, iterations=0, success=True)
        start = free if x0 is None else x0
        objective = self.scaled_objective(aim)

        solver = ScaledSLSQP(objective, self.constraints_and_jacobian, sc, maxiter, ftol)
        cons_pair = solver.pair

        def stationary(u: NDArray) -> bool:
            """Whether the iterate ``u`` is feasible and a KKT point to :data:`KKT_TOL`."""
            vals, jac = cons_pair(u)
            if vals.size and vals.min() < -FEASIBLE_TOL:
                return False
            x = u / sc
            grad = self.energy_gradient(x, aim)
            active = vals < ACTIVE_TOL
            if np.any(active):
                lam, _ = nnls(jac[active].T * sc * sc, grad)
                grad = grad - (jac[active].T * sc * sc) @ lam
            return float(np.linalg.norm(grad)) <= KKT_TOL * pull

        pull = float(np.linalg.norm(self.energy_gradient(np.zeros(2 * self.n), kt))) or 1.0
        stopped: list[bool] = []

        def callback(u: NDArray) -> None:
            if self.obstacles and stationary(u):
                stopped.append(True)
                raise StopIteration

        def slsqp(x: NDArray) -> object:
            stopped.clear()
            res = solver.run(x, bool(self.obstacles), callback)
            res.stationary = bool(stopped)
            return res

        res = slsqp(start)
        success, iterations = self._succeeded(res), int(res.nit)
        if not success:  # once more from where it stopped, with a fresh quasi-Newton matrix
            again = slsqp(res.x)
            iterations += int(again.nit)
            if self._succeeded(again):
                res, success = again, True
        return self._result(res.x, kt, iterations=iterations, success=success)

    def _succeeded(self, res: object) -> bool:
        """Converged, stationary (the callback's test), or status 8 at a feasible point."""
        if res.success or res.stationary:
            return True
        tol = 1e-6 * self.vine.length_scale
        return res.status == 8 and bool(np.all(self.constraint_values(res.x) >= -tol))

    def kkt_residual(self, x: NDArray, k_target: NDArray, active_tol: float = 1e-6) -> float:
        """How far ``x`` is from a KKT point of Eq. 3-4 (dimensionless, >= 0).

        ``|grad E - J_A^T lam|`` with ``lam >= 0`` the non-negative least-squares
        multipliers of the constraints within ``active_tol`` (m) of their bound, over
        the size of the actuation's pull, ``|grad E|`` at the straight vine (``2 |k_t|
        sqrt(sum g1_i^2)``; 1 where ``k_t = 0``): 0 at a stationary point, whether in
        contact or free, and about 1 at the straight vine.
        """
        x = np.asarray(x, dtype=float).ravel()
        kt = np.asarray(k_target, dtype=float)
        grad = self.energy_gradient(x, kt)
        scale = float(np.linalg.norm(self.energy_gradient(np.zeros_like(x), kt))) or 1.0
        if not self.obstacles:
            return float(np.linalg.norm(grad)) / scale
        vals, jac = self.constraints_and_jacobian(x)
        active = vals < active_tol
        if not np.any(active):
            return float(np.linalg.norm(grad)) / scale
        lam, _ = nnls(jac[active].T, grad)
        return float(np.linalg.norm(grad - jac[active].T @ lam)) / scale

    def _result(
        self, x: NDArray, kt: NDArray, iterations: int, success: bool
    ) -> InteractionResult3D:
        points = self.points(x)
        contacts = []
        if self.obstacles:
            active = ACTIVE_TOL * self.vine.length_scale
            q, _ = self.elements(points)
            vals = self.constraint_values(x).reshape(len(self.obstacles), -1)
            for o, i in zip(*np.nonzero(vals < active), strict=True):
                dist, normal = surface_distances(q[o, i][None], (self.obstacles[o],))
                dist, normal = dist[0, 0], normal[0, 0]
                surface = q[o, i] - dist * normal
                gap = dist - self.vine.robot_radius
                rec = contact_record(int(self.element_segment[i]), int(o), gap, surface[:2])
                rec["point"] = [float(v) for v in surface]
                contacts.append(rec)
        return InteractionResult3D(
            kvecs=np.asarray(x, dtype=float).reshape(-1, 2).copy(),
            points=points,
            k_target=kt.copy(),
            energy=self.energy(x, kt),
            contacts=contacts,
            iterations=iterations,
            success=success,
        )


def quasi_static_shape3d(
    query: ShapeQuery3D, contact: str = "ends"
) -> tuple[InteractionResult3D, list[InteractionResult3D]]:
    """The paper's quasi-static protocol on the spatial reference model.

    A straight vine of ``query.length`` has its target curvature vector ramped from 0 to
    ``query.kappa (cos phi, sin phi)`` in ``query.ramp_steps`` equal increments, at fixed
    length; each equilibrium is warm-started from the previous one (``query.n_segments``
    equal arcs; ``contact`` ``"ends"``, the paper's form, or ``"chords"``).

    Returns:
        ``(final, path)``: the final equilibrium and every intermediate one.

    Raises:
        ValueError: If ``query`` is not a :class:`~vine_mujoco.config.shape3d.ShapeQuery3D`,
            or an obstacle meets the straight starting vine (naming the first).
    """
    if not isinstance(query, ShapeQuery3D):
        raise ValueError(f"query must be a ShapeQuery3D, got {query!r}")
    model = InteractionModel3D(
        query.length,
        query.n_segments,
        query.obstacles,
        query.vine,
        base=query.base,
        contact=contact,
    )
    kt = curvature_vector(query.kappa, query.phi)
    straight = np.zeros(2 * model.n)
    if model.obstacles:
        vals = model.constraint_values(straight).reshape(len(model.obstacles), -1)
        hit = np.nonzero(np.any(vals < 0.0, axis=1))[0]
        if hit.size:
            kind = type(model.obstacles[hit[0]]).__name__.lower()
            raise ValueError(
                f"obstacles[{hit[0]}]: the straight starting vine of the quasi-static protocol "
                f"(length {query.length} m) meets this {kind}; move it off the vine's "
                "initial line"
            )
    x, path = straight, []
    for k in range(1, query.ramp_steps + 1):
        res = model.solve(kt * (k / query.ramp_steps), x0=x)
        path.append(res)
        x = res.kvecs.ravel()
    return path[-1], path


__all__ = ["InteractionModel3D", "InteractionResult3D", "quasi_static_shape3d"]
