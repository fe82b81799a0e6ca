"""Constant-curvature kinematics in space (paper Eq. 1-2 in full), regular at zero curvature.

Frame: the vine's base at the origin heading +x; its two bending directions at the base
are +y and +z. The paper's pose (:func:`vine_mujoco.reference.kinematics.pose`) is in a
frame whose heading is +z and where ``phi = 0`` bends toward -x; the package's frame is
that one turned by the proper rotation ``P``::

    (x, y, z)_ours = (z, -x, -y)_paper,   P = [[0, 0, 1], [-1, 0, 0], [0, -1, 0]]

so the paper's ``(kappa, phi)`` keep their values: ``phi = 0`` bends toward +y (the planar
package) and ``phi = pi/2`` toward +z, and the free tip is::

    (sin(kappa s) / kappa, cos(phi) (1 - cos(kappa s)) / kappa, sin(phi) (1 - cos(kappa s)) / kappa)

Representation: the *curvature vector* ``k = (k1, k2) = kappa (cos phi, sin phi)``
(1/m); ``kappa = |k|`` and ``phi = atan2(k2, k1)``. ``k1`` bends toward the body's first
normal ``n1`` (+y at the base), ``k2`` toward its second ``n2`` (+z at the base); a
signed planar curvature ``kappa`` is ``k = (kappa, 0)``. The body frame ``(t, n1, n2)``
is a Bishop (parallel-transport, twist-free) frame: ``t' = k1 n1 + k2 n2``, ``n1' = -k1
t``, ``n2' = -k2 t``, i.e. the angular velocity in body coordinates is ``w = (0, -k2,
k1)``, without torsion. With ``k`` constant the arc is the circle of Eq. 2 in the plane
of ``t`` and ``k1 n1 + k2 n2``.

Every function depends on ``k`` through ``k`` itself and ``|k|^2`` only (series near 0), so
it is smooth and exact at and near ``k = 0``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

PAPER_TO_OURS = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
"""``P``: a point of the paper's frame (Eq. 1-2) in the package's, ``x_ours = P x_paper``."""

_SERIES_T2 = 0.1
"""Below this ``t^2 = (kappa s)^2`` the arc coefficients use their Taylor series in ``t^2``
(:data:`_SERIES_TERMS` terms: truncation below 1e-20 relative); above it the closed forms
lose at most about 1e-14 relative to cancellation."""
_SERIES_TERMS = 9


@njit(cache=True)
def coefficients(t2: float) -> tuple[float, float, float, float, float]:
    """``(a, b, c, da, db)`` at ``t^2``: :func:`arc_coefficients` and their slopes (compiled).

    Below :data:`_SERIES_T2` the series ``sum_n (-u)^n / (2n + o)!`` (o = 1, 2, 3) and
    their derivatives in ``u = t^2``; above, the closed forms.
    """
    if t2 >= _SERIES_T2:
        t = math.sqrt(t2)
        sn, cs = math.sin(t), math.cos(t)
        return (
            sn / t,
            (1.0 - cs) / t2,
            (t - sn) / (t2 * t),
            (t * cs - sn) / (2.0 * t2 * t),
            (t * sn - 2.0 * (1.0 - cs)) / (2.0 * t2 * t2),
        )
    out = np.zeros(5)
    for o in range(1, 4):
        fact = 1.0
        for m in range(1, o + 1):
            fact *= m  # o!
        power = 1.0  # (-u)^n
        for n in range(_SERIES_TERMS):
            if n:
                fact *= (2 * n + o - 1) * (2 * n + o)
                if o < 3:  # the slope: n (-1)^n u^(n-1) / (2n + o)!
                    out[2 + o] -= n * power / fact
                power *= -t2
            out[o - 1] += power / fact
    return out[0], out[1], out[2], out[3], out[4]


@njit(cache=True)
def _coefficient_table(t2: NDArray, out: NDArray) -> None:
    flat = t2.ravel()
    for i in range(flat.size):
        a, b, c, da, db = coefficients(flat[i])
        out[0, i], out[1, i], out[2, i], out[3, i], out[4, i] = a, b, c, da, db


def _table(t2: ArrayLike) -> NDArray:
    u = np.asarray(t2, dtype=float)
    out = np.empty((5, u.size))
    _coefficient_table(np.ascontiguousarray(u), out)
    return out.reshape((5, *u.shape))


def curvature_vector(kappa: ArrayLike, phi: ArrayLike) -> NDArray[np.float64]:
    """The curvature vector ``kappa (cos phi, sin phi)`` (1/m), shape ``(..., 2)``.

    ``kappa`` may be negative (the planar package's signed curvature at ``phi = 0``).
    """
    kappa, phi = np.asarray(kappa, dtype=float), np.asarray(phi, dtype=float)
    return np.stack([kappa * np.cos(phi), kappa * np.sin(phi)], axis=-1)


def kappa_phi(k: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The paper's ``(kappa, phi)`` of curvature vectors ``k`` (..., 2).

    ``kappa = |k| >= 0`` and ``phi = atan2(k2, k1)`` in ``(-pi, pi]`` (0 at ``k = 0``, where
    any phi is the same straight vine); ``(-kappa, 0)`` gives ``(kappa, pi)``.
    """
    k = np.asarray(k, dtype=float)
    phi = np.arctan2(k[..., 1], k[..., 0])
    return np.hypot(k[..., 0], k[..., 1]), np.where(phi == -np.pi, np.pi, phi)


def arc_coefficients(t2: ArrayLike) -> tuple[NDArray, NDArray, NDArray]:
    """``a = sin t / t``, ``b = (1 - cos t) / t^2``, ``c = (t - sin t) / t^3`` at ``t^2``.

    The rotation of an arc is ``I + a [th] + b [th]^2`` and ``∫_0^1 exp(u [th]) du = I +
    b [th] + c [th]^2`` for the rotation vector ``th`` of norm ``t`` (Rodrigues).
    """
    table = _table(t2)
    return table[0], table[1], table[2]


def arc_coefficient_slopes(t2: ArrayLike) -> tuple[NDArray, NDArray]:
    """``da / d(t^2)`` and ``db / d(t^2)`` of :func:`arc_coefficients`, regular at 0."""
    table = _table(t2)
    return table[3], table[4]


def hat(w: ArrayLike) -> NDArray[np.float64]:
    """The cross-product matrices ``[w]`` (..., 3, 3) of vectors ``w`` (..., 3)."""
    w = np.asarray(w, dtype=float)
    z = np.zeros(w.shape[:-1])
    return np.stack(
        [
            np.stack([z, -w[..., 2], w[..., 1]], -1),
            np.stack([w[..., 2], z, -w[..., 0]], -1),
            np.stack([-w[..., 1], w[..., 0], z], -1),
        ],
        -2,
    )


def body_rate(k: ArrayLike) -> NDArray[np.float64]:
    """The body-frame angular rate ``w = (0, -k2, k1)`` (rad/m) of curvature vectors ``k``."""
    k = np.asarray(k, dtype=float)
    return np.stack([np.zeros(k.shape[:-1]), -k[..., 1], k[..., 0]], axis=-1)


def arc_points(s: ArrayLike, k: ArrayLike) -> NDArray[np.float64]:
    """Points (..., 3) at arc lengths ``s`` of the arc of constant curvature vector ``k``.

    ``(s a, s^2 b k1, s^2 b k2)`` with :func:`arc_coefficients` at ``t^2 = |k|^2 s^2``:
    the free tip of Eq. 2 in the package's frame (module docstring), exact at ``k = 0``.

    Args:
        s: Arc lengths (m), any shape.
        k: Curvature vector (2,) (1/m), or one per arc length (..., 2).
    """
    s = np.asarray(s, dtype=float)
    k = np.asarray(k, dtype=float)
    a, b, _ = arc_coefficients(s * s * np.sum(k * k, axis=-1))
    sb = s * s * b
    return np.stack([s * a, sb * k[..., 0], sb * k[..., 1]], axis=-1)


def arc_frame(s: ArrayLike, k: ArrayLike) -> NDArray[np.float64]:
    """The body frame (..., 3, 3) at arc length ``s``: columns ``(t, n1, n2)`` (Bishop).

    ``exp(s [w])`` with ``w`` the :func:`body_rate`: ``I + s a [w] + s^2 b [w]^2``.
    """
    s = np.asarray(s, dtype=float)
    k = np.asarray(k, dtype=float)
    a, b, _ = arc_coefficients(s * s * np.sum(k * k, axis=-1))
    w = hat(body_rate(k))
    eye = np.broadcast_to(np.eye(3), w.shape)
    return eye + (s * a)[..., None, None] * w + (s * s * b)[..., None, None] * (w @ w)


def tip3d(s: float, kappa: float, phi: float) -> NDArray[np.float64]:
    """The free tip (3,) of Eq. 2 at length ``s`` (m), curvature ``kappa`` (1/m), plane ``phi``."""
    return arc_points(s, curvature_vector(kappa, phi))


def backbone3d(s: float, kappa: float, phi: float, n: int = 50) -> NDArray[np.float64]:
    """``n + 1`` points evenly spaced in arc length along the free arc, base first (m)."""
    return arc_points(np.linspace(0.0, s, n + 1), curvature_vector(kappa, phi))


__all__ = [
    "PAPER_TO_OURS",
    "arc_coefficient_slopes",
    "arc_coefficients",
    "arc_frame",
    "arc_points",
    "backbone3d",
    "body_rate",
    "curvature_vector",
    "hat",
    "kappa_phi",
    "tip3d",
]
