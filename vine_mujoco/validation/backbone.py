"""A recorded backbone against a simulated one: distances, and chords through obstacles.

Plain geometry on polylines in one frame and one unit (a replay uses the trial's):

* :func:`polyline_distances`: from each point to a polyline;
* :func:`chord_crossings`: the chords of a polyline that cross a wall's centre line or
  enter a circle.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray


def _as_points(name: str, points: NDArray[np.float64], least: int) -> NDArray[np.float64]:
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) < least:
        raise ValueError(f"{name} must have shape (n, 2) with n >= {least}, got {p.shape}")
    return p


def polyline_distances(
    points: NDArray[np.float64], polyline: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The distance from each of ``points`` (n, 2) to the polyline ``polyline`` (m, 2).

    The polyline is the chords between successive points (m >= 2; a chord of length 0
    counts as its point).

    Returns:
        Shape (n,), in the points' unit.

    Raises:
        ValueError: For arrays of another shape.
    """
    p = _as_points("points", points, 1)
    q = _as_points("polyline", polyline, 2)
    a, d = q[:-1], np.diff(q, axis=0)  # chords a + u d, u in [0, 1]
    dd = np.einsum("ij,ij->i", d, d)
    rel = p[:, None, :] - a[None, :, :]  # (n, m - 1, 2)
    u = np.einsum("nmk,mk->nm", rel, d) / np.where(dd > 0.0, dd, 1.0)
    u = np.clip(u, 0.0, 1.0)
    gap = rel - u[..., None] * d[None, :, :]
    return np.sqrt(np.min(np.einsum("nmk,nmk->nm", gap, gap), axis=1))


def _cross(ax, ay, bx, by):
    return ax * by - ay * bx


def chord_crossings(
    polyline: NDArray[np.float64],
    walls: Sequence[Sequence[float]] = (),
    circles: Sequence[Sequence[float]] = (),
) -> int:
    """How many chords of ``polyline`` cross a wall's centre line or enter a circle.

    A chord crosses a wall ``(x1, y1, x2, y2)`` when the two segments intersect at a
    point interior to both (each segment's ends on strictly opposite sides of the other's
    line); it enters a circle ``(x, y, r)`` when its closest point to the centre is
    closer than ``r``. A chord that does both, or meets several, counts once.

    Args:
        polyline: Shape (m, 2), m >= 2.
        walls: Wall centre lines, in the polyline's unit.
        circles: Circles, in the polyline's unit.

    Returns:
        The number of chords, 0 to m - 1.

    Raises:
        ValueError: For a polyline of another shape.
    """
    q = _as_points("polyline", polyline, 2)
    a, b = q[:-1], q[1:]
    hit = np.zeros(len(a), dtype=bool)
    d = b - a
    for x1, y1, x2, y2 in walls:
        wx, wy = x2 - x1, y2 - y1
        # sides of the chord's ends about the wall's line, and of the wall's ends about the chord
        s1 = _cross(wx, wy, a[:, 0] - x1, a[:, 1] - y1)
        s2 = _cross(wx, wy, b[:, 0] - x1, b[:, 1] - y1)
        s3 = _cross(d[:, 0], d[:, 1], x1 - a[:, 0], y1 - a[:, 1])
        s4 = _cross(d[:, 0], d[:, 1], x2 - a[:, 0], y2 - a[:, 1])
        hit |= (s1 * s2 < 0.0) & (s3 * s4 < 0.0)
    dd = np.einsum("ij,ij->i", d, d)
    for cx, cy, r in circles:
        rel = np.array([cx, cy], dtype=np.float64) - a
        u = np.clip(np.einsum("ij,ij->i", rel, d) / np.where(dd > 0.0, dd, 1.0), 0.0, 1.0)
        gap = rel - u[:, None] * d
        hit |= np.einsum("ij,ij->i", gap, gap) < r * r
    return int(np.count_nonzero(hit))
