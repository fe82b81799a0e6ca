"""Collision points of the planar chain and the depths of their straight paths (compiled).

The kernels :func:`vine_mujoco.physics.substep.check_substep` runs between settling
substeps, compiled with numba. Lengths and coordinates are in metres, angles in radians.
A safe zone ``k`` is a centre line ``axes[k] = (x1, y1, x2, y2)`` (a circle's centre
twice, a wall's segment) and a safe radius ``reach[k] = r_o + r_r`` (paper Eq. 4); a
clearance or depth is the distance to the centre line less the safe radius (negative:
inside). The collision points come from the joint angles by the planar forward
kinematics of the chain (:func:`chain_points`: the positions MuJoCo's ``mj_kinematics``
gives, to rounding; a test checks it), so trial configurations need no MuJoCo call. No
kernel allocates or raises; the caller sizes every output.
"""

from __future__ import annotations

import math

from numba import njit
from numpy.typing import NDArray

from vine_mujoco.core.geometry import point_segment, segment_segment


@njit(cache=True)
def chain_points(q: NDArray, q0: int, edges: NDArray, inner: int, out: NDArray) -> None:
    """Collision points of the planar chain with joint angles ``q[q0 : q0 + n]``.

    Row ``i < n`` is the end of segment ``i`` (the origin of body ``segment_{i+1}``,
    or ``tip``); with ``inner`` > 0, rows ``n + i * inner + j`` are points inside segment
    ``i``'s chord at the fractions ``(j + 1) / (inner + 1)`` (one: its midpoint, as
    ``contact="chords"`` checks; more: the ``ends`` form's chord points,
    :func:`vine_mujoco.core.zones.chord_points`). ``edges`` are the ``n`` active segment
    lengths; the base sits at the origin along x.
    """
    n = edges.size
    phi = 0.0
    x = 0.0
    y = 0.0
    for i in range(n):
        phi += q[q0 + i]
        nx = x + edges[i] * math.cos(phi)
        ny = y + edges[i] * math.sin(phi)
        out[i, 0] = nx
        out[i, 1] = ny
        if inner == 1:
            out[n + i, 0] = 0.5 * (x + nx)
            out[n + i, 1] = 0.5 * (y + ny)
        else:
            for j in range(inner):
                f = (j + 1) / (inner + 1)
                out[n + i * inner + j, 0] = x + f * (nx - x)
                out[n + i * inner + j, 1] = y + f * (ny - y)
        x = nx
        y = ny


@njit(cache=True)
def point_axis(px: float, py: float, axes: NDArray, k: int) -> float:
    """Distance of the point (px, py) to the centre line ``axes[k]`` (x1, y1, x2, y2)."""
    return point_segment(px, py, axes[k, 0], axes[k, 1], axes[k, 2], axes[k, 3])


@njit(cache=True)
def start_rows(p: NDArray, axes: NDArray, reach: NDArray, col: int, start: NDArray) -> None:
    """``start[k, col + i]``: clearance of the point ``p[i]`` from the safe zone ``k``."""
    for k in range(reach.size):
        for i in range(p.shape[0]):
            start[k, col + i] = point_axis(p[i, 0], p[i, 1], axes, k) - reach[k]


