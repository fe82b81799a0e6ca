"""Constant-curvature kinematics of a single-section vine (paper Eq. 1-2).

Frames. The paper writes the pose ``T(s, kappa, phi)`` of Eq. 1 in a frame whose
z axis is the initial heading; with ``phi = 0`` a positive curvature bends the
tip toward -x (Eq. 2: ``x = (cos(kappa s) - 1) / kappa``, ``z = sin(kappa s) / kappa``).
This package works in the plane with the base at the origin, initial heading +x and
lateral axis y, a positive curvature bending toward +y. The mapping, written once::

    x_ours = z_paper,    y_ours = -x_paper    (phi = 0, y_paper = 0)

so the planar tip is ``(sin(kappa s) / kappa, (1 - cos(kappa s)) / kappa)`` with
heading ``kappa s`` measured from +x toward +y.

All functions are safe at ``kappa -> 0``: they are written with ``sinc`` forms that
neither divide by zero nor lose accuracy near 0 (the straight vine is the limit).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def _sinc(u: ArrayLike) -> NDArray[np.float64]:
    """Unnormalised sinc: sin(u)/u with the value 1 at u = 0."""
    return np.sinc(np.asarray(u, dtype=float) / np.pi)


def arc_sin_term(s: ArrayLike, kappa: ArrayLike) -> NDArray[np.float64]:
    """``sin(kappa s) / kappa``, exact at kappa = 0 (where it is ``s``)."""
    s = np.asarray(s, dtype=float)
    return s * _sinc(np.asarray(kappa, dtype=float) * s)


def arc_cos_term(s: ArrayLike, kappa: ArrayLike) -> NDArray[np.float64]:
    """``(1 - cos(kappa s)) / kappa``, exact at kappa = 0 (where it is 0).

    Written as ``s sin(u) sinc(u)`` with ``u = kappa s / 2`` to keep full accuracy
    near kappa = 0.
    """
    s = np.asarray(s, dtype=float)
    u = 0.5 * np.asarray(kappa, dtype=float) * s
    return s * np.sin(u) * _sinc(u)


def pose(s: float, kappa: float, phi: float = 0.0) -> NDArray[np.float64]:
    """The tip pose ``T(s, kappa, phi)`` of paper Eq. 1 as a 4x4 homogeneous matrix.

    This is the paper's 3D frame (initial heading +z, bending plane at angle phi
    about z). Use :func:`planar_tip` for the package's planar frame.

    Args:
        s: Arc length (m), >= 0.
        kappa: Curvature (1/m); 0 gives the straight vine.
        phi: Angle of the bending plane (rad).

    Returns:
        The 4x4 matrix whose upper-left 3x3 block is the tip orientation and whose
        last column holds the tip position of Eq. 2.
    """
    ks = kappa * s
    c, sn = np.cos(ks), np.sin(ks)
    cp, sp = np.cos(phi), np.sin(phi)
    one_minus_c_over_k = float(arc_cos_term(s, kappa))
    sin_over_k = float(arc_sin_term(s, kappa))
    return np.array(
        [
            [cp * cp * (c - 1.0) + 1.0, sp * cp * (c - 1.0), -cp * sn, -cp * one_minus_c_over_k],
            [sp * cp * (c - 1.0), cp * cp * (1.0 - c) + c, -sp * sn, -sp * one_minus_c_over_k],
            [cp * sn, sp * sn, c, sin_over_k],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def planar_tip(s: ArrayLike, kappa: ArrayLike) -> NDArray[np.float64]:
    """The planar tip position(s) (x, y) of a constant-curvature vine (Eq. 2, phi = 0).

    Args:
        s: Arc length(s) (m).
        kappa: Curvature(s) (1/m); broadcast against ``s``.

    Returns:
        Array of shape ``broadcast(s, kappa).shape + (2,)``.
    """
    return np.stack([arc_sin_term(s, kappa), arc_cos_term(s, kappa)], axis=-1)


def planar_heading(s: ArrayLike, kappa: ArrayLike) -> NDArray[np.float64]:
    """Tip heading (rad from +x toward +y): ``kappa s``."""
    return np.asarray(kappa, dtype=float) * np.asarray(s, dtype=float)


def planar_backbone(s: float, kappa: float, n: int = 50) -> NDArray[np.float64]:
    """``n + 1`` points evenly spaced in arc length along the backbone, base first."""
    return planar_tip(np.linspace(0.0, s, n + 1), kappa)


def planar_inverse(x: float, y: float) -> tuple[float, float]:
    """The (s, kappa) of the arc from the base, tangent to +x, through (x, y).

    The chord from the base to the goal makes the angle ``alpha = atan2(y, x)``
    with the initial tangent, the arc turns by ``2 alpha``, so
    ``kappa = 2 sin(alpha) / c = 2 y / c^2`` and ``s = c alpha / sin(alpha)``
    with ``c = |(x, y)|``.

    Args:
        x: Goal x (m).
        y: Goal y (m).

    Returns:
        ``(s, kappa)``; ``(0, 0)`` for the base itself.

    Raises:
        ValueError: If the goal is not finite, or lies on the negative x axis
            (no arc tangent to +x passes through it).
    """
    x, y = float(x), float(y)
    if not (np.isfinite(x) and np.isfinite(y)):
        raise ValueError(f"goal must be finite, got ({x!r}, {y!r})")
    c = float(np.hypot(x, y))
    if c == 0.0:
        return 0.0, 0.0
    alpha = float(np.arctan2(y, x))
    if y == 0.0 and x < 0.0:
        raise ValueError(
            f"goal ({x}, {y}) lies behind the base on the x axis: no arc tangent to +x reaches it"
        )
    s = c / float(_sinc(alpha))
    kappa = 2.0 * np.sin(alpha) / c
    return s, float(kappa)
