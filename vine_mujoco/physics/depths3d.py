"""The spatial settle's tunnelling check, compiled (numba).

:func:`new_depths` is the check of :mod:`vine_mujoco.physics.settle3d` after every substep
and in its cut-back: for each collision point, the deepest its straight path from the
substep's start to its end goes into a safe zone (paper Eq. 4: ``r_r`` from an obstacle's
surface), least over the obstacles. It takes the obstacles packed by
:func:`~vine_mujoco.core.geometry3d.pack_obstacles` and computes, point by point, the
numbers of :func:`~vine_mujoco.core.geometry3d.signed_distances` and
:func:`~vine_mujoco.core.geometry3d.path_clearances` (the closest pair of segments for a
sphere or a cylinder, a golden-section search for a box), with no array temporaries.
Lengths in m.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from vine_mujoco.core.geometry3d import BOX, GOLDEN_STEPS, signed_distances

_G = (math.sqrt(5.0) - 1.0) / 2.0
"""The golden section's ratio."""


@njit(cache=True)
def _box_local(x: float, y: float, z: float, hx: float, hy: float, hz: float) -> float:
    """Signed distance of a point in a box's own frame to its surface (m)."""
    ex, ey, ez = abs(x) - hx, abs(y) - hy, abs(z) - hz
    ox, oy, oz = max(ex, 0.0), max(ey, 0.0), max(ez, 0.0)
    return math.sqrt(ox * ox + oy * oy + oz * oz) + min(max(ex, max(ey, ez)), 0.0)


@njit(cache=True)
def _box_path(row: NDArray, p: NDArray, q: NDArray) -> float:
    """Least signed distance to the box ``row`` of the segment ``p -> q`` (world frame, m)."""
    c, s = math.cos(row[7]), math.sin(row[7])
    hx, hy, hz = row[4], row[5], row[6]
    dx0, dy0 = p[0] - row[1], p[1] - row[2]
    dx1, dy1 = q[0] - row[1], q[1] - row[2]
    ax, ay, az = c * dx0 + s * dy0, -s * dx0 + c * dy0, p[2] - row[3]
    bx, by, bz = c * dx1 + s * dy1, -s * dx1 + c * dy1, q[2] - row[3]
    dx, dy, dz = bx - ax, by - ay, bz - az
    lo, hi = 0.0, 1.0
    x1, x2 = hi - _G * (hi - lo), lo + _G * (hi - lo)
    f1 = _box_local(ax + x1 * dx, ay + x1 * dy, az + x1 * dz, hx, hy, hz)
    f2 = _box_local(ax + x2 * dx, ay + x2 * dy, az + x2 * dz, hx, hy, hz)
    for _ in range(GOLDEN_STEPS):
        if f1 <= f2:
            hi, x2, f2 = x2, x1, f1
            x1 = hi - _G * (hi - lo)
            f1 = _box_local(ax + x1 * dx, ay + x1 * dy, az + x1 * dz, hx, hy, hz)
        else:
            lo, x1, f1 = x1, x2, f2
            x2 = lo + _G * (hi - lo)
            f2 = _box_local(ax + x2 * dx, ay + x2 * dy, az + x2 * dz, hx, hy, hz)
    t = 0.5 * (lo + hi)
    best = _box_local(ax + t * dx, ay + t * dy, az + t * dz, hx, hy, hz)
    best = min(best, _box_local(ax, ay, az, hx, hy, hz))
    return min(best, _box_local(bx, by, bz, hx, hy, hz))


@njit(cache=True)
def _clip01(x: float) -> float:
    return min(max(x, 0.0), 1.0)


@njit(cache=True)
def _line_path(row: NDArray, p: NDArray, q: NDArray) -> float:
    """Least signed distance to the sphere or cylinder ``row`` of the segment ``p -> q`` (m).

    The closest pair of the path and the centre line (Ericson, *Real-Time Collision
    Detection*, 5.1.9), then the distance of the path's point to its foot on the line.
    """
    d1x, d1y, d1z = q[0] - p[0], q[1] - p[1], q[2] - p[2]
    d2x, d2y, d2z = row[4] - row[1], row[5] - row[2], row[6] - row[3]
    rx, ry, rz = p[0] - row[1], p[1] - row[2], p[2] - row[3]
    aa = d1x * d1x + d1y * d1y + d1z * d1z
    ee = d2x * d2x + d2y * d2y + d2z * d2z
    aa_safe = max(aa, 1e-300)
    cc = d1x * rx + d1y * ry + d1z * rz
    if ee == 0.0:
        t = _clip01(-cc / aa_safe)
    else:
        f = rx * d2x + ry * d2y + rz * d2z
        bb = d1x * d2x + d1y * d2y + d1z * d2z
        denom = aa * ee - bb * bb
        s = 0.0
        if denom > 1e-12 * max(aa * ee, 1e-300):  # not parallel
            s = _clip01((bb * f - cc * ee) / denom)
        u = (bb * s + f) / ee
        if u < 0.0:
            s = _clip01(-cc / aa_safe)
        elif u > 1.0:
            s = _clip01((bb - cc) / aa_safe)
        t = s
    # the path's point, then its foot on the centre line
    px, py, pz = p[0] + t * d1x - row[1], p[1] + t * d1y - row[2], p[2] + t * d1z - row[3]
    v = 0.0 if ee == 0.0 else _clip01((px * d2x + py * d2y + pz * d2z) / ee)
    qx, qy, qz = px - v * d2x, py - v * d2y, pz - v * d2z
    return math.sqrt(qx * qx + qy * qy + qz * qz) - row[7]


@njit(cache=True)
def new_depths(
    p0: NDArray, c0: NDArray, p1: NDArray, rows: NDArray, robot_radius: float
) -> NDArray:
    """Each point's new depth (M,) on its path ``p0 -> p1`` (least over obstacles; m, < 0: in).

    Args:
        p0: The collision points (M, 3) at the substep's start (m).
        c0: Their clearances (K, M) to the safe zones there (signed distance less
            ``robot_radius``; m).
        p1: The points (M, 3) at its end (m).
        rows: The obstacles, :func:`~vine_mujoco.core.geometry3d.pack_obstacles` (K, 8).
        robot_radius: r_r (m).

    For a point that starts inside a zone (``c0 < 0``, held on the surface) its end
    clearance less its start's; for one that starts clear the path's closest approach to
    the zone. A distance is 1-Lipschitz, so a straight path's closest approach is at
    least ``(c0 + c1 - |p1 - p0|) / 2``; where that bound is not negative it stands for the
    path (every threshold the settle compares with is negative) and the path is not
    measured.
    """
    end = signed_distances(p1, rows)
    out = np.empty(p0.shape[0])
    for i in range(p0.shape[0]):
        dx, dy, dz = p1[i, 0] - p0[i, 0], p1[i, 1] - p0[i, 1], p1[i, 2] - p0[i, 2]
        moved = math.sqrt(dx * dx + dy * dy + dz * dz)
        best = math.inf
        for k in range(rows.shape[0]):
            e = end[k, i] - robot_radius
            c = c0[k, i]
            if c < 0.0:
                low = e - c
            else:
                low = 0.5 * (c + e - moved)
                if low < 0.0:
                    if rows[k, 0] == BOX:
                        low = _box_path(rows[k], p0[i], p1[i]) - robot_radius
                    else:
                        low = _line_path(rows[k], p0[i], p1[i]) - robot_radius
            best = min(best, low)
        out[i] = best
    return out


__all__ = ["new_depths"]
