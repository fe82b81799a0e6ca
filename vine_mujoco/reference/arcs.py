"""Chains of constant-curvature arcs: their segment ends, Jacobian and backbone points.

The analytic vine's shape is ``N`` arcs of curvatures ``kappa_i`` (1/m) and lengths
``delta_i`` (m; one length for all, or one per arc) laid end to end from the base at the
origin along +x, each the planar constant-curvature arc of paper Eq. 2
(:mod:`vine_mujoco.reference.kinematics`) in the frame where the previous one ends: with
equal curvatures every segment end lies exactly on one arc. Headings are in rad from +x
toward +y; every function is exact at zero curvature.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.reference.kinematics import planar_tip

# Below this |u| = |kappa delta| the closed forms of the arc derivatives lose digits;
# their Taylor series (to u^4, error below u^6 / 5000) are used instead.
_SERIES_U = 1e-2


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


def free_arc_points(length: float, kappa: float, n_segments: int) -> NDArray[np.float64]:
    """Segment ends of the free (obstacle-free) vine: points on the constant-curvature arc."""
    delta = length / n_segments
    pts, _ = segment_ends(np.full(n_segments, kappa), delta)
    return pts
