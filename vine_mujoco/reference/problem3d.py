"""The paper's interaction problem (Eq. 3-4) for a spatial vine: energy and constraints.

The vine of length ``s`` is ``N`` arcs of constant curvature vectors ``k_i = (k1_i,
k2_i)`` (:mod:`vine_mujoco.reference.chain3d`; body-frame components in the twist-free
Bishop frame, no torsion). Its shape minimises the discretised continuum energy of
:class:`~vine_mujoco.config.VineConfig` (Eq. 3 with vectors)::

    sum_i gamma1 e_i |k_i - k_t|^2 + sum_i gamma2 |k_{i+1} - k_i|^2 / h_i

with ``e_i`` the arc lengths, ``h_i = (e_i + e_{i+1}) / 2`` and ``k_t = kappa_t (cos phi,
sin phi)`` the target curvature vector (equal arcs: the paper's ``g1 = gamma1 delta``,
``g2 = gamma2 / delta``), subject to Eq. 4 for every constrained point ``q``: ``|q - c|
>= r_o + r_r`` from a sphere's centre or a cylinder's axis segment (``c`` the nearest
point), and a distance ``>= r_r`` from a box's surface
(:func:`~vine_mujoco.core.geometry3d.clearance_constraints`). The constrained points are
the segment ends (the paper's ``"ends"`` form) and, for arcs longer than ``1.8 r_r``,
evenly spaced points inside each chord (:func:`~vine_mujoco.core.zones.chord_points`),
as in the planar model; or, in the ``"chords"`` form, the point of each chord nearest each
obstacle (as capsules, :func:`~vine_mujoco.core.geometry3d.chord_parameters`).
Self-contact is not offered in 3D.

With ``k2 = 0`` everywhere and obstacles symmetric about the plane ``z = 0`` (vertical
posts through it, boxes centred on it) the energy, the constraints and their gradients
in ``k1`` are the planar problem's, and their gradients in ``k2`` vanish: the planar
model's solutions are solutions here. Lengths in m, curvatures in 1/m, energies in J.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import VineConfig, check_int_at_least, check_positive, edge_lengths
from vine_mujoco.config.obstacles3d import BasePose3D, SceneObstacle3D, check_obstacles3d
from vine_mujoco.config.physical import check_contact, check_paper_model
from vine_mujoco.core.geometry3d import chord_parameters, clearance_constraints
from vine_mujoco.core.zones import chord_points
from vine_mujoco.reference.chain3d import chain_jacobian, chain_points

LAYOUTS3D = ("equal", "laid")
"""Arc layouts: the paper's equal arcs, or the growing vine's laid segments (as in 2D)."""


def strain_energy3d(
    kvecs: NDArray, k_target: NDArray, g1: float | NDArray, g2: float | NDArray
) -> float:
    """Eq. 3 with curvature vectors (J): ``sum g1 |k_i - k_t|^2 + sum g2 |k_{i+1} - k_i|^2``.

    ``kvecs`` (N, 2), ``k_target`` (2,); ``g1`` one weight or N, ``g2`` one or N - 1.
    """
    k = np.asarray(kvecs, dtype=float).reshape(-1, 2)
    dev = np.sum((k - np.asarray(k_target, dtype=float)) ** 2, axis=1)
    jump = np.sum(np.diff(k, axis=0) ** 2, axis=1)
    return float(np.sum(g1 * dev) + np.sum(g2 * jump))


class InteractionProblem3D:
    """The spatial interaction problem for a fixed length and arc count.

    Args:
        length: Vine length s (m), > 0.
        n_segments: Arc count N, an integer >= 1 (the laid layout's count for ``"laid"``).
        obstacles: Spheres, cylinders and boxes in the world frame, checked by
            :func:`~vine_mujoco.config.obstacles3d.check_obstacles3d` (bounds, the base).
        vine: Physical parameters (gamma1, gamma2, robot radius; the paper's model only).
        base: Where the base stands and heads (default the origin, heading +x).
        layout: ``"equal"`` or ``"laid"`` (:data:`LAYOUTS3D`).
        contact: ``"ends"`` (the paper's Eq. 4 at the segment ends, and chord points on
            long arcs) or ``"chords"`` (the point of each chord nearest each obstacle, as
            capsules), :data:`~vine_mujoco.config.physical.CONTACT_FORMS`.

    Raises:
        ValueError: One line naming the argument and its range.
    """

    def __init__(
        self,
        length: float,
        n_segments: int,
        obstacles: Sequence[SceneObstacle3D] = (),
        vine: VineConfig | None = None,
        base: BasePose3D | None = None,
        layout: str = "equal",
        contact: str = "ends",
    ) -> None:
        self.vine = check_paper_model(vine if vine is not None else VineConfig())
        self.length = check_positive("length", length)
        n_segments = check_int_at_least("n_segments", n_segments, 1)
        if layout not in LAYOUTS3D:
            raise ValueError(f"layout must be one of {LAYOUTS3D}, got {layout!r}")
        if base is not None and not isinstance(base, BasePose3D):
            raise ValueError(f"base must be a BasePose3D, got {base!r}")
        self.base = BasePose3D() if base is None else base
        self.obstacles = check_obstacles3d(obstacles, self.vine.robot_radius, self.base)
        self.n = int(n_segments)
        self.layout = layout
        if layout == "equal":
            self.deltas = np.full(self.n, self.length / self.n)
        else:
            self.deltas = edge_lengths(self.length, self.vine.segment_length)
            if self.deltas.size != self.n:
                raise ValueError(
                    f"n_segments must be {self.deltas.size} for the laid layout of "
                    f"{self.length} m, got {n_segments}"
                )
        self.g1 = self.vine.gamma1 * self.deltas
        self.g2 = self.vine.gamma2 / (0.5 * (self.deltas[:-1] + self.deltas[1:]))
        self.origin, self.rotation = self.base.position, self.base.rotation
        self.contact = check_contact(contact)
        longest = self.vine.segment_length if layout == "laid" else self.length / self.n
        self.chord_points = (
            chord_points(longest, self.vine.robot_radius) if contact == "ends" else 0
        )
        k = self.chord_points
        self._fractions = (np.arange(k) + 1.0) / (k + 1.0)
        self.element_segment = np.concatenate([np.arange(self.n), np.repeat(np.arange(self.n), k)])
        """The arc of each constrained element: the ends (arc i ends at point i + 1), then
        the chord points, chord by chord (``"ends"``); chord i (``"chords"``)."""

    # --- kinematics -------------------------------------------------------------------
    def points(self, x: NDArray) -> NDArray[np.float64]:
        """Segment ends (N + 1, 3) in the world for the flat variables ``x`` (2N,)."""
        return chain_points(x, self.deltas, self.origin, self.rotation)

    def elements(self, points: NDArray) -> tuple[NDArray[np.float64], NDArray | None]:
        """The constrained points (K, M, 3) for each obstacle, and their chord parameters.

        ``"ends"``: the segment ends past the base, then the chord points, the same for
        every obstacle (parameters None); ``"chords"``: each chord's point nearest each
        obstacle (:func:`~vine_mujoco.core.geometry3d.chord_parameters`, ``t`` (K, M)).
        """
        k = len(self.obstacles)
        if self.contact == "chords":
            a, ab = points[:-1], np.diff(points, axis=0)
            t = chord_parameters(points[:-1], points[1:], self.obstacles)
            return a[None] + t[..., None] * ab[None], t
        q = points[1:]
        if self.chord_points:
            a, ab = points[:-1], np.diff(points, axis=0)
            inner = a[:, None, :] + self._fractions[None, :, None] * ab[:, None, :]
            q = np.vstack([q, inner.reshape(-1, 3)])
        return np.broadcast_to(q, (k, *q.shape)), None

    def _clearance(self, q: NDArray) -> tuple[NDArray, NDArray]:
        """Eq. 4's values (K, M) and gradients (K, M, 3) at the obstacles' points ``q``."""
        vals = np.empty(q.shape[:2])
        grads = np.empty(q.shape)
        for k, ob in enumerate(self.obstacles):
            v, g = clearance_constraints(q[k], (ob,), self.vine.robot_radius)
            vals[k], grads[k] = v[0], g[0]
        return vals, grads

    # --- objective ----------------------------------------------------------------------
    def energy(self, x: NDArray, k_target: NDArray) -> float:
        """Eq. 3 at ``x`` (J) for the target curvature vector ``k_target`` (2,)."""
        return strain_energy3d(x, k_target, self.g1, self.g2)

    def energy_gradient(self, x: NDArray, k_target: NDArray) -> NDArray[np.float64]:
        """The gradient (2N,) of :meth:`energy` in the flat variables (J m)."""
        k = np.asarray(x, dtype=float).reshape(-1, 2)
        grad = 2.0 * self.g1[:, None] * (k - np.asarray(k_target, dtype=float))
        jump = 2.0 * self.g2[:, None] * np.diff(k, axis=0)
        grad[:-1] -= jump
        grad[1:] += jump
        return grad.ravel()

    def scaled_objective(self, k_target: NDArray) -> Callable[[NDArray], tuple[float, NDArray]]:
        """:meth:`energy` over the base arc's ``g1``, with its gradient (SLSQP's scaling)."""
        base = float(self.g1[0])

        def fun(x: NDArray) -> tuple[float, NDArray]:
            return self.energy(x, k_target) / base, self.energy_gradient(x, k_target) / base

        return fun

    # --- constraints --------------------------------------------------------------------
    def constraint_values(self, x: NDArray) -> NDArray[np.float64]:
        """Eq. 4's scaled constraints (K * M,), obstacle by obstacle, >= 0 feasible (m)."""
        if not self.obstacles:
            return np.zeros(0)
        q, _ = self.elements(self.points(x))
        return self._clearance(q)[0].ravel()

    def constraints_and_jacobian(self, x: NDArray) -> tuple[NDArray, NDArray]:
        """:meth:`constraint_values` and their Jacobian (K * M, 2N) in the flat variables.

        A point ``a + f (b - a)`` of a chord moves with ``(1 - f) J_a + f J_b``; a chord's
        nearest point keeps its parameter fixed in the derivative (envelope theorem).
        """
        points, jp = chain_jacobian(x, self.deltas, self.origin, self.rotation)
        if not self.obstacles:
            return np.zeros(0), np.zeros((0, 2 * self.n))
        q, t = self.elements(points)
        vals, grads = self._clearance(q)
        if t is not None:
            w = t[..., None, None]
            jac = np.einsum("kmd,kmdn->kmn", grads, (1.0 - w) * jp[None, :-1] + w * jp[None, 1:])
            return vals.ravel(), jac.reshape(-1, 2 * self.n)
        dq = jp[1:]
        if self.chord_points:
            f = self._fractions[None, :, None, None]
            inner = (1.0 - f) * jp[:-1, None] + f * jp[1:, None]
            dq = np.concatenate([dq, inner.reshape(-1, *jp.shape[1:])])
        jac = np.einsum("kmd,mdn->kmn", grads, dq)
        return vals.ravel(), jac.reshape(-1, 2 * self.n)

    def free_feasible(self, k_target: NDArray) -> bool:
        """Whether the unconstrained minimiser (every ``k_i = k_target``) is feasible."""
        if not self.obstacles:
            return True
        free = np.tile(np.asarray(k_target, dtype=float), self.n)
        return bool(np.all(self.constraint_values(free) >= 0.0))


__all__ = ["LAYOUTS3D", "InteractionProblem3D", "strain_energy3d"]
