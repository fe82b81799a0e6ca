"""Spatial chains of constant-curvature arcs: segment ends, frames and their Jacobian.

The 3D analytic vine is ``N`` arcs laid end to end, arc ``i`` of length ``delta_i`` and
constant curvature vector ``k_i = (k1_i, k2_i)`` (1/m) in its own body frame, the Bishop
frame where the previous arc ends (:mod:`vine_mujoco.reference.kinematics3d`: no twist,
no torsion). With ``R_i`` the frame at the start of arc ``i`` (``R_0`` the base's) and
``p_i`` its start::

    p_{i+1} = p_i + R_i v_i,    R_{i+1} = R_i E_i,
    v_i = delta_i (a, delta_i b k1_i, delta_i b k2_i),   E_i = exp([th_i]),  th_i = delta_i w(k_i)

(:func:`~vine_mujoco.reference.kinematics3d.arc_coefficients` ``a, b`` at ``t^2 =
|th_i|^2``). With equal curvature vectors every segment end lies on the free arc of
Eq. 2. The variables of a chain are its curvature vectors flattened, ``x = (k1_0, k2_0,
k1_1, k2_1, ...)`` (2N). Lengths in metres.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.reference.kinematics3d import (
    arc_coefficient_slopes,
    arc_coefficients,
    arc_points,
    body_rate,
    hat,
)


def _as_chain(kvecs: NDArray, deltas: float | NDArray) -> tuple[NDArray, NDArray]:
    k = np.asarray(kvecs, dtype=float).reshape(-1, 2)
    d = np.broadcast_to(np.asarray(deltas, dtype=float), (k.shape[0],)).astype(float)
    return k, d


def _base(origin: NDArray | None, rotation: NDArray | None) -> tuple[NDArray, NDArray]:
    p0 = np.zeros(3) if origin is None else np.asarray(origin, dtype=float)
    r0 = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
    return p0, r0


def chain_frames(
    kvecs: NDArray,
    deltas: float | NDArray,
    origin: NDArray | None = None,
    rotation: NDArray | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Segment ends and the body frames there.

    Args:
        kvecs: Curvature vectors (N, 2) (1/m), or the flat variables (2N,).
        deltas: One arc length or N (m).
        origin: Base position (3,), default the origin.
        rotation: Base frame (3, 3), columns ``(t, n1, n2)``; default the identity.

    Returns:
        ``(points, frames)``: points (N + 1, 3) base first; frames (N + 1, 3, 3),
        ``frames[i]`` the frame at the start of arc ``i`` (``frames[N]`` the tip's).
    """
    k, d = _as_chain(kvecs, deltas)
    p0, r0 = _base(origin, rotation)
    n = k.shape[0]
    th = d[:, None] * body_rate(k)  # (N, 3)
    a, b, _ = arc_coefficients(np.sum(th * th, axis=1))
    w = hat(th)
    rot = np.eye(3) + a[:, None, None] * w + b[:, None, None] * (w @ w)  # E_i
    local = np.stack([d * a, d * d * b * k[:, 0], d * d * b * k[:, 1]], axis=1)  # v_i
    frames = np.empty((n + 1, 3, 3))
    points = np.empty((n + 1, 3))
    frames[0], points[0] = r0, p0
    for i in range(n):
        points[i + 1] = points[i] + frames[i] @ local[i]
        frames[i + 1] = frames[i] @ rot[i]
    return points, frames


def chain_points(
    kvecs: NDArray,
    deltas: float | NDArray,
    origin: NDArray | None = None,
    rotation: NDArray | None = None,
) -> NDArray[np.float64]:
    """The segment ends (N + 1, 3) of :func:`chain_frames`."""
    return chain_frames(kvecs, deltas, origin, rotation)[0]


def chain_jacobian(
    kvecs: NDArray,
    deltas: float | NDArray,
    origin: NDArray | None = None,
    rotation: NDArray | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Segment ends and their Jacobian in the flat variables (``k1_0, k2_0, k1_1, ...``).

    For ``i < j`` and component ``c``: ``dp_j / dk_{i,c} = R_i dv_i/dk_{i,c} +
    (R_i J_l(th_i) dth_i/dk_{i,c}) x (p_j - p_{i+1})``: arc ``i``'s own step and the turn
    of everything past its end about that end, ``J_l = I + b [th] + c [th]^2`` the left
    Jacobian of the rotation (``R_i J_l = R_{i+1} J_r``); zero for ``i >= j``. Exact at
    zero curvature (series).

    Returns:
        ``(points, jac)``: points (N + 1, 3), jac (N + 1, 3, 2N).
    """
    k, d = _as_chain(kvecs, deltas)
    n = k.shape[0]
    points, frames = chain_frames(k, d, origin, rotation)
    t2 = d * d * np.sum(k * k, axis=1)
    a, b, c = arc_coefficients(t2)
    da, db = arc_coefficient_slopes(t2)
    # d v / d k_c: v = (d a, d^2 b k1, d^2 b k2) with a, b functions of t^2 = d^2 |k|^2
    dv = np.empty((n, 2, 3))
    for comp in range(2):
        dt2 = 2.0 * d * d * k[:, comp]
        dv[:, comp, 0] = d * da * dt2
        dv[:, comp, 1] = d * d * db * dt2 * k[:, 0]
        dv[:, comp, 2] = d * d * db * dt2 * k[:, 1]
        dv[:, comp, 1 + comp] += d * d * b
    # d th / d k: k1 turns about +n2 (th_z), k2 about -n1 (th_y)
    dth = np.zeros((n, 2, 3))
    dth[:, 0, 2] = d
    dth[:, 1, 1] = -d
    th = d[:, None] * body_rate(k)
    w = hat(th)
    jl = np.eye(3) + b[:, None, None] * w + c[:, None, None] * (w @ w)
    axes = np.einsum("iab,ibc,ijc->ija", frames[:-1], jl, dth)  # world axes (N, 2, 3)
    own = np.einsum("iab,ijb->ija", frames[:-1], dv)  # (N, 2, 3)
    rel = points[:, None, :] - points[None, 1:, :]  # p_j - p_{i+1}: (N+1, N, 3)
    jac = own[None, :, :, :] + np.cross(axes[None, :, :, :], rel[:, :, None, :])
    mask = np.arange(n + 1)[:, None] > np.arange(n)[None, :]
    jac = jac * mask[:, :, None, None]  # (N+1, N, 2, 3)
    return points, jac.reshape(n + 1, 2 * n, 3).transpose(0, 2, 1)


def chain_backbone(
    arc_lengths: NDArray,
    kvecs: NDArray,
    deltas: float | NDArray,
    origin: NDArray | None = None,
    rotation: NDArray | None = None,
) -> NDArray[np.float64]:
    """Points (M, 3) at ``arc_lengths`` (m, from the base) along the chain's arcs."""
    k, d = _as_chain(kvecs, deltas)
    ends, frames = chain_frames(k, d, origin, rotation)
    starts = np.concatenate([[0.0], np.cumsum(d)[:-1]])
    s = np.asarray(arc_lengths, dtype=float)
    i = np.clip(np.searchsorted(starts, s, side="right") - 1, 0, k.shape[0] - 1)
    local = arc_points(s - starts[i], k[i])
    return ends[i] + np.einsum("mab,mb->ma", frames[i], local)


__all__ = ["chain_backbone", "chain_frames", "chain_jacobian", "chain_points"]