@njit(cache=True)
def path_depths(
    p0: NDArray,
    p1: NDArray,
    start: NDArray,
    axes: NDArray,
    reach: NDArray,
    new: NDArray,
    end: NDArray,
) -> None:
    """Per point, least over the obstacles: ``new`` depth of its path and ``end`` clearance.

    ``new`` is the closest approach of the straight path ``p0 -> p1`` to the safe zone;
    a point that starts inside (``start < 0``: held on the surface by MuJoCo's contact,
    sliding along it) is judged by its end depth less its starting depth instead, since
    the chord of its path cuts into the zone and its soft-contact penetration is not new.
    A circle (``axes[k]`` its centre twice) has the closed form; a wall the least
    distance between the path and its centre line.
    """
    n_pts = p0.shape[0]
    n_obs = reach.size
    for i in range(n_pts):
        sx = p1[i, 0] - p0[i, 0]
        sy = p1[i, 1] - p0[i, 1]
        ss = sx * sx + sy * sy + 1e-300
        moved = math.sqrt(ss) + 1e-9  # how far the point went, with room for rounding
        best_new = math.inf
        best_end = math.inf
        first = 0  # the zone nearest the point's start first: it bounds the others
        for k in range(1, n_obs):
            if start[k, i] < start[first, i]:
                first = k
        for j in range(n_obs):
            k = first if j == 0 else j - 1 if j <= first else j
            # A zone whose surface starts farther than the point moves can bring neither
            # its path nor its end nearer than start - moved: skip it if that cannot
            # lower what is already found (the same minima, fewer distances).
            if start[k, i] >= 0.0 and start[k, i] - moved >= max(best_new, best_end):
                continue
            if axes[k, 0] == axes[k, 2] and axes[k, 1] == axes[k, 3]:
                rx = axes[k, 0] - p0[i, 0]
                ry = axes[k, 1] - p0[i, 1]
                e = math.hypot(rx - sx, ry - sy) - reach[k]
                if start[k, i] < 0.0:
                    d = e - start[k, i]
                else:
                    t = min(max((rx * sx + ry * sy) / ss, 0.0), 1.0)
                    d = math.hypot(rx - t * sx, ry - t * sy) - reach[k]
            else:
                e = point_axis(p1[i, 0], p1[i, 1], axes, k) - reach[k]
                if start[k, i] < 0.0:
                    d = e - start[k, i]
                else:
                    x0, y0, x1, y1 = p0[i, 0], p0[i, 1], p1[i, 0], p1[i, 1]
                    a0, a1, a2, a3 = axes[k, 0], axes[k, 1], axes[k, 2], axes[k, 3]
                    d = segment_segment(x0, y0, x1, y1, a0, a1, a2, a3) - reach[k]
            best_new = min(best_new, d)
            best_end = min(best_end, e)
        new[i] = best_new
        end[i] = best_end


@njit(cache=True)
def pair_depths(
    p0: NDArray,
    p1: NDArray,
    n: int,
    start: NDArray,
    base0: NDArray,
    self_reach: float,
    self_skip: int,
    new: NDArray,
    end: NDArray,
) -> None:
    """Merge the vine's own pairs into ``new`` and ``end`` (self-contact, segment ends).

    ``start[i, j]``: the clearance of ends ``i < j`` at the start; ``base0[j]``: that of
    end ``j`` from the base (at the origin, a point of the chain as the ends are).
    For each pair of points ``self_skip`` or more apart along the chain, as
    :func:`path_depths` does for an obstacle: the closest approach of their relative straight
    path to the safe distance ``self_reach`` (``2 r_r``), or, for a pair that starts
    closer (``start < 0``, held by MuJoCo's contact), its end depth less its start depth,
    in ``end`` too: a tight coil presses pairs deeper than ``max_penetration`` at rest,
    and a pair that stays where it started must not make every cut-back fail.
    """
    for i in range(n):
        for j in range(i + self_skip, n):
            d, e = _pair_path(
                p0[i, 0] - p0[j, 0],
                p0[i, 1] - p0[j, 1],
                p1[i, 0] - p1[j, 0],
                p1[i, 1] - p1[j, 1],
                start[i, j],
                self_reach,
            )
            if d < new[i]:
                new[i] = d
            if d < new[j]:
                new[j] = d
            if e < end[i]:
                end[i] = e
            if e < end[j]:
                end[j] = e
    # the base, fixed at the origin: a pair with the ends self_skip - 1 or more along
    for j in range(self_skip - 1, n):
        d, e = _pair_path(p0[j, 0], p0[j, 1], p1[j, 0], p1[j, 1], base0[j], self_reach)
        if d < new[j]:
            new[j] = d
        if e < end[j]:
            end[j] = e


@njit(cache=True)
def _pair_path(
    rx: float, ry: float, ux: float, uy: float, start: float, self_reach: float
) -> tuple[float, float]:
    """``(path depth, end depth)`` of a pair whose offset moves from (rx, ry) to (ux, uy).

    See :func:`pair_depths`; ``start`` is the pair's clearance at the start.
    """
    dx, dy = ux - rx, uy - ry
    e = math.hypot(ux, uy) - self_reach
    if start < 0.0:
        d = e - start
        return d, d  # judged against where it started: the cut-back lands it within pen
    dd = dx * dx + dy * dy + 1e-300
    t = min(max(-(rx * dx + ry * dy) / dd, 0.0), 1.0)
    return math.hypot(rx + t * dx, ry + t * dy) - self_reach, e
