"""The paper's strain-energy interaction model (Eq. 3-4), solved with scipy.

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
  the obstacle (millimetres at 30 segments).
* ``"chords"`` -- the closest point of each chord between consecutive segment ends
  keeps the safe distance, as MuJoCo's capsules do. The fidelity comparison uses
  this form.

The problem is non-convex (the vine can rest on either side of an obstacle), so
its answer depends on the path. :func:`quasi_static_shape` implements the paper's
obstacle figure protocol: a straight vine of fixed length whose target curvature is
ramped from 0 to ``kappa_t``, each solve warm-started from the previous equilibrium.
It follows the local minimum that the gradually bending vine reaches first: the vine
stays on the side of the obstacle it first touched.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize
from threadpoolctl import ThreadpoolController

from vine_mujoco.config import (
    Obstacle,
    ShapeQuery,
    VineConfig,
    check_finite,
    check_positive,
    edge_lengths,
)
from vine_mujoco.config.physical import CONTACT_FORMS, check_contact, check_self_contact
from vine_mujoco.core.contacts import contact_record
from vine_mujoco.core.geometry import axis_points
from vine_mujoco.core.zones import SELF_SKIP, safe_zones
from vine_mujoco.reference.kinematics import planar_tip

_BLAS: list[ThreadpoolController] = []

LAYOUTS = ("equal", "laid")
"""Sub-segment layouts: the paper's equal arcs, or the growing vine's laid segments."""


def _one_blas_thread():
    """A context limiting the BLAS libraries numpy and scipy loaded to one thread.

    SLSQP's small dense solves gain nothing from threads, and on a busy machine a BLAS
    waiting for a second core made a solve 10x slower (0.29 s against 3.0 s per
    ``vine-mujoco fidelity`` contact solve before this limit). The controller is made
    once, after numpy and scipy loaded their BLAS; entering the limit costs about 10 us.
    """
    if not _BLAS:
        _BLAS.append(ThreadpoolController())
    return _BLAS[0].limit(limits=1, user_api="blas")


SELF_MARGIN = 0.2
"""Self-contact: pairs of segment ends closer than ``2 r_r`` plus this (m, about) at the
warm start or on the free arc are constraints of the solve from the start."""
SELF_ROUNDS = 4
"""Most solves of one self-contact problem (each adds the pairs the last one violated)."""

# Below this |u| = |kappa delta| the closed forms of the arc derivatives lose digits;
# their Taylor series (to u^4, error below u^6 / 5000) are used instead.
_SERIES_U = 1e-2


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
    """Active constraints within 1e-6 m of their bound, as
    :func:`~vine_mujoco.core.contacts.contact_record` (the keys of MuJoCo's contacts;
    ``segment`` i is the element ending at end i + 1, ``point`` on the obstacle's
    surface, ``normal_force_N`` None)."""
    iterations: int = 0
    """SLSQP iterations spent (0 when the free arc is feasible)."""
    success: bool = True
    """Whether the optimiser reported convergence."""

    @property
    def tip(self) -> NDArray[np.float64]:
        """The tip position (x, y) in metres."""
        return self.points[-1]


def segment_ends(
    kappas: NDArray[np.float64], delta: float | NDArray[np.float64]
) -> tuple[NDArray, NDArray]:
    """Segment ends and start headings of a chain of constant-curvature arcs.

    Args:
        kappas: Curvatures of the N arcs (1/m).
        delta: Arc length of each sub-segment (m), or the N arc lengths.

    Returns:
        ``(points, headings)``: points of shape (N + 1, 2) with the base at the
        origin, and the heading at the start of each arc, shape (N,).
    """
    kappas = np.asarray(kappas, dtype=float)
    u = kappas * delta
    headings = np.concatenate([[0.0], np.cumsum(u)[:-1]])
    # Local displacement of each arc: delta * (sinc(u), sin(u/2) sinc(u/2)) (Eq. 2, phi = 0).
    vx = delta * np.sinc(u / np.pi)
    vy = delta * np.sin(0.5 * u) * np.sinc(0.5 * u / np.pi)
    c, s = np.cos(headings), np.sin(headings)
    steps = np.stack([c * vx - s * vy, s * vx + c * vy], axis=1)
    points = np.vstack([np.zeros((1, 2)), np.cumsum(steps, axis=0)])
    return points, headings


def _arc_step_derivative(kappas: NDArray, delta: float | NDArray) -> NDArray:
    """d/dkappa of each arc's local displacement, shape (N, 2)."""
    u = kappas * delta
    delta = np.broadcast_to(delta, u.shape)[:, None]
    small = np.abs(u) < _SERIES_U
    us = np.where(small, 1.0, u)  # avoid 0/0 in the branch that is discarded
    dsx = np.where(
        small,
        -u / 3.0 + u**3 / 30.0,
        (us * np.cos(us) - np.sin(us)) / us**2,
    )
    dsy = np.where(
        small,
        0.5 - u**2 / 8.0 + u**4 / 144.0,
        (us * np.sin(us) - (1.0 - np.cos(us))) / us**2,
    )
    return delta**2 * np.stack([dsx, dsy], axis=1)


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


