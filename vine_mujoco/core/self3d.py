"""Self-contact in 3D: distances between the vine's own segments, at rest and along paths.

With self-contact (``VineSim3D(..., self_contact=True)``) the spatial vine's segments are
capsules of radius ``r_r`` about their chords (segment end to segment end, the base
first), and two segments :data:`~vine_mujoco.core.zones.SELF_SKIP` or more apart along the
body keep their axes ``2 r_r`` apart (paper Eq. 4 between two pieces of the body). Nearer
segments are left out: a segment and the one two past it are one segment length apart
(less than ``2 r_r`` at the default 8 cm segments and 5 cm radius). Compiled (numba).
Lengths in m.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from vine_mujoco.core.zones import SELF_SKIP

PATH_TOL = 1e-6
"""How near the least distance along a path :func:`self_new_depth` finds it (m)."""

PATH_EVALUATIONS = 400
"""Most distance evaluations per pair along one path (then the lower bound stands)."""


@njit(cache=True)
def _clip01(x: float) -> float:
    return min(max(x, 0.0), 1.0)


@njit(cache=True)
def _norm(v: NDArray) -> float:
    return math.sqrt(v @ v)


@njit(cache=True)
def _seg_dist(  # noqa: PLR0913
    ax: float,
    ay: float,
    az: float,
    bx: float,
    by: float,
    bz: float,
    cx: float,
    cy: float,
    cz: float,
    dx: float,
    dy: float,
    dz: float,
) -> float:
    """Least distance between the segments ``a b`` and ``c d`` (coordinates, m)."""
    d1x, d1y, d1z = bx - ax, by - ay, bz - az
    d2x, d2y, d2z = dx - cx, dy - cy, dz - cz
    rx, ry, rz = ax - cx, ay - cy, az - cz
    aa = d1x * d1x + d1y * d1y + d1z * d1z
    ee = d2x * d2x + d2y * d2y + d2z * d2z
    f = d2x * rx + d2y * ry + d2z * rz
    if aa <= 1e-300 and ee <= 1e-300:
        return math.sqrt(rx * rx + ry * ry + rz * rz)
    if aa <= 1e-300:
        s, t = 0.0, _clip01(f / ee)
    else:
        c = d1x * rx + d1y * ry + d1z * rz
        if ee <= 1e-300:
            s, t = _clip01(-c / aa), 0.0
        else:
            b = d1x * d2x + d1y * d2y + d1z * d2z
            denom = aa * ee - b * b
            s = _clip01((b * f - c * ee) / denom) if denom > 1e-12 * aa * ee else 0.0
            t = (b * s + f) / ee
            if t < 0.0:
                s, t = _clip01(-c / aa), 0.0
            elif t > 1.0:
                s, t = _clip01((b - c) / aa), 1.0
    px = rx + s * d1x - t * d2x
    py = ry + s * d1y - t * d2y
    pz = rz + s * d1z - t * d2z
    return math.sqrt(px * px + py * py + pz * pz)


@njit(cache=True)
def segment_distance(a0: NDArray, a1: NDArray, b0: NDArray, b1: NDArray) -> float:
    """Least distance between the segments ``a0 a1`` and ``b0 b1`` (3D points, m).

    The closest pair of two segments (Ericson, *Real-Time Collision Detection*, 5.1.9).
    """
    return _seg_dist(
        a0[0], a0[1], a0[2], a1[0], a1[1], a1[2], b0[0], b0[1], b0[2], b1[0], b1[1], b1[2]
    )


@njit(cache=True)
def _pair(p: NDArray, i: int, j: int) -> float:
    """Distance of segments ``i`` and ``j`` of the chain ``p`` (m)."""
    return _seg_dist(
        p[i, 0],
        p[i, 1],
        p[i, 2],
        p[i + 1, 0],
        p[i + 1, 1],
        p[i + 1, 2],
        p[j, 0],
        p[j, 1],
        p[j, 2],
        p[j + 1, 0],
        p[j + 1, 1],
        p[j + 1, 2],
    )


@njit(cache=True)
def _spheres(p: NDArray) -> tuple[NDArray, NDArray]:
    """Each segment's bounding sphere: midpoints (n, 3) and half lengths (n,)."""
    n = p.shape[0] - 1
    mid = np.empty((n, 3))
    half = np.empty(n)
    for i in range(n):
        for a in range(3):
            mid[i, a] = 0.5 * (p[i, a] + p[i + 1, a])
        dx, dy, dz = p[i + 1, 0] - p[i, 0], p[i + 1, 1] - p[i, 1], p[i + 1, 2] - p[i, 2]
        half[i] = 0.5 * math.sqrt(dx * dx + dy * dy + dz * dz)
    return mid, half


