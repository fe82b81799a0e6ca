"""Planar geometry of safe zones: distances between points, segments and centre lines.

A *safe zone* is a capsule given by a centre line ``(x1, y1, x2, y2)`` and a safe radius
(``axes`` (K, 4) and ``reach`` (K,), :func:`vine_mujoco.core.zones.safe_zones`). A circle's
centre line is its centre twice (a zone of zero length); a wall's is its centre line.
Distances are to the centre line, less the safe radius where a function says so. All
lengths in metres. The ``@njit`` kernels are compiled once (numba's cache) and called
from the compiled settle and the growth rule; the array functions wrap them.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray


def as_axes(zones: NDArray[np.float64]) -> NDArray[np.float64]:
    """Safe zones' centre lines (K, 4) from ``zones``.

    (K, 4) centre lines as they are; (K, 2) circle centres, each twice.
    """
    z = np.asarray(zones, dtype=float)
    if z.ndim == 2 and z.shape[1] == 2:
        return np.hstack([z, z])
    if z.ndim != 2 or z.shape[1] != 4:
        raise ValueError(f"safe zones must be (K, 4) centre lines or (K, 2) centres, got {z.shape}")
    return z


@njit(cache=True)
def foot_parameter(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    """Where on the segment (ax, ay) -> (bx, by) the point (px, py) has its foot, in [0, 1].

    0 for a segment of zero length (a circle's centre line).
    """
    dx, dy = bx - ax, by - ay
    dd = dx * dx + dy * dy
    if dd == 0.0:
        return 0.0
    return min(max(((px - ax) * dx + (py - ay) * dy) / dd, 0.0), 1.0)


@njit(cache=True)
def point_segment(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    """Distance of the point (px, py) to the segment (ax, ay) -> (bx, by) (compiled)."""
    t = foot_parameter(px, py, ax, ay, bx, by)
    return math.hypot(px - ax - t * (bx - ax), py - ay - t * (by - ay))


@njit(cache=True)
def point_distances(points: NDArray, axes: NDArray, out: NDArray) -> None:
    """``out[i, k]``: distance of ``points[i]`` to the centre line ``axes[k]`` (compiled)."""
    for k in range(axes.shape[0]):
        for i in range(points.shape[0]):
            out[i, k] = point_segment(
                points[i, 0], points[i, 1], axes[k, 0], axes[k, 1], axes[k, 2], axes[k, 3]
            )


@njit(cache=True)
def _feet(points: NDArray, axes: NDArray, out: NDArray) -> None:
    """``out[i, k]``: the point of the centre line ``axes[k]`` nearest ``points[i]``."""
    for k in range(axes.shape[0]):
        ax, ay, bx, by = axes[k, 0], axes[k, 1], axes[k, 2], axes[k, 3]
        for i in range(points.shape[0]):
            t = foot_parameter(points[i, 0], points[i, 1], ax, ay, bx, by)
            out[i, k, 0] = ax + t * (bx - ax)
            out[i, k, 1] = ay + t * (by - ay)


def axis_points(points: NDArray[np.float64], axes: NDArray[np.float64]) -> NDArray[np.float64]:
    """Closest points of the zones' centre lines ``axes`` (K, 4) to ``points`` (M, 2).

    Returns (M, K, 2); a circle's is its centre exactly.
    """
    out = np.empty((points.shape[0], axes.shape[0], 2))
    _feet(np.asarray(points, dtype=float), np.asarray(axes, dtype=float), out)
    return out


def axis_distance(points: NDArray[np.float64], axes: NDArray[np.float64]) -> NDArray[np.float64]:
    """Distance (M, K) of ``points`` (M, 2) to the zones' centre lines ``axes`` (K, 4)."""
    out = np.empty((points.shape[0], axes.shape[0]))
    point_distances(np.asarray(points, dtype=float), np.asarray(axes, dtype=float), out)
    return out


@njit(cache=True)
def segment_segment(
    x0: float, y0: float, x1: float, y1: float, ax: float, ay: float, bx: float, by: float
) -> float:
    """Least distance between the segments (x0, y0) -> (x1, y1) and (ax, ay) -> (bx, by).

    Zero where they cross; else the least of the four end-to-segment distances
    (compiled; the settle's tunnelling check uses it too).
    """
    ux, uy = x1 - x0, y1 - y0
    vx, vy = bx - ax, by - ay
    o1 = ux * (ay - y0) - uy * (ax - x0)
    o2 = ux * (by - y0) - uy * (bx - x0)
    o3 = vx * (y0 - ay) - vy * (x0 - ax)
    o4 = vx * (y1 - ay) - vy * (x1 - ax)
    if o1 * o2 < 0.0 and o3 * o4 < 0.0:
        return 0.0
    d = min(point_segment(x0, y0, ax, ay, bx, by), point_segment(x1, y1, ax, ay, bx, by))
    d = min(d, point_segment(ax, ay, x0, y0, x1, y1))
    return min(d, point_segment(bx, by, x0, y0, x1, y1))


@njit(cache=True)
def _segment_distances(a: NDArray, b: NDArray, axis: NDArray, out: NDArray) -> None:
    for i in range(a.shape[0]):
        out[i] = segment_segment(
            a[i, 0], a[i, 1], b[i, 0], b[i, 1], axis[0], axis[1], axis[2], axis[3]
        )


def segment_distance(
    a: NDArray[np.float64], b: NDArray[np.float64], axis: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Least distance between each segment ``a[i] -> b[i]`` (M, 2) and the centre line ``axis``.

    Zero where they cross; else the least of the four end-to-segment distances
    (:func:`segment_segment`).
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    out = np.empty(a.shape[0])
    _segment_distances(a, b, np.asarray(axis, dtype=float), out)
    return out


def is_round(axis: NDArray[np.float64]) -> bool:
    """Whether a zone is a circle (its centre line of zero length)."""
    return bool(axis[0] == axis[2] and axis[1] == axis[3])


@njit(cache=True)
def block_box(points: NDArray, lo: int, hi: int) -> tuple[float, float, float, float]:
    """Bounding box ``(x0, x1, y0, y1)`` of ``points[lo:hi]`` (compiled)."""
    x0, x1, y0, y1 = points[lo, 0], points[lo, 0], points[lo, 1], points[lo, 1]
    for i in range(lo, hi):
        x0, x1 = min(x0, points[i, 0]), max(x1, points[i, 0])
        y0, y1 = min(y0, points[i, 1]), max(y1, points[i, 1])
    return x0, x1, y0, y1


@njit(cache=True)
def _box_offsets(box: tuple[float, float, float, float], axes: NDArray, k: int) -> tuple:
    """The x and y gaps (>= 0) between a :func:`block_box` and centre line ``axes[k]``'s box."""
    x0, x1, y0, y1 = box
    gx = max(0.0, min(axes[k, 0], axes[k, 2]) - x1, x0 - max(axes[k, 0], axes[k, 2]))
    gy = max(0.0, min(axes[k, 1], axes[k, 3]) - y1, y0 - max(axes[k, 1], axes[k, 3]))
    return gx, gy


@njit(cache=True)
def box_gap(box: tuple[float, float, float, float], axes: NDArray, k: int) -> float:
    """Distance between a :func:`block_box` and the bounding box of centre line ``axes[k]``.

    No point of the box lies nearer the centre line (the bound the block tests use).
    """
    gx, gy = _box_offsets(box, axes, k)
    return math.hypot(gx, gy)


@njit(cache=True)
def box_beyond(box: tuple[float, float, float, float], axes: NDArray, k: int, gap: float) -> bool:
    """Whether :func:`box_gap` of ``box`` and zone ``k`` certainly exceeds ``gap`` (>= 0).

    By squared distances, with a relative margin of 1e-12 for the rounding of both: true
    only where ``box_gap(box, axes, k) > gap`` (no hypot: the near tests' common case).
    """
    gx, gy = _box_offsets(box, axes, k)
    limit = gap * (1.0 + 1e-12)
    return gx * gx + gy * gy > limit * limit


@njit(cache=True)
def nearest_gap(x: float, y: float, axes: NDArray, reach: NDArray) -> float:
    """The least distance from ``(x, y)`` to a safe zone's surface (m; ``inf``: none)."""
    best = math.inf
    for k in range(axes.shape[0]):
        d = point_segment(x, y, axes[k, 0], axes[k, 1], axes[k, 2], axes[k, 3]) - reach[k]
        best = min(best, d)
    return best


@njit(cache=True)
def nearest_foot(x: float, y: float, axes: NDArray, reach: NDArray) -> tuple[float, float]:
    """The centre-line point of the zone whose surface lies nearest ``(x, y)``.

    The first such zone on ties; a circle's is its centre exactly. ``axes`` must not be
    empty.
    """
    best, kb = math.inf, 0
    for k in range(axes.shape[0]):
        d = point_segment(x, y, axes[k, 0], axes[k, 1], axes[k, 2], axes[k, 3]) - reach[k]
        if d < best:
            best, kb = d, k
    ax, ay, bx, by = axes[kb, 0], axes[kb, 1], axes[kb, 2], axes[kb, 3]
    t = foot_parameter(x, y, ax, ay, bx, by)
    return ax + t * (bx - ax), ay + t * (by - ay)


@njit(cache=True)
def deepest_kernel(points: NDArray, axes: NDArray, reach: NDArray) -> float:
    """:func:`deepest` (compiled).

    By blocks of 8 points: a zone farther from a block's bounding box than its depth
    could exceed the deepest found so far is skipped there (the same maximum), the pair
    of block and zone with the least such bound first.
    """
    n, m = points.shape[0], axes.shape[0]
    if n == 0 or m == 0:
        return -math.inf
    nb = (n + 7) // 8
    bound = np.empty((nb, m))  # the most any point of block b can lie inside zone k
    best, bb, bk = -math.inf, 0, 0
    for b in range(nb):
        box = block_box(points, 8 * b, min(n, 8 * b + 8))
        for k in range(m):
            bound[b, k] = reach[k] - box_gap(box, axes, k)
            if bound[b, k] > best:
                best, bb, bk = bound[b, k], b, k
    worst = -math.inf
    for j in range(nb * m + 1):
        if j == 0:
            b, k = bb, bk
        else:
            b, k = (j - 1) // m, (j - 1) % m
            if (b == bb and k == bk) or bound[b, k] < worst - 1e-12:
                continue
        for i in range(8 * b, min(n, 8 * b + 8)):
            d = point_segment(
                points[i, 0], points[i, 1], axes[k, 0], axes[k, 1], axes[k, 2], axes[k, 3]
            )
            worst = max(worst, reach[k] - d)
    return worst


def deepest(points: NDArray, axes: NDArray, reach: NDArray) -> float:
    """The deepest any of ``points`` lies inside a safe zone (m; <= 0 when none does)."""
    axes = as_axes(axes)
    if axes.shape[0] == 0 or points.shape[0] == 0:
        return -math.inf
    return float(
        deepest_kernel(np.asarray(points, dtype=float), axes, np.asarray(reach, dtype=float))
    )


def polyline_clash(points: NDArray, axes: NDArray, reach: NDArray) -> int | None:
    """The first safe zone the polyline ``points`` cuts into (its index), or None.

    Each chord's least distance to the zone's centre line is checked (to 1e-9 m): the
    test both models apply to the free arc a vine starts on.
    """
    axes = as_axes(axes)
    a, b = points[:-1], points[1:]
    ab = b - a
    denom = np.maximum(np.sum(ab * ab, axis=1), 1e-300)
    for k in range(axes.shape[0]):
        if is_round(axes[k]):
            c = axes[k, :2]
            t = np.clip(np.sum((c - a) * ab, axis=1) / denom, 0.0, 1.0)
            dist = np.hypot(*(a + t[:, None] * ab - c).T)
        else:
            dist = segment_distance(a, b, axes[k])
        if np.any(dist < reach[k] - 1e-9):
            return k
    return None
