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
from numba import njit
from numpy.typing import NDArray

from vine_mujoco.reference.kinematics3d import arc_points, coefficients


def _as_chain(kvecs: NDArray, deltas: float | NDArray) -> tuple[NDArray, NDArray]:
    k = np.ascontiguousarray(np.asarray(kvecs, dtype=float).reshape(-1, 2))
    d = np.ascontiguousarray(np.broadcast_to(np.asarray(deltas, dtype=float), (k.shape[0],)))
    return k, d.astype(float)


def _base(origin: NDArray | None, rotation: NDArray | None) -> tuple[NDArray, NDArray]:
    p0 = np.zeros(3) if origin is None else np.asarray(origin, dtype=float)
    r0 = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
    p0, r0 = np.ascontiguousarray(p0), np.ascontiguousarray(r0)
    return p0, r0


@njit(cache=True)
def _chain_kernel(
    k: NDArray,
    d: NDArray,
    p0: NDArray,
    r0: NDArray,
    points: NDArray,
    frames: NDArray,
    jac: NDArray,
    want_jac: bool,
) -> None:
    """The chain ``k`` (N, 2), ``d`` (N,) into ``points``, ``frames`` and ``jac`` (compiled).

    Fills ``points`` (N + 1, 3), ``frames`` (N + 1, 3, 3) and, with ``want_jac``, ``jac``
    (N + 1, 3, 2N), which must hold zeros on entry.
    """
    n = k.shape[0]
    points[0] = p0
    frames[0] = r0
    own = np.zeros((n, 2, 3))
    axes = np.zeros((n, 2, 3))
    th = np.zeros(3)
    rot = np.empty((3, 3))
    jl = np.empty((3, 3))
    for i in range(n):
        k1, k2, di = k[i, 0], k[i, 1], d[i]
        t2 = di * di * (k1 * k1 + k2 * k2)
        a, b, c, da, db = coefficients(t2)
        th[0], th[1], th[2] = 0.0, -di * k2, di * k1
        # E = I + a [th] + b (th th^T - t^2 I); J_l = I + b [th] + c (th th^T - t^2 I)
        for r in range(3):
            for q in range(3):
                outer = th[r] * th[q] - (t2 if r == q else 0.0)
                eye = 1.0 if r == q else 0.0
                rot[r, q] = eye + b * outer
                jl[r, q] = eye + c * outer
        for coef, m in ((a, rot), (b, jl)):
            m[0, 1] -= coef * th[2]
            m[0, 2] += coef * th[1]
            m[1, 0] += coef * th[2]
            m[2, 0] -= coef * th[1]
        v0, v1, v2 = di * a, di * di * b * k1, di * di * b * k2
        for r in range(3):
            f = frames[i, r]
            points[i + 1, r] = points[i, r] + f[0] * v0 + f[1] * v1 + f[2] * v2
            for q in range(3):
                frames[i + 1, r, q] = f[0] * rot[0, q] + f[1] * rot[1, q] + f[2] * rot[2, q]
        if want_jac:
            for comp in range(2):
                dt2 = 2.0 * di * di * (k1 if comp == 0 else k2)
                dv0 = di * da * dt2
                dv1 = di * di * db * dt2 * k1 + (di * di * b if comp == 0 else 0.0)
                dv2 = di * di * db * dt2 * k2 + (di * di * b if comp == 1 else 0.0)
                # d th / d k1 = (0, 0, d): about n2; d th / d k2 = (0, -d, 0): about -n1
                col = 2 if comp == 0 else 1
                sign = 1.0 if comp == 0 else -1.0
                for r in range(3):
                    f = frames[i, r]
                    own[i, comp, r] = f[0] * dv0 + f[1] * dv1 + f[2] * dv2
                    w = 0.0
                    for q in range(3):
                        w += f[q] * jl[q, col]
                    axes[i, comp, r] = sign * di * w
    if want_jac:
        for j in range(1, n + 1):
            for i in range(j):
                rx = points[j, 0] - points[i + 1, 0]
                ry = points[j, 1] - points[i + 1, 1]
                rz = points[j, 2] - points[i + 1, 2]
                for comp in range(2):
                    ax, ay, az = axes[i, comp, 0], axes[i, comp, 1], axes[i, comp, 2]
                    v = 2 * i + comp
                    jac[j, 0, v] = own[i, comp, 0] + ay * rz - az * ry
                    jac[j, 1, v] = own[i, comp, 1] + az * rx - ax * rz
                    jac[j, 2, v] = own[i, comp, 2] + ax * ry - ay * rx


def _run(
    kvecs: NDArray,
    deltas: float | NDArray,
    origin: NDArray | None,
    rotation: NDArray | None,
    want_jac: bool,
) -> tuple[NDArray, NDArray, NDArray]:
    """Points, frames and (with ``want_jac``) the Jacobian of a chain (the kernel's)."""
    k, d = _as_chain(kvecs, deltas)
    p0, r0 = _base(origin, rotation)
    n = k.shape[0]
    points = np.empty((n + 1, 3))
    frames = np.empty((n + 1, 3, 3))
    jac = np.zeros((n + 1, 3, 2 * n) if want_jac else (1, 3, 1))
    _chain_kernel(k, d, p0, r0, points, frames, jac, want_jac)
    return points, frames, jac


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
    points, frames, _ = _run(kvecs, deltas, origin, rotation, False)
    return points, frames


def chain_points(
    kvecs: NDArray,
    deltas: float | NDArray,
    origin: NDArray | None = None,
    rotation: NDArray | None = None,
) -> NDArray[np.float64]:
    """The segment ends (N + 1, 3) of :func:`chain_frames`."""
    return _run(kvecs, deltas, origin, rotation, False)[0]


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
    points, _, jac = _run(kvecs, deltas, origin, rotation, True)
    return points, jac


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