def backbone_at(
    arc_lengths: NDArray,
    kappa: float,
    kappas: NDArray | None,
    length: float,
    deltas: NDArray | None = None,
) -> NDArray:
    """Points at ``arc_lengths`` along the analytic vine (its forward kinematics).

    ``kappas`` is the optimiser's piecewise-constant curvature (N equal arcs over
    ``length``, or arcs of the lengths ``deltas``, whose ends :func:`segment_ends` gives),
    or None for the free constant-curvature arc (Eq. 2).
    """
    if kappas is None:
        return planar_tip(arc_lengths, kappa)
    n = kappas.size
    deltas = np.full(n, length / n) if deltas is None else deltas
    ends, headings = segment_ends(kappas, deltas)
    starts = np.concatenate([[0.0], np.cumsum(deltas)[:-1]])
    i = np.clip(np.searchsorted(starts, arc_lengths, side="right") - 1, 0, n - 1)
    t = arc_lengths - starts[i]
    k = kappas[i]
    local = planar_tip(t, k)
    c, s = np.cos(headings[i]), np.sin(headings[i])
    return ends[i] + np.stack(
        [c * local[:, 0] - s * local[:, 1], s * local[:, 0] + c * local[:, 1]], 1
    )


def segment_ends_jacobian(
    kappas: NDArray[np.float64], delta: float | NDArray[np.float64]
) -> tuple[NDArray, NDArray]:
    """Segment ends and their Jacobian with respect to the curvatures.

    ``dp_j / dkappa_i = R(theta_i) v'(kappa_i) + delta_i * J (p_j - p_{i+1})`` for
    ``i < j`` (J the +90 degree rotation), zero otherwise; ``delta`` one arc length or N.

    Returns:
        ``(points, jac)`` with points (N + 1, 2) and jac (N + 1, 2, N).
    """
    kappas = np.asarray(kappas, dtype=float)
    n = kappas.size
    points, headings = segment_ends(kappas, delta)
    dv = _arc_step_derivative(kappas, delta)
    c, s = np.cos(headings), np.sin(headings)
    own = np.stack([c * dv[:, 0] - s * dv[:, 1], s * dv[:, 0] + c * dv[:, 1]], axis=1)  # (N, 2)
    rel = points[:, None, :] - points[None, 1:, :]  # p_j - p_{i+1}: (N+1, N, 2)
    rot = np.broadcast_to(delta, (n,))[None, :, None] * np.stack([-rel[..., 1], rel[..., 0]], -1)
    jac = own[None, :, :] + rot
    mask = np.arange(n + 1)[:, None] > np.arange(n)[None, :]
    jac = jac * mask[..., None]
    return points, np.transpose(jac, (0, 2, 1))


def strain_energy(
    kappas: NDArray, kappa_target: float, g1: float | NDArray, g2: float | NDArray
) -> float:
    """The objective of Eq. 3 (``g1`` per arc and ``g2`` per joint where they vary)."""
    kappas = np.asarray(kappas, dtype=float)
    if np.isscalar(g1) and np.isscalar(g2):
        return float(g1 * np.sum((kappas - kappa_target) ** 2) + g2 * np.sum(np.diff(kappas) ** 2))
    return float(np.sum(g1 * (kappas - kappa_target) ** 2) + np.sum(g2 * np.diff(kappas) ** 2))