@njit(cache=True)
def _gap(mid: NDArray, i: int, j: int) -> float:
    dx, dy, dz = mid[i, 0] - mid[j, 0], mid[i, 1] - mid[j, 1], mid[i, 2] - mid[j, 2]
    return math.sqrt(dx * dx + dy * dy + dz * dz)


@njit(cache=True)
def self_distances(points: NDArray, skip: int) -> tuple[float, int, int]:
    """The least distance between two segments ``skip`` or more apart, and the pair.

    ``points``: the chain (n + 1, 3), base first; segment ``i`` is ``points[i] ->
    points[i + 1]``. Returns ``(distance, i, j)`` with ``i < j``, or ``(inf, -1, -1)``
    when no pair is that far apart (m).
    """
    n = points.shape[0] - 1
    best, bi, bj = math.inf, -1, -1
    mid, half = _spheres(points)
    for i in range(n):
        for j in range(i + skip, n):
            if _gap(mid, i, j) - half[i] - half[j] >= best:
                continue
            d = _pair(points, i, j)
            if d < best:
                best, bi, bj = d, i, j
    return best, bi, bj


@njit(cache=True)
def _path_min(p0: NDArray, p1: NDArray, i: int, j: int, lipschitz: float, cutoff: float) -> float:
    """Least distance of segments ``i`` and ``j`` along the straight paths ``p0 -> p1`` (m).

    The chain's points move on straight lines from ``p0`` to ``p1`` in a parameter ``t``
    in [0, 1]; the distance is ``lipschitz``-Lipschitz in ``t`` (its endpoints' largest
    moves, summed), so an interval ``[a, b]`` cannot come below ``(f(a) + f(b) - L (b -
    a)) / 2``: branch and bound to :data:`PATH_TOL`. Values above ``cutoff`` are not
    refined (the bound is returned when it is above it).
    """
    f0 = _pair(p0, i, j)
    f1 = _pair(p1, i, j)
    best = min(f0, f1)
    stack = np.empty((64, 4))
    stack[0, 0], stack[0, 1], stack[0, 2], stack[0, 3] = 0.0, 1.0, f0, f1
    top = 1
    evaluations = 0
    low_left = math.inf
    while top > 0:
        top -= 1
        a, b, fa, fb = stack[top, 0], stack[top, 1], stack[top, 2], stack[top, 3]
        bound = 0.5 * (fa + fb - lipschitz * (b - a))
        if bound >= best - PATH_TOL or bound >= cutoff:
            continue
        if evaluations >= PATH_EVALUATIONS or top >= 62:
            low_left = min(low_left, bound)
            continue
        m = 0.5 * (a + b)
        fm = _seg_dist(
            p0[i, 0] + m * (p1[i, 0] - p0[i, 0]),
            p0[i, 1] + m * (p1[i, 1] - p0[i, 1]),
            p0[i, 2] + m * (p1[i, 2] - p0[i, 2]),
            p0[i + 1, 0] + m * (p1[i + 1, 0] - p0[i + 1, 0]),
            p0[i + 1, 1] + m * (p1[i + 1, 1] - p0[i + 1, 1]),
            p0[i + 1, 2] + m * (p1[i + 1, 2] - p0[i + 1, 2]),
            p0[j, 0] + m * (p1[j, 0] - p0[j, 0]),
            p0[j, 1] + m * (p1[j, 1] - p0[j, 1]),
            p0[j, 2] + m * (p1[j, 2] - p0[j, 2]),
            p0[j + 1, 0] + m * (p1[j + 1, 0] - p0[j + 1, 0]),
            p0[j + 1, 1] + m * (p1[j + 1, 1] - p0[j + 1, 1]),
            p0[j + 1, 2] + m * (p1[j + 1, 2] - p0[j + 1, 2]),
        )
        evaluations += 1
        best = min(best, fm)
        stack[top, 0], stack[top, 1], stack[top, 2], stack[top, 3] = a, m, fa, fm
        stack[top + 1, 0], stack[top + 1, 1] = m, b
        stack[top + 1, 2], stack[top + 1, 3] = fm, fb
        top += 2
    return min(best, max(low_left, 0.0))


