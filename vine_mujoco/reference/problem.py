"""The paper's interaction problem (Eq. 3-4): strain energy and contact constraints.

The vine of length ``s`` is split into ``N`` sub-segments of length ``delta = s / N``,
each an arc of constant curvature ``kappa_i`` (so with no obstacle every segment end
lies exactly on the constant-curvature arc of :mod:`vine_mujoco.reference.kinematics`). Its
shape minimises (Eq. 3)::

    g1 * sum_i (kappa_i - kappa_t)^2 + g2 * sum_i (kappa_{i+1} - kappa_i)^2

with ``g1 = gamma1 * delta`` and ``g2 = gamma2 / delta``
(:meth:`vine_mujoco.config.VineConfig.paper_weights`), subject to (Eq. 4)
``d_io >= r_o + r_r`` for every segment end ``i`` and every obstacle ``o``.

Two layouts of the sub-segments (:data:`LAYOUTS`): ``"equal"``, the paper's N equal
arcs, and ``"laid"``, the growing vine's (:func:`vine_mujoco.config.edge_lengths`:
``N - 1`` arcs of ``VineConfig.segment_length`` from the base and a shorter tip arc, the
MuJoCo chain's segments), so that a segment keeps its place along the body as the vine
grows. With arc lengths ``e_i`` the weights are the same discretisation of the continuum
energy: ``gamma1 e_i`` on arc i and ``gamma2 / h_i`` between arcs i and i + 1, ``h_i =
(e_i + e_{i+1}) / 2`` the distance of their midpoints.

Two constraint forms are offered:

* ``"ends"`` -- the paper's: the segment ends keep the safe distance. A straight chord
  between two constrained ends can still cut up to about ``delta^2 / (8 r_o)`` into
  the safe zone (millimetres at 30 segments). Sub-segments longer than ``1.8 r_r``
  constrain evenly spaced points inside each chord too
  (:func:`~vine_mujoco.core.zones.chord_points`), so that no chord enters an
  obstacle's body (a thin wall's end); shorter ones (the default) constrain the ends
  only.
* ``"chords"`` -- the closest point of each chord between consecutive segment ends
  keeps the safe distance, as MuJoCo's capsules do. The fidelity comparison uses
  this form.

:class:`InteractionProblem` holds one problem (a length, a sub-segment count, the
obstacles) and evaluates its objective and constraints with their analytic gradients;
:class:`vine_mujoco.reference.interaction.InteractionModel` solves it. Lengths in m,
curvatures in 1/m, energies in J; invalid arguments raise ``ValueError``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import Obstacle, VineConfig, check_positive, edge_lengths
from vine_mujoco.config.physical import check_contact, check_paper_model, check_self_contact
from vine_mujoco.core.geometry import axis_points
from vine_mujoco.core.zones import SELF_SKIP, chord_points, safe_zones
from vine_mujoco.reference.arcs import segment_ends, segment_ends_jacobian

LAYOUTS = ("equal", "laid")
"""Sub-segment layouts: the paper's equal arcs, or the growing vine's laid segments."""

SELF_MARGIN = 0.2
"""Self-contact: pairs of segment ends closer than ``2 r_r`` plus this (m, about; for the
default vine, times ``VineConfig.length_scale``) at the
warm start or on the free arc are constraints of the solve from the start."""


def _closest_on_segments(a: NDArray, b: NDArray, axis: NDArray) -> tuple[NDArray, NDArray]:
    """Closest points of the chords ``a[i] -> b[i]`` and the segment ``axis`` (a wall).

    Returns the chord parameters ``t`` (m,) and the points on ``axis`` (m, 2): the
    closest pair of two segments (Ericson, *Real-Time Collision Detection*, 5.1.9).
    """
    c0, c1 = axis[:2], axis[2:]
    d1, d2 = b - a, c1 - c0
    r = a - c0
    aa = np.sum(d1 * d1, axis=1)
    ee = float(d2 @ d2)
    f = r @ d2
    cc = np.sum(d1 * r, axis=1)
    bb = d1 @ d2
    aa_safe = np.maximum(aa, 1e-300)
    denom = aa * ee - bb * bb
    s = np.where(denom > 1e-18 * np.maximum(aa * ee, 1e-300), (bb * f - cc * ee), 0.0)
    s = np.clip(s / np.where(denom > 1e-18 * np.maximum(aa * ee, 1e-300), denom, 1.0), 0.0, 1.0)
    u = (bb * s + f) / ee
    low, high = u < 0.0, u > 1.0
    s = np.where(low, np.clip(-cc / aa_safe, 0.0, 1.0), s)
    s = np.where(high, np.clip((bb - cc) / aa_safe, 0.0, 1.0), s)
    u = np.clip(u, 0.0, 1.0)
    return s, c0[None, :] + u[:, None] * d2[None, :]


def strain_energy(
    kappas: NDArray, kappa_target: float, g1: float | NDArray, g2: float | NDArray
) -> float:
    """The objective of Eq. 3 (``g1`` per arc and ``g2`` per joint where they vary)."""
    kappas = np.asarray(kappas, dtype=float)
    if np.isscalar(g1) and np.isscalar(g2):
        return float(g1 * np.sum((kappas - kappa_target) ** 2) + g2 * np.sum(np.diff(kappas) ** 2))
    return float(np.sum(g1 * (kappas - kappa_target) ** 2) + np.sum(g2 * np.diff(kappas) ** 2))


class InteractionProblem:
    """The paper's interaction problem for a fixed length and segment count.

    Args:
        length: Vine length s (m).
        n_segments: Sub-segment count N.
        obstacles: Circular obstacles (any number).
        vine: Physical parameters (gamma1, gamma2, robot radius).
        contact: ``"ends"`` (the paper's Eq. 4) or ``"chords"`` (closest point of
            each chord, as MuJoCo capsules).
        self_contact: Also keep points of the chain (the base and the segment ends)
            :data:`~vine_mujoco.core.zones.SELF_SKIP` or more apart ``2 r_r`` apart
            (the vine's own body as an obstacle; ``contact="ends"`` only). Of their
            N^2 / 2 pairs the solver sees those within :data:`SELF_MARGIN` of touching at
            the warm start or on the free arc, and any pair its answer violates is added
            and the solve repeated (up to
            :data:`~vine_mujoco.reference.interaction.SELF_ROUNDS` times).
        layout: ``"equal"`` (the paper's N equal arcs) or ``"laid"`` (the growing vine's
            segments, :func:`~vine_mujoco.config.edge_lengths`; ``n_segments`` must be
            their count); see the module docstring.

    Raises:
        ValueError: If ``length`` is not positive, ``n_segments`` not an integer >= 1 (or
            not the laid layout's count), or ``contact``, ``self_contact`` or ``layout``
            is not one of its values.
    """

    def __init__(
        self,
        length: float,
        n_segments: int,
        obstacles: Sequence[Obstacle] = (),
        vine: VineConfig | None = None,
        contact: str = "chords",
        self_contact: bool = False,
        layout: str = "equal",
    ) -> None:
        self.vine = check_paper_model(vine if vine is not None else VineConfig())
        self.self_contact = check_self_contact(self_contact, contact)
        self.length = check_positive("length", length)
        if int(n_segments) != n_segments or n_segments < 1:
            raise ValueError(f"n_segments must be an integer >= 1, got {n_segments!r}")
        check_contact(contact)
        if layout not in LAYOUTS:
            raise ValueError(f"layout must be one of {LAYOUTS}, got {layout!r}")
        self.n = int(n_segments)
        self.layout = layout
        self.obstacles = tuple(obstacles)
        self.contact = contact
        if layout == "equal":
            self.deltas: float | NDArray = self.length / self.n
            self.g1, self.g2 = self.vine.paper_weights(self.deltas)
        else:
            self.deltas = edge_lengths(self.length, self.vine.segment_length)
            if self.deltas.size != self.n:
                raise ValueError(
                    f"n_segments must be {self.deltas.size} for the laid layout of "
                    f"{self.length} m, got {n_segments}"
                )
            self.g1 = self.vine.gamma1 * self.deltas
            self.g2 = self.vine.gamma2 / (0.5 * (self.deltas[:-1] + self.deltas[1:]))
        self._axes, self._safe = safe_zones(self.obstacles, self.vine.robot_radius)
        # Constrained points inside each chord ("ends" with long sub-segments; the laid
        # layout counts them as the MuJoCo chain does, by segment_length).
        longest = self.vine.segment_length if layout == "laid" else self.length / self.n
        self.chord_points = (
            chord_points(longest, self.vine.robot_radius) if contact == "ends" else 0
        )
        k = self.chord_points
        self._fractions = (np.arange(k) + 1.0) / (k + 1.0)
        # the segment of each constrained element: the ends, then the chord points
        self.element_segment = np.concatenate([np.arange(self.n), np.repeat(np.arange(self.n), k)])
        self._centers = self._axes[:, :2]  # a circle's centre (a wall's first end)
        self._walls = np.array([not isinstance(o, Obstacle) for o in self.obstacles], dtype=bool)
        # self-contact: every pair of points (the base, 0, and the segment ends) SELF_SKIP
        # or more apart
        i, j = np.triu_indices(self.n + 1, SELF_SKIP) if self.self_contact else ([], [])
        self._all_pairs = (np.asarray(i, dtype=int), np.asarray(j, dtype=int))
        self._pairs = (self._all_pairs[0][:0], self._all_pairs[1][:0])  # those SLSQP sees

    # --- objective -------------------------------------------------------------------
    def scaled_objective(self, kappa_target: float) -> Callable[[NDArray], tuple[float, NDArray]]:
        """Eq. 3 for ``kappa_target`` divided by the base arc's ``g1``, with its gradient.

        The same minimiser as :func:`strain_energy`, better scaled for SLSQP: the arcs'
        and joints' weights relative to the base arc's (scalars when equal). The
        function maps curvatures (N,) to ``(value, gradient)``.
        """
        kt = kappa_target
        base = self.g1 if np.isscalar(self.g1) else float(self.g1[0])
        a, b = self.g1 / base, self.g2 / base

        def sq(x: NDArray, w: float | NDArray) -> float:
            return w * np.dot(x, x) if np.isscalar(w) else np.dot(w * x, x)

        def fun(k: NDArray) -> tuple[float, NDArray]:
            d = k - kt
            dk = np.diff(k)
            f = float(sq(d, a) + sq(dk, b))
            grad = 2.0 * a * d
            grad[:-1] -= 2.0 * b * dk
            grad[1:] += 2.0 * b * dk
            return f, grad

        return fun

    def energy(self, kappas: NDArray, kappa_target: float) -> float:
        """The objective of Eq. 3 at ``kappas`` (J; :func:`strain_energy` with the weights)."""
        return strain_energy(kappas, kappa_target, self.g1, self.g2)

    # --- constraint values ---------------------------------------------------------
    def _clearance(self, points: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        """Closest points to each obstacle of each constrained element, and on it.

        Returns ``(q, t, c)`` where ``q`` (n_obs, m, 2) are the closest points of the
        elements (segment ends, then the chord points; or chords; element ``e`` belongs
        to segment ``element_segment[e]``), ``t`` their chord parameters (ends: 1) and
        ``c`` the closest points of the obstacles' centre lines (a circle's centre; a
        wall's nearest point).
        """
        n_obs = len(self.obstacles)
        m = self.element_segment.size
        c = np.broadcast_to(self._centers[:, None, :], (n_obs, m, 2)).copy()
        if self.contact == "ends":
            ends = points[1:]
            if self.chord_points:  # the chord points after the ends (element_segment)
                ends = np.vstack([ends, self._chord_points(points)])
            q = np.broadcast_to(ends, (n_obs,) + ends.shape)
            t = np.ones(q.shape[:2])
            if self._walls.any():
                c[self._walls] = np.swapaxes(axis_points(ends, self._axes[self._walls]), 0, 1)
            return q, t, c
        a, b = points[:-1], points[1:]
        ab = b - a
        denom = np.maximum(np.sum(ab * ab, axis=1), 1e-300)
        t = np.sum((self._centers[:, None, :] - a[None]) * ab[None], axis=2) / denom[None]
        t = np.clip(t, 0.0, 1.0)
        for k in np.nonzero(self._walls)[0]:
            t[k], c[k] = _closest_on_segments(a, b, self._axes[k])
        q = a[None] + t[..., None] * ab[None]
        return q, t, c

    def _chord_points(self, points: NDArray) -> NDArray:
        """The points inside each chord, chord by chord (``(n * chord_points, 2)``)."""
        a, ab = points[:-1], np.diff(points, axis=0)
        inner = a[:, None, :] + self._fractions[None, :, None] * ab[:, None, :]
        return inner.reshape(-1, 2)

    def constraint_values(self, kappas: NDArray) -> NDArray:
        """Scaled constraint values ``(|q - c|^2 - rho^2) / (2 rho)`` (>= 0 feasible), metres.

        With self-contact, every pair's ``(|p_i - p_j|^2 - (2 r_r)^2) / (4 r_r)`` follows.
        """
        points, _ = segment_ends(kappas, self.deltas)
        vals = self._values(points).ravel()
        if self.self_contact:
            vals = np.concatenate([vals, self._pair_values(points, self._all_pairs)])
        return vals

    def _pair_values(self, points: NDArray, pairs: tuple[NDArray, NDArray]) -> NDArray:
        d = points[pairs[0]] - points[pairs[1]]
        rho = 2.0 * self.vine.robot_radius
        return (np.sum(d * d, axis=1) - rho * rho) / (2.0 * rho)

    def _near_pairs(self, kappas: NDArray) -> tuple[NDArray, NDArray]:
        """The pairs within :data:`SELF_MARGIN` of touching for the curvatures ``kappas``."""
        points, _ = segment_ends(kappas, self.deltas)
        near = self._pair_values(points, self._all_pairs) < SELF_MARGIN * self.vine.length_scale
        return self._all_pairs[0][near], self._all_pairs[1][near]

    def _add_pairs(self, more: tuple[NDArray, NDArray]) -> bool:
        """Add pairs to those SLSQP sees; whether any was new."""
        n1 = self.n + 1
        old = set((self._pairs[0] * n1 + self._pairs[1]).tolist())
        new = sorted(old | set((more[0] * n1 + more[1]).tolist()))
        if len(new) == len(old):
            return False
        codes = np.array(new, dtype=int)
        self._pairs = (codes // n1, codes % n1)
        return True

    def _values(self, points: NDArray) -> NDArray:
        q, _, c = self._clearance(points)
        diff = q - c
        return (np.sum(diff * diff, axis=2) - self._safe[:, None] ** 2) / (2 * self._safe[:, None])

    def _values_and_jacobian(self, kappas: NDArray) -> tuple[NDArray, NDArray]:
        points, jp = segment_ends_jacobian(kappas, self.deltas)
        q, t, c = self._clearance(points)
        diff = q - c  # the obstacle's closest point is optimal: d/dq only (envelope)
        vals = (np.sum(diff * diff, axis=2) - self._safe[:, None] ** 2) / (2 * self._safe[:, None])
        grad_dir = diff / self._safe[:, None, None]  # d val / d q
        if self.contact == "ends":
            dq = jp[1:]  # (n, 2, N)
            if self.chord_points:  # a chord point a + f (b - a): (1 - f) J_a + f J_b
                f = self._fractions[None, :, None, None]
                inner = (1.0 - f) * jp[:-1, None] + f * jp[1:, None]
                dq = np.concatenate([dq, inner.reshape(-1, *jp.shape[1:])])
            jac = np.einsum("omk,mkn->omn", grad_dir, dq)
        else:
            # Envelope theorem: the clamped chord parameter is optimal, so
            # d|q-c|^2/da = 2(1-t)(q-c), d|q-c|^2/db = 2t(q-c).
            ja = np.einsum("omk,mkn->omn", grad_dir * (1.0 - t)[..., None], jp[:-1])
            jb = np.einsum("omk,mkn->omn", grad_dir * t[..., None], jp[1:])
            jac = ja + jb
        vals, jac = vals.ravel(), jac.reshape(-1, self.n)
        if self.self_contact and self._pairs[0].size:
            i, j = self._pairs
            d = points[i] - points[j]
            rho = 2.0 * self.vine.robot_radius
            pair_vals = (np.sum(d * d, axis=1) - rho * rho) / (2.0 * rho)
            pair_jac = np.einsum("pk,pkn->pn", d / rho, jp[i] - jp[j])
            vals = np.concatenate([vals, pair_vals])
            jac = np.vstack([jac, pair_jac])
        return vals, jac

    def free_feasible(self, kappa_target: float) -> bool:
        """Whether the unconstrained minimiser (all kappa_i = kappa_t) is feasible."""
        if not self.obstacles and not self.self_contact:
            return True
        return bool(np.all(self.constraint_values(np.full(self.n, kappa_target)) >= 0.0))
