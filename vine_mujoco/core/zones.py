"""What the vine must not enter: obstacles as safe zones (paper Eq. 4), and the tests on them.

An obstacle of radius (or half-thickness) ``r_o`` is a safe zone of radius ``r_o + r_r``
about its centre line (:func:`safe_zones`): the segment ends keep out of it. This module
holds the entry of straight paths into zones (first touch, range readings), the swept
check between two states, self-contact among the chain's own points and the check of a
start vine. Lengths in metres.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numba import njit
from numpy.typing import NDArray

from vine_mujoco.config.obstacles import SceneObstacle
from vine_mujoco.core.geometry import (
    as_axes,
    axis_distance,
    axis_points,
    is_round,
    point_distances,
    polyline_clash,
    segment_distance,
)


@njit(cache=True)
def _circle_entry(rx: float, ry: float, ux: float, uy: float, r: float) -> float:
    """First ``t >= 0`` at which ``(rx, ry) + t u`` (relative to a centre) enters radius ``r``."""
    proj = rx * ux + ry * uy  # d|p - c|^2 / dt / 2 at t = 0
    c = rx * rx + ry * ry - r * r
    if c <= 0.0:
        return 0.0 if proj < 0.0 else math.inf
    disc = proj * proj - c
    return -proj - math.sqrt(disc) if disc >= 0.0 and proj < 0.0 else math.inf


@njit(cache=True)
def _capsule_entry(x: float, y: float, ux: float, uy: float, axis: NDArray, r: float) -> float:
    """First ``t >= 0`` at which ``(x, y) + t u`` enters the capsule ``axis``, ``r`` (a wall).

    The capsule is convex, so a start inside enters at 0 if it heads inward and never if
    it heads outward; from outside, the first entry into its two end circles or its
    rectangle (Liang-Barsky clipping in the wall's frame).
    """
    c0x, c0y, c1x, c1y = axis[0], axis[1], axis[2], axis[3]
    length = math.hypot(c1x - c0x, c1y - c0y)
    ex, ey = (c1x - c0x) / length, (c1y - c0y) / length
    x0 = (x - c0x) * ex + (y - c0y) * ey  # the start in the wall's frame
    y0 = (y - c0y) * ex - (x - c0x) * ey
    dx, dy = ux * ex + uy * ey, uy * ex - ux * ey
    along = min(max(x0, 0.0), length)
    if (x0 - along) ** 2 + y0 * y0 <= r * r:  # inside: in if heading in
        return 0.0 if (x0 - along) * dx + y0 * dy <= 0.0 else math.inf
    best = min(
        _circle_entry(x - c0x, y - c0y, ux, uy, r), _circle_entry(x - c1x, y - c1y, ux, uy, r)
    )
    lo, hi = 0.0, math.inf
    for j in range(2):
        p0, dp, low, high = (x0, dx, 0.0, length) if j == 0 else (y0, dy, -r, r)
        if dp == 0.0:
            if not low <= p0 <= high:
                return best
            continue
        t1, t2 = (low - p0) / dp, (high - p0) / dp
        lo, hi = max(lo, min(t1, t2)), min(hi, max(t1, t2))
    return min(best, lo) if lo <= hi else best


@njit(cache=True)
def first_touch_kernel(path: NDArray, axes: NDArray, reach: NDArray, use: NDArray) -> float:
    """:func:`first_touch` over the zones with ``use`` set (compiled)."""
    total = 0.0
    for j in range(path.shape[0] - 1):
        total += math.hypot(path[j + 1, 0] - path[j, 0], path[j + 1, 1] - path[j, 1])
    near = np.zeros(axes.shape[0], dtype=np.bool_)
    start = np.empty((1, axes.shape[0]))
    point_distances(path[:1], axes, start)
    for k in range(axes.shape[0]):  # only zones within the path's length of its start
        near[k] = use[k] and start[0, k] - reach[k] <= total
    done = 0.0
    for j in range(path.shape[0] - 1):
        x, y = path[j, 0], path[j, 1]
        sx, sy = path[j + 1, 0] - x, path[j + 1, 1] - y
        seg = math.hypot(sx, sy)
        if seg <= 0.0:
            continue
        ux, uy = sx / seg, sy / seg
        best = math.inf
        for k in range(axes.shape[0]):
            if not near[k]:
                continue
            if axes[k, 0] == axes[k, 2] and axes[k, 1] == axes[k, 3]:
                t = _circle_entry(x - axes[k, 0], y - axes[k, 1], ux, uy, reach[k])
            else:
                t = _capsule_entry(x, y, ux, uy, axes[k], reach[k])
            if t <= seg:
                best = min(best, done + max(t, 0.0))
        if best < math.inf:
            return best
        done += seg
    return math.inf


@njit(cache=True)
def _rays(
    x: float, y: float, heading: float, n: int, far: float, axes: NDArray, reach: NDArray
) -> NDArray:
    """:func:`ray_ranges` (compiled)."""
    out = np.empty(n)
    for j in range(n):
        a = heading - math.pi + 2.0 * math.pi * (j + 0.5) / n
        ux, uy = math.cos(a), math.sin(a)
        best = far
        for k in range(axes.shape[0]):
            if axes[k, 0] == axes[k, 2] and axes[k, 1] == axes[k, 3]:
                t = _circle_entry(x - axes[k, 0], y - axes[k, 1], ux, uy, reach[k])
            else:
                t = _capsule_entry(x, y, ux, uy, axes[k], reach[k])
            best = min(best, t)
        out[j] = best
    return out


def ray_ranges(
    tip: NDArray[np.float64],
    heading: float,
    n: int,
    far: float,
    axes: NDArray[np.float64],
    reach: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Range readings from the tip: how far (m) it could move along each of ``n`` rays.

    Ray ``j`` leaves the tip at ``heading - pi + 2 pi (j + 1/2) / n`` (from behind the
    tip, counterclockwise; the middle two straddle the heading); its reading is the
    distance to the first safe zone it enters (radius ``r_o + r_r``: where the tip would
    touch), at most ``far``; 0 for a ray heading into a zone the tip lies in.
    """
    axes = as_axes(axes)
    tip = np.asarray(tip, dtype=float)
    return _rays(
        float(tip[0]),
        float(tip[1]),
        float(heading),
        int(n),
        float(far),
        axes,
        np.asarray(reach, dtype=float),
    )


def nearest_surfaces(
    tip: NDArray[np.float64],
    heading: float,
    n: int,
    far: float,
    axes: NDArray[np.float64],
    reach: NDArray[np.float64],
) -> NDArray[np.float64]:
    """The ``n`` safe-zone surfaces nearest the tip, nearest first: (n, 3).

    Each row is ``(gap, cos b, sin b)``: the tip's distance to the zone's surface
    (radius ``r_o + r_r``: where the tip would touch; 0 in contact, at most ``far``)
    and the bearing ``b`` of the zone's nearest centre-line point seen from the tip,
    relative to ``heading`` (counterclockwise). A zone farther than ``far``, or none,
    reads ``(far, 0, 0)``.
    """
    out = np.zeros((n, 3))
    out[:, 0] = far
    axes = as_axes(axes)
    if axes.shape[0] == 0:
        return out
    tip = np.asarray(tip, dtype=float)[None, :]
    gap = axis_distance(tip, axes)[0] - reach
    order = np.argsort(gap, kind="stable")[:n]
    order = order[gap[order] < far]
    rel = axis_points(tip, axes[order])[0] - tip
    b = np.arctan2(rel[:, 1], rel[:, 0]) - heading
    m = order.size
    out[:m, 0] = np.maximum(gap[order], 0.0)
    out[:m, 1], out[:m, 2] = np.cos(b), np.sin(b)
    return out


def nearest_zones(
    tip: NDArray[np.float64],
    heading: float,
    n: int,
    axes: NDArray[np.float64],
    reach: NDArray[np.float64],
) -> NDArray[np.float64]:
    """The ``n`` safe zones nearest the tip, in the tip's frame, nearest first: (n, 7).

    Each row is ``(gap, ax, ay, bx, by, reach, 1)``: the tip's distance to the zone's
    surface (0 in contact), the ends ``a``, ``b`` of its centre line (a circle's centre
    twice) in the frame at the tip whose x axis is ``heading`` (m), and its safe radius
    ``r_o + r_r`` (m). Every zone is listed whatever its distance; rows beyond the
    zones read zeros (their last entry, presence, 0). Ties keep the zones' order.
    """
    out = np.zeros((n, 7))
    axes = as_axes(axes)
    if axes.shape[0] == 0:
        return out
    tip = np.asarray(tip, dtype=float)
    gap = axis_distance(tip[None, :], axes)[0] - reach
    order = np.argsort(gap, kind="stable")[:n]
    c, s = math.cos(heading), math.sin(heading)
    rot = np.array([[c, s], [-s, c]])  # world -> tip frame
    ends = (axes[order].reshape(-1, 2, 2) - tip) @ rot.T
    m = order.size
    out[:m, 0] = np.maximum(gap[order], 0.0)
    out[:m, 1:5] = ends.reshape(m, 4)
    out[:m, 5] = reach[order]
    out[:m, 6] = 1.0
    return out


def first_touch(
    path: NDArray[np.float64],
    axes: NDArray[np.float64],
    reach: NDArray[np.float64],
    skip: tuple[int, ...] = (),
) -> float:
    """Arc length along the polyline ``path`` at which it first enters a safe zone.

    A path starting inside or on a zone enters it at 0 if it heads inward, and never
    if it heads outward (a straight piece leaves a convex zone once). Zones in ``skip``
    are ignored. Returns ``inf`` when the path enters none.
    """
    axes = as_axes(axes)
    if axes.shape[0] == 0 or path.shape[0] < 2:
        return math.inf
    use = np.ones(axes.shape[0], dtype=bool)
    use[list(skip)] = False
    return float(
        first_touch_kernel(np.asarray(path, dtype=float), axes, np.asarray(reach, dtype=float), use)
    )


def swept_depth(
    p0: NDArray[np.float64],
    p1: NDArray[np.float64],
    axes: NDArray[np.float64],
    reach: NDArray[np.float64],
    robot_radius: float,
    strict: bool = False,
) -> float:
    """How far the straight paths ``p0[i] -> p1[i]`` pass through obstacles (m; <= 0: none).

    The swept check between two states: a point sliding along a safe circle (radius R)
    from ``p0`` to ``p1`` has a chord that dips into it by the sagitta
    ``R - sqrt(R^2 - c^2 / 4)`` (chord length c), so each path's deepest entry is
    measured beyond that, and beyond at most ``robot_radius``: a path that enters the
    obstacle itself (radius ``R - r_r``) passed through it whatever its length. With
    ``strict``, a path longer than the safe circle's diameter (``c > 2 R``), no chord of
    it, gets no sagitta: a body swinging over a post narrower than its path in one step
    (the analytic continuation sub-steps such a step). Not a verdict: a point that slides
    round a wall's round end and leaves it can cut the zone's edge so too (a MuJoCo step
    of the walls stress run by 1.4 mm), so the stress test counts without it. A path
    whose ends already lie inside (a resting contact's penetration, or a point between
    the paper's constrained segment ends, whose chords dip in) is measured beyond the
    deeper of them. A wall is a zone of centre line ``axes[k]``: the closest approach
    is the path's least distance to that line, and the sagitta that of its round ends.
    """
    axes = as_axes(axes)
    if axes.shape[0] == 0 or p0.shape[0] == 0:
        return 0.0
    d = p1 - p0
    dd = np.maximum(np.sum(d * d, axis=1), 1e-300)
    chord = np.sqrt(dd)
    worst = -math.inf
    for k in range(axes.shape[0]):
        r = reach[k]
        if is_round(axes[k]):
            rel = axes[k, :2][None, :] - p0
            t = np.clip(np.sum(rel * d, axis=1) / dd, 0.0, 1.0)
            closest = np.hypot(rel[:, 0] - t * d[:, 0], rel[:, 1] - t * d[:, 1])
            at0 = r - np.hypot(rel[:, 0], rel[:, 1])
            at1 = r - np.hypot(rel[:, 0] - d[:, 0], rel[:, 1] - d[:, 1])
        else:
            closest = segment_distance(p0, p1, axes[k])
            at0 = r - axis_distance(p0, axes[k : k + 1])[:, 0]
            at1 = r - axis_distance(p1, axes[k : k + 1])[:, 0]
        depth = r - closest
        half = 0.5 * chord
        sag = np.minimum(r - np.sqrt(np.maximum(r * r - half * half, 0.0)), robot_radius)
        if strict:
            sag = np.where(half <= r, sag, 0.0)
        worst = max(worst, float(np.max(depth - np.maximum(sag, np.maximum(at0, at1)))))
    return worst


SELF_SKIP = 3
"""Self-contact: points of the chain this many segments apart or more keep ``2 r_r``
between them (the vine's own body is an obstacle for the rest of it). The points are the
segment ends and the base (``points[0]``, fixed, a sphere of the robot radius like the
ends). Points one or two segments apart are at most two segment lengths apart along the
body, and the tip's end one full segment and a partial one from the end two before it:
on a straight vine they lie closer than ``2 r_r`` without any contact."""


def _pairs(n: int) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Index pairs ``(i, j)``, ``j - i >= SELF_SKIP``, of ``n`` points."""
    i, j = np.triu_indices(n, SELF_SKIP)
    return i, j


def self_depth(points: NDArray[np.float64], robot_radius: float) -> float:
    """How far two points of the chain overlap at most (self-contact; m, <= 0 when none do).

    ``2 r_r - |p_i - p_j|`` over the points (the base ``points[0]`` and the segment ends)
    at least :data:`SELF_SKIP` segments apart.
    """
    i, j = _pairs(points.shape[0])
    if i.size == 0:
        return -math.inf
    d = np.hypot(points[i, 0] - points[j, 0], points[i, 1] - points[j, 1])
    return float(2.0 * robot_radius - d.min())


def self_swept_depth(
    p0: NDArray[np.float64], p1: NDArray[np.float64], robot_radius: float
) -> float:
    """:func:`swept_depth` of the vine through itself between two states (m; <= 0: none).

    The relative straight path of every pair of points ``SELF_SKIP`` or more apart (the
    base and the segment ends of ``p0`` and ``p1``, the same points), against the safe
    distance ``2 r_r``.
    """
    i, j = _pairs(min(p0.shape[0], p1.shape[0]))
    if i.size == 0:
        return 0.0
    return swept_depth(
        p0[i] - p0[j], p1[i] - p1[j], np.zeros((1, 4)), np.array([2.0 * robot_radius]), robot_radius
    )


def body_circles(
    points: NDArray[np.float64], heading: float, robot_radius: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The vine's own body as circles its tip must not grow into (self-contact).

    Returned as safe zones (``axes`` (M, 4), each end's centre twice, and ``reach``).

    The points (the base and the segment ends) :data:`SELF_SKIP` or more segments behind
    the tip (``points[-1]``), each with the safe radius ``2 r_r``, but those wholly
    behind the tip (farther behind its ``heading`` than ``2 r_r``): a growth step turns
    the tip by far less than a right angle, so its path never enters them.
    """
    body = points[: points.shape[0] - SELF_SKIP]
    if body.shape[0] == 0:
        return np.zeros((0, 4)), np.zeros(0)
    reach = 2.0 * robot_radius
    h = np.array([math.cos(heading), math.sin(heading)])
    ahead = body[(body - points[-1]) @ h > -reach]
    return np.hstack([ahead, ahead]), np.full(ahead.shape[0], reach)


CHORD_SPACING = 1.8
"""Most distance between two neighbouring collision points on a chord (times ``r_r``) in
the ``ends`` contact form: ``2 (r_r - delta)`` with ``delta = 0.1 r_r`` of room for a
soft contact's resting depth. Points of a body's chords that keep ``r_o + r_r - delta``
from an obstacle's centre line this far apart hold the whole chord out of its body (see
:func:`chord_points`)."""


def chord_points(segment_length: float, robot_radius: float) -> int:
    """How many collision points the ``ends`` form adds inside each chord (0 by default).

    Eq. 4 keeps the segment ends ``r_o + r_r`` from an obstacle's centre line; a chord of
    length ``e`` between two such ends can still enter the obstacle's body (radius or
    half-thickness ``r_o``) where ``e > 2 sqrt(r_r (r_r + 2 r_o))``, across a thin
    wall's end or a small circle. So a segment longer than ``CHORD_SPACING * r_r`` gets
    ``k = ceil(segment_length / (CHORD_SPACING r_r)) - 1`` more points at the fractions
    ``j / (k + 1)`` of its chord, ``j = 1..k``, each held out of the safe zones as the
    ends are (a finer sampling of Eq. 4): points at most ``e' = 2 (r_r - delta)`` apart
    and at least ``R = r_o + r_r - delta`` from the centre line keep every chord point
    at least ``sqrt(R^2 - e'^2 / 4) >= r_o`` from it, whatever ``r_o``. Segments of at
    most ``1.8 r_r`` (the default: 8 cm at ``r_r`` = 5 cm) get none, and nothing changes.
    """
    ratio = segment_length / (CHORD_SPACING * robot_radius)
    return max(0, math.ceil(ratio) - 1)


@njit(cache=True)
def collision_points(points: NDArray, inner: int) -> NDArray:
    """The collision points of the backbone ``points`` (base first; the ``ends`` form).

    Rows ``0 .. n - 1``: the segment ends past the base, ``points[1:]``; then, with
    ``inner`` > 0 (:func:`chord_points`), ``inner`` points inside each chord ``points[i]
    -> points[i + 1]`` at the fractions ``j / (inner + 1)``, ``j = 1..inner``, chord by
    chord (row ``n + i * inner + j - 1``).
    """
    n = points.shape[0] - 1
    out = np.empty((n * (1 + inner), 2))
    for i in range(n):
        out[i, 0], out[i, 1] = points[i + 1, 0], points[i + 1, 1]
    for i in range(n):
        ax, ay = points[i, 0], points[i, 1]
        dx, dy = points[i + 1, 0] - ax, points[i + 1, 1] - ay
        for j in range(inner):
            f = (j + 1) / (inner + 1)
            out[n + i * inner + j, 0] = ax + f * dx
            out[n + i * inner + j, 1] = ay + f * dy
    return out


def chord_crossings(
    points: NDArray[np.float64], axes: NDArray[np.float64], radius: NDArray[np.float64]
) -> int:
    """How many segment chords of the backbone ``points`` enter an obstacle's body.

    A chord ``points[i] -> points[i + 1]`` (base first) crosses obstacle ``k`` when its
    least distance to the centre line ``axes[k]`` (a circle's centre twice, a wall's
    segment) is below ``radius[k]``, the body's own radius (a circle's radius, a wall's
    half-thickness; not the safe radius ``r_o + r_r``): the backbone passes through the
    obstacle itself. (A wall measured as a line is a body of half-thickness 0 only in
    the limit: give it the half-thickness the simulation used.) With segment ends at
    least ``r_o + r_r`` from the centre line (the ends form of Eq. 4) a chord can do so
    only where it is longer than ``2 sqrt(r_r (r_r + 2 r_o))``, which the ends form's
    chord points (:func:`chord_points`) rule out. Returns the count of chords that cross
    one or more obstacles (0 without any).
    """
    axes = as_axes(axes)
    points = np.asarray(points, dtype=float)
    if axes.shape[0] == 0 or points.shape[0] < 2:
        return 0
    a, b = points[:-1], points[1:]
    crossed = np.zeros(a.shape[0], dtype=bool)
    for k in range(axes.shape[0]):
        crossed |= segment_distance(a, b, axes[k]) < radius[k]
    return int(np.count_nonzero(crossed))


def check_start_clear(
    points: NDArray,
    axes: NDArray,
    reach: NDArray,
    robot_radius: float,
    self_contact: bool,
    length: float,
    kappa: float,
) -> None:
    """Refuse a start vine through itself or an obstacle (both models).

    Raises ``ValueError`` if the free arc ``points`` cuts into itself (with
    ``self_contact``) or into an obstacle (:func:`polyline_clash`).
    """
    start = f"the initial vine (length {length} m, kappa {kappa} 1/m)"
    if self_contact and self_depth(points, robot_radius) > 1e-9:
        raise ValueError(f"{start} intersects itself (self_contact); start shorter or straighter")
    k = polyline_clash(points, axes, reach)
    if k is not None:
        raise ValueError(
            f"obstacles[{k}]: {start} intersects it; start shorter or move the obstacle"
        )


def safe_zones(
    obstacles: Sequence[SceneObstacle], robot_radius: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The obstacles as the capsules the vine's segment ends keep out of (paper Eq. 4).

    Returns ``(axes, reach)``: ``axes`` (K, 4) the centre lines ``(x1, y1, x2, y2)`` (a
    circle's centre twice), ``reach`` (K,) the safe radii ``radius + r_r`` (m).
    """
    axes = np.array([o.axis for o in obstacles], dtype=float).reshape(-1, 4)
    reach = np.array([o.radius + robot_radius for o in obstacles], dtype=float)
    return axes, reach