@njit(cache=True)
def self_new_depth(p0: NDArray, p1: NDArray, radius: float, skip: int) -> float:
    """The deepest new self-penetration of the chain's straight move ``p0 -> p1`` (m; < 0: in).

    For every pair of segments ``skip`` or more apart: ``d - 2 r_r`` with ``d`` the least
    distance of their axes along the move (:func:`_path_min`); for a pair that starts
    closer than ``2 r_r`` (a resting contact, held), its end distance less its start's.
    Least over the pairs; ``inf`` without pairs. Pairs that cannot come within ``2 r_r``
    (their bounding spheres, grown by their moves) are skipped at a positive value.
    """
    n = p0.shape[0] - 1
    move = np.empty(n + 1)
    for k in range(n + 1):
        dx, dy, dz = p1[k, 0] - p0[k, 0], p1[k, 1] - p0[k, 1], p1[k, 2] - p0[k, 2]
        move[k] = math.sqrt(dx * dx + dy * dy + dz * dz)
    mid, half = _spheres(p0)
    reach = 2.0 * radius
    best = math.inf
    for i in range(n):
        mi = max(move[i], move[i + 1])
        hi = half[i] + mi
        for j in range(i + skip, n):
            mj = max(move[j], move[j + 1])
            far = _gap(mid, i, j) - hi - half[j] - mj - reach
            if far > 0.0:
                best = min(best, far)
                continue
            d0 = _pair(p0, i, j)
            if d0 < reach:
                best = min(best, _pair(p1, i, j) - d0)
                continue
            best = min(best, _path_min(p0, p1, i, j, mi + mj, reach) - reach)
    return best


def self_depth3d(points: NDArray, robot_radius: float, skip: int = SELF_SKIP) -> float:
    """How deep two segments ``skip`` or more apart overlap: ``2 r_r`` less their distance (m).

    ``points`` (n + 1, 3), base first; ``-inf`` when no pair is that far apart (<= 0: none).
    """
    pts = np.ascontiguousarray(points, dtype=float)
    d, _, _ = self_distances(pts, int(skip))
    return 2.0 * robot_radius - d if math.isfinite(d) else -math.inf


def self_swept_depth3d(
    p0: NDArray, p1: NDArray, robot_radius: float, skip: int = SELF_SKIP
) -> float:
    """How far the chain's straight move ``p0 -> p1`` passes segments through each other (m).

    For each pair of segments ``skip`` or more apart, ``2 r_r`` less their least distance
    along the move, beyond the deeper of its ends (a pair already in contact at an end is
    judged from there), greatest over the pairs (<= 0: no pass). The counterpart of
    :func:`~vine_mujoco.core.growth3d.swept_depth3d` for the body's own capsules; the two
    chains must have the same number of points.
    """
    a = np.ascontiguousarray(p0, dtype=float)
    b = np.ascontiguousarray(p1, dtype=float)
    if a.shape != b.shape or a.shape[0] - 1 <= skip:
        return 0.0
    return _swept(a, b, float(robot_radius), int(skip))


@njit(cache=True)
def _swept(p0: NDArray, p1: NDArray, radius: float, skip: int) -> float:
    n = p0.shape[0] - 1
    reach = 2.0 * radius
    worst = -math.inf
    for i in range(n):
        li = max(_norm(p1[i] - p0[i]), _norm(p1[i + 1] - p0[i + 1]))
        for j in range(i + skip, n):
            d0 = _pair(p0, i, j)
            d1 = _pair(p1, i, j)
            lj = max(_norm(p1[j] - p0[j]), _norm(p1[j + 1] - p0[j + 1]))
            if 0.5 * (d0 + d1 - li - lj) >= reach:
                continue
            low = _path_min(p0, p1, i, j, li + lj, reach)
            worst = max(worst, (reach - low) - max(reach - min(d0, d1), 0.0))
    return worst


__all__ = [
    "PATH_EVALUATIONS",
    "PATH_TOL",
    "segment_distance",
    "self_depth3d",
    "self_distances",
    "self_new_depth",
    "self_swept_depth3d",
]