class InteractionModel:
    """Solver of the paper's interaction problem for a fixed length and segment count.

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
            N^2 / 2 pairs SLSQP sees those within :data:`SELF_MARGIN` of touching at the
            warm start or on the free arc, and any pair its answer violates is added
            and the solve repeated (up to :data:`SELF_ROUNDS` times).
        layout: ``"equal"`` (the paper's N equal arcs) or ``"laid"`` (the growing vine's
            segments, :func:`~vine_mujoco.config.edge_lengths`; ``n_segments`` must be
            their count); see the module docstring.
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
        self.vine = vine if vine is not None else VineConfig()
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
        self._centers = self._axes[:, :2]  # a circle's centre (a wall's first end)
        self._walls = np.array([not isinstance(o, Obstacle) for o in self.obstacles], dtype=bool)
        # self-contact: every pair of points (the base, 0, and the segment ends) SELF_SKIP
        # or more apart
        i, j = np.triu_indices(self.n + 1, SELF_SKIP) if self.self_contact else ([], [])
        self._all_pairs = (np.asarray(i, dtype=int), np.asarray(j, dtype=int))
        self._pairs = (self._all_pairs[0][:0], self._all_pairs[1][:0])  # those SLSQP sees

    # --- constraint values ---------------------------------------------------------
    def _clearance(self, points: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        """Closest points to each obstacle of each constrained element, and on it.

        Returns ``(q, t, c)`` where ``q`` (n_obs, m, 2) are the closest points of the
        elements (segment ends, or chords), ``t`` their chord parameters (ends: 1) and
        ``c`` the closest points of the obstacles' centre lines (a circle's centre; a
        wall's nearest point).
        """
        n_obs = len(self.obstacles)
        c = np.broadcast_to(self._centers[:, None, :], (n_obs, self.n, 2)).copy()
        if self.contact == "ends":
            q = np.broadcast_to(points[1:], (n_obs,) + points[1:].shape)
            t = np.ones(q.shape[:2])
            if self._walls.any():
                c[self._walls] = np.swapaxes(axis_points(points[1:], self._axes[self._walls]), 0, 1)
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
        near = self._pair_values(points, self._all_pairs) < SELF_MARGIN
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

    # --- solving ---------------------------------------------------------------------
    def free_feasible(self, kappa_target: float) -> bool:
        """Whether the unconstrained minimiser (all kappa_i = kappa_t) is feasible."""
        if not self.obstacles and not self.self_contact:
            return True
        return bool(np.all(self.constraint_values(np.full(self.n, kappa_target)) >= 0.0))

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
                warm start is itself free of contact and the free arc is feasible,
                the free arc is returned exactly, without iterating.
            maxiter: SLSQP iteration limit. A converging solve stops long before it; at
                500 (the limit before 0.5), 5 of 82,815 stress steps stopped short, ill
                conditioned with 40-60 sub-segments and one contact (one needed 824
                iterations, and moved by 7e-10 m past 500).
            ftol: SLSQP tolerance on the (normalised) objective.
            free_shortcut: Return the free arc when the warm start is clear and the free
                arc feasible (else always iterate from the warm start: the free arc may
                lie across an obstacle from it).

        Returns:
            The equilibrium shape.
        """
        kt = check_finite("kappa_target", kappa_target)
        free = np.full(self.n, kt)
        warm_free = (
            x0 is None
            or not (self.obstacles or self.self_contact)
            or bool(np.all(self.constraint_values(x0) > 1e-9))
        )
        if free_shortcut and warm_free and self.free_feasible(kt):
            return self._result(free, kt, iterations=0, success=True)
        x0 = free if x0 is None else np.asarray(x0, dtype=float)
        # The objective is divided by g1 (the base arc's: same minimiser, better scaled for
        # SLSQP); a and b are the arcs' and joints' weights relative to it (scalars when equal).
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

        cache: dict[str, tuple[NDArray, NDArray, NDArray]] = {}

        def cons_pair(k: NDArray) -> tuple[NDArray, NDArray]:
            hit = cache.get("last")
            if hit is None or not np.array_equal(hit[0], k):
                v, j = self._values_and_jacobian(k)
                cache["last"] = (k.copy(), v, j)
                hit = cache["last"]
            return hit[1], hit[2]

        constraints = [
            {
                "type": "ineq",
                "fun": lambda k: cons_pair(k)[0],
                "jac": lambda k: cons_pair(k)[1],
            }
        ]

        def slsqp(start: NDArray) -> object:
            """SLSQP from ``start`` on the current constraints (a fresh constraint cache)."""
            cache.clear()
            has = bool(self.obstacles) or (self.self_contact and self._pairs[0].size > 0)
            with _one_blas_thread():
                return minimize(
                    fun,
                    start,
                    jac=True,
                    method="SLSQP",
                    constraints=constraints if has else [],
                    options={"maxiter": maxiter, "ftol": ftol},
                )

        if self.self_contact:  # the pairs near touching at the start or on the free arc
            self._pairs = (self._all_pairs[0][:0], self._all_pairs[1][:0])
            self._add_pairs(self._near_pairs(x0))
            self._add_pairs(self._near_pairs(free))
        for _ in range(SELF_ROUNDS if self.self_contact else 1):
            res = slsqp(x0)
            # a pair SLSQP did not see but its answer violates: add it (and its near ones)
            if not (self.self_contact and np.any(self.constraint_values(res.x) < -1e-6)):
                break
            if not self._add_pairs(self._near_pairs(res.x)):
                break
            x0 = res.x
        # SLSQP's status 8 ("positive directional derivative in line search") is its
        # precision floor near the optimum: accepted when the result is feasible.
        success, iterations = self._succeeded(res), int(res.nit)
        if not success:
            # Stopped short (status 8 while still infeasible, or another failure): once
            # more from where it stopped, with a fresh quasi-Newton matrix. (Episode 422,
            # step 49 of the seed-11 stress run: status 8 after 38 iterations, a segment
            # end 0.06 mm inside an obstacle; the restart converges in 35, 0.1 mm away.)
            again = slsqp(res.x)
            iterations += int(again.nit)
            if self._succeeded(again):
                res, success = again, True
        return self._result(res.x, kt, iterations=iterations, success=success)

    def _succeeded(self, res: object) -> bool:
        """Whether an SLSQP result is an equilibrium (converged, or status 8 and feasible)."""
        if res.success:
            return True
        return res.status == 8 and bool(np.all(self.constraint_values(res.x) >= -1e-6))

    def _result(
        self, kappas: NDArray, kt: float, iterations: int, success: bool
    ) -> InteractionResult:
        points, _ = segment_ends(kappas, self.deltas)
        contacts = []
        if self.self_contact:
            i, j = self._all_pairs
            vals = self._pair_values(points, self._all_pairs)
            for a, b in zip(i[vals < 1e-6], j[vals < 1e-6], strict=True):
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
            for o, i in zip(*np.nonzero(vals < 1e-6), strict=False):
                ob = self.obstacles[o]
                unit = diff[o, i] / max(dist[o, i], 1e-300)
                contacts.append(
                    contact_record(
                        segment=i,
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
            energy=strain_energy(kappas, kt, self.g1, self.g2),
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
        vals = model.constraint_values(straight)[: len(query.obstacles) * model.n]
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


def free_arc_points(length: float, kappa: float, n_segments: int) -> NDArray[np.float64]:
    """Segment ends of the free (obstacle-free) vine: points on the constant-curvature arc."""
    delta = length / n_segments
    pts, _ = segment_ends(np.full(n_segments, kappa), delta)
    return pts


__all__ = [
    "CONTACT_FORMS",
    "InteractionModel",
    "InteractionResult",
    "free_arc_points",
    "quasi_static_shape",
    "segment_ends",
    "segment_ends_jacobian",
    "strain_energy",
]
