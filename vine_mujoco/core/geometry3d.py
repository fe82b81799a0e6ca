"""Spatial geometry of obstacles: signed distances of points and their gradients.

The 3D counterpart of :mod:`vine_mujoco.core.geometry`, for the obstacles of
:mod:`vine_mujoco.config.obstacles3d`. A sphere and a cylinder (a capsule: round ends)
are a centre line (a segment; a sphere's of length 0) and a radius, so a point's nearest
point on the obstacle lies along the line from its foot on that segment; a box (turned
by its yaw about +z) is handled in its own frame. Points are arrays (M, 3), lengths in
metres. Plain numpy: the optimiser calls these once per iterate on a few hundred points.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numba import njit
from numpy.typing import NDArray

from vine_mujoco.config.obstacles3d import Box, Cylinder, SceneObstacle3D


def segment_feet(points: NDArray, a: NDArray, b: NDArray) -> NDArray[np.float64]:
    """The points of the segment ``a -> b`` nearest each of ``points`` (M, 3).

    ``a == b`` (a sphere's centre line) gives ``a`` for every point.
    """
    points = np.asarray(points, dtype=float)
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    d = b - a
    dd = float(d @ d)
    if dd == 0.0:
        return np.broadcast_to(a, points.shape).copy()
    t = np.clip((points - a) @ d / dd, 0.0, 1.0)
    return a + t[:, None] * d


def _yaw_matrix(yaw: float) -> NDArray[np.float64]:
    """The rotation by ``yaw`` about +z: box frame to world."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def box_distance(points: NDArray, box: Box) -> tuple[NDArray, NDArray]:
    """Signed distances (M,) of ``points`` to the surface of ``box`` and unit normals (M, 3).

    Outside, the normal is the unit vector from the nearest point of the box (the
    gradient of the distance, continuous there); inside (distance < 0), the outward
    normal of the nearest face (the first such face on ties).
    """
    rot = _yaw_matrix(box.yaw)
    local = (np.asarray(points, dtype=float) - np.array(box.center)) @ rot
    half = np.array(box.half)
    excess = np.abs(local) - half
    out = np.maximum(excess, 0.0) * np.sign(local)
    outside = np.sqrt(np.sum(out * out, axis=1))
    inside = np.minimum(np.max(excess, axis=1), 0.0)
    dist = outside + inside
    normal = np.zeros_like(local)
    hit = outside > 0.0
    normal[hit] = out[hit] / outside[hit, None]
    face = np.argmax(excess[~hit], axis=1)
    rows = np.nonzero(~hit)[0]
    normal[rows, face] = np.where(local[rows, face] >= 0.0, 1.0, -1.0)
    return dist, normal @ rot.T


def surface_distances(
    points: NDArray, obstacles: Sequence[SceneObstacle3D]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Signed distances (K, M) of ``points`` (M, 3) to each obstacle's surface, and normals.

    Returns ``(dist, normal)``: ``dist[k, i]`` negative inside obstacle ``k``, ``normal``
    (K, M, 3) the unit gradient of ``dist`` in ``points[i]`` (where a point lies on a
    sphere's or cylinder's centre line, +x).
    """
    points = np.asarray(points, dtype=float)
    dist = np.empty((len(obstacles), points.shape[0]))
    normal = np.empty((len(obstacles), points.shape[0], 3))
    for k, ob in enumerate(obstacles):
        if isinstance(ob, Box):
            dist[k], normal[k] = box_distance(points, ob)
            continue
        axis = np.array(ob.axis)
        diff = points - segment_feet(points, axis[:3], axis[3:])
        d = np.sqrt(np.sum(diff * diff, axis=1))
        dist[k] = d - ob.radius
        safe = np.where(d > 0.0, d, 1.0)
        normal[k] = np.where((d > 0.0)[:, None], diff / safe[:, None], [1.0, 0.0, 0.0])
    return dist, normal


def clearance_constraints(
    points: NDArray, obstacles: Sequence[SceneObstacle3D], robot_radius: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The contact constraints of paper Eq. 4 at ``points``, scaled, with their gradients.

    For a sphere or cylinder ``(|q - c|^2 - rho^2) / (2 rho)`` with ``c`` the foot of ``q``
    on the centre line and ``rho = r_o + r_r`` (the planar model's form); for a box
    ``(d |d| - r_r^2) / (2 r_r)`` with ``d`` the signed distance to its surface. Both are
    >= 0 exactly where the point keeps its safe distance and have a unit gradient on the
    boundary (metres; the foot's motion does not enter the gradient, which is the
    envelope theorem's ``(q - c) / rho``).

    Returns:
        ``(values, grads)``: values (K, M), their gradients in the points (K, M, 3).
    """
    points = np.asarray(points, dtype=float)
    vals = np.empty((len(obstacles), points.shape[0]))
    grads = np.empty((len(obstacles), points.shape[0], 3))
    for k, ob in enumerate(obstacles):
        if isinstance(ob, Box):
            d, n = box_distance(points, ob)
            r = robot_radius
            vals[k] = (d * np.abs(d) - r * r) / (2.0 * r)
            grads[k] = (np.abs(d) / r)[:, None] * n
            continue
        axis = np.array(ob.axis)
        rho = ob.radius + robot_radius
        diff = points - segment_feet(points, axis[:3], axis[3:])
        vals[k] = (np.sum(diff * diff, axis=1) - rho * rho) / (2.0 * rho)
        grads[k] = diff / rho
    return vals, grads


def _segment_pair(a: NDArray, b: NDArray, c0: NDArray, c1: NDArray) -> NDArray:
    """Parameters (M,) on the chords ``a -> b`` of their points closest to the segment ``c0 -> c1``.

    The closest pair of two segments (Ericson, *Real-Time Collision Detection*, 5.1.9);
    ``c0 == c1`` (a sphere) gives the foot of the point on each chord.
    """
    d1, d2 = b - a, c1 - c0
    r = a - c0
    aa = np.sum(d1 * d1, axis=1)
    ee = float(d2 @ d2)
    aa_safe = np.maximum(aa, 1e-300)
    cc = np.sum(d1 * r, axis=1)
    if ee == 0.0:
        return np.clip(-cc / aa_safe, 0.0, 1.0)
    f = r @ d2
    bb = d1 @ d2
    denom = aa * ee - bb * bb
    ok = denom > 1e-12 * np.maximum(aa * ee, 1e-300)  # not parallel
    s = np.where(ok, np.clip((bb * f - cc * ee) / np.where(ok, denom, 1.0), 0.0, 1.0), 0.0)
    u = (bb * s + f) / ee
    s = np.where(u < 0.0, np.clip(-cc / aa_safe, 0.0, 1.0), s)
    return np.where(u > 1.0, np.clip((bb - cc) / aa_safe, 0.0, 1.0), s)


def segment_gap(a0: NDArray, a1: NDArray, b0: NDArray, b1: NDArray) -> float:
    """The least distance (m) between the segments ``a0 -> a1`` and ``b0 -> b1`` (3,).

    Either may be a point (equal ends).
    """
    a0, a1 = np.asarray(a0, dtype=float), np.asarray(a1, dtype=float)
    b0, b1 = np.asarray(b0, dtype=float), np.asarray(b1, dtype=float)
    t = _segment_pair(a0[None], a1[None], b0, b1)[0]
    q = a0 + t * (a1 - a0)
    return float(np.linalg.norm(q - segment_feet(q[None], b0, b1)[0]))


GOLDEN_STEPS = 60
"""Golden-section steps locating a chord's point nearest a box (0.618^60: 3e-13 of the
chord)."""


def _box_chord(a: NDArray, b: NDArray, box: Box) -> NDArray:
    """Parameters (M,) of the chords' points nearest ``box`` (a golden-section search).

    The signed distance to a convex body is convex along a line, so the search finds its
    minimum; the chord's ends are compared last.
    """
    lo, hi = np.zeros(a.shape[0]), np.ones(a.shape[0])
    g = (math.sqrt(5.0) - 1.0) / 2.0
    ab = b - a
    x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
    f1 = box_distance(a + x1[:, None] * ab, box)[0]
    f2 = box_distance(a + x2[:, None] * ab, box)[0]
    for _ in range(GOLDEN_STEPS):
        left = f1 <= f2  # the minimum lies in [lo, x2], else in [x1, hi]
        lo, hi = np.where(left, lo, x1), np.where(left, x2, hi)
        x1, x2 = (
            np.where(left, hi - g * (hi - lo), x2),
            np.where(left, x1, lo + g * (hi - lo)),
        )
        probe = box_distance(a + np.where(left, x1, x2)[:, None] * ab, box)[0]
        f1, f2 = np.where(left, probe, f2), np.where(left, f1, probe)
    t = 0.5 * (lo + hi)
    ends = np.stack([np.zeros_like(t), t, np.ones_like(t)])
    dist = np.stack([box_distance(a + e[:, None] * ab, box)[0] for e in ends])
    return ends[np.argmin(dist, axis=0), np.arange(t.size)]


def chord_parameters(
    a: NDArray, b: NDArray, obstacles: Sequence[SceneObstacle3D]
) -> NDArray[np.float64]:
    """Where on each chord ``a[i] -> b[i]`` (M, 3) the point nearest each obstacle lies.

    Returns ``t`` (K, M) in [0, 1]: the chord point ``a + t (b - a)`` is the one of least
    distance to obstacle ``k``'s centre line (a sphere, a cylinder: the closest pair of
    segments) or surface (a box: a golden-section search, :data:`GOLDEN_STEPS`).
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    out = np.empty((len(obstacles), a.shape[0]))
    for k, ob in enumerate(obstacles):
        if isinstance(ob, Box):
            out[k] = _box_chord(a, b, ob)
        else:
            axis = np.array(ob.axis)
            out[k] = _segment_pair(a, b, axis[:3], axis[3:])
    return out


@njit(cache=True)
def _box_local_distance(x: float, y: float, z: float, hx: float, hy: float, hz: float) -> float:
    """Signed distance of a point in a box's own frame to its surface (m)."""
    ex, ey, ez = abs(x) - hx, abs(y) - hy, abs(z) - hz
    ox, oy, oz = max(ex, 0.0), max(ey, 0.0), max(ez, 0.0)
    return math.sqrt(ox * ox + oy * oy + oz * oz) + min(max(ex, max(ey, ez)), 0.0)


@njit(cache=True)
def _box_paths(a: NDArray, b: NDArray, half: NDArray, steps: int) -> NDArray:
    """Least signed distance (M,) to a box of the segments ``a -> b`` in its own frame.

    A golden-section search (the distance to a convex body is convex along a line), then
    the segment's ends, compiled (the array form is :func:`_box_chord`'s).
    """
    g = (math.sqrt(5.0) - 1.0) / 2.0
    out = np.empty(a.shape[0])
    hx, hy, hz = half[0], half[1], half[2]
    for i in range(a.shape[0]):
        dx, dy, dz = b[i, 0] - a[i, 0], b[i, 1] - a[i, 1], b[i, 2] - a[i, 2]
        lo, hi = 0.0, 1.0
        x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
        f1 = _box_local_distance(
            a[i, 0] + x1 * dx, a[i, 1] + x1 * dy, a[i, 2] + x1 * dz, hx, hy, hz
        )
        f2 = _box_local_distance(
            a[i, 0] + x2 * dx, a[i, 1] + x2 * dy, a[i, 2] + x2 * dz, hx, hy, hz
        )
        for _ in range(steps):
            if f1 <= f2:
                hi, x2, f2 = x2, x1, f1
                x1 = hi - g * (hi - lo)
                f1 = _box_local_distance(
                    a[i, 0] + x1 * dx, a[i, 1] + x1 * dy, a[i, 2] + x1 * dz, hx, hy, hz
                )
            else:
                lo, x1, f1 = x1, x2, f2
                x2 = lo + g * (hi - lo)
                f2 = _box_local_distance(
                    a[i, 0] + x2 * dx, a[i, 1] + x2 * dy, a[i, 2] + x2 * dz, hx, hy, hz
                )
        t = 0.5 * (lo + hi)
        best = _box_local_distance(a[i, 0] + t * dx, a[i, 1] + t * dy, a[i, 2] + t * dz, hx, hy, hz)
        best = min(best, _box_local_distance(a[i, 0], a[i, 1], a[i, 2], hx, hy, hz))
        out[i] = min(best, _box_local_distance(b[i, 0], b[i, 1], b[i, 2], hx, hy, hz))
    return out


def path_clearances(
    p0: NDArray, p1: NDArray, obstacles: Sequence[SceneObstacle3D]
) -> NDArray[np.float64]:
    """The least signed distance (K, M) of each straight path ``p0[i] -> p1[i]`` to each surface.

    The closest approach of the moving point to obstacle ``k`` along the path (m;
    negative: the path enters it): the closest pair of segments for a sphere or a
    cylinder (:func:`chord_parameters`), a compiled golden-section search for a box
    (:data:`GOLDEN_STEPS`). ``p0 == p1`` gives the point's own distance.
    """
    p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
    out = np.empty((len(obstacles), p0.shape[0]))
    for k, ob in enumerate(obstacles):
        if isinstance(ob, Box):
            rot = _yaw_matrix(ob.yaw)
            centre = np.array(ob.center)
            a = np.ascontiguousarray((p0 - centre) @ rot)
            b = np.ascontiguousarray((p1 - centre) @ rot)
            out[k] = _box_paths(a, b, np.array(ob.half), GOLDEN_STEPS)
            continue
        axis = np.array(ob.axis)
        t = _segment_pair(p0, p1, axis[:3], axis[3:])
        q = p0 + t[:, None] * (p1 - p0)
        diff = q - segment_feet(q, axis[:3], axis[3:])
        out[k] = np.sqrt(np.sum(diff * diff, axis=1)) - ob.radius
    return out


SPHERE, CAPSULE, BOX = 0, 1, 2
"""Kinds of :func:`pack_obstacles`' rows."""


def pack_obstacles(obstacles: Sequence[SceneObstacle3D]) -> NDArray[np.float64]:
    """The obstacles as rows (K, 8) for the compiled :func:`signed_distances`.

    A row is ``(kind, ...)``: a sphere or a cylinder ``(SPHERE | CAPSULE, x1, y1, z1, x2,
    y2, z2, r)`` (a sphere's centre twice), a box ``(BOX, cx, cy, cz, hx, hy, hz, yaw)``.
    """
    rows = np.zeros((len(obstacles), 8))
    for k, ob in enumerate(obstacles):
        if isinstance(ob, Box):
            rows[k] = (BOX, *ob.center, *ob.half, ob.yaw)
        else:
            rows[k] = (CAPSULE if isinstance(ob, Cylinder) else SPHERE, *ob.axis, ob.radius)
    return rows


@njit(cache=True)
def signed_distances(points: NDArray, rows: NDArray) -> NDArray:
    """Signed distances (K, M) of ``points`` (M, 3) to the surfaces of :func:`pack_obstacles`' rows.

    The numbers of :func:`surface_distances` (m; negative inside), compiled, without the
    normals.
    """
    out = np.empty((rows.shape[0], points.shape[0]))
    for k in range(rows.shape[0]):
        r = rows[k]
        if r[0] == BOX:
            c, s = math.cos(r[7]), math.sin(r[7])
            for i in range(points.shape[0]):
                dx, dy = points[i, 0] - r[1], points[i, 1] - r[2]
                out[k, i] = _box_local_distance(
                    c * dx + s * dy, -s * dx + c * dy, points[i, 2] - r[3], r[4], r[5], r[6]
                )
            continue
        ax, ay, az = r[4] - r[1], r[5] - r[2], r[6] - r[3]
        aa = ax * ax + ay * ay + az * az
        for i in range(points.shape[0]):
            px, py, pz = points[i, 0] - r[1], points[i, 1] - r[2], points[i, 2] - r[3]
            t = 0.0 if aa == 0.0 else min(max((px * ax + py * ay + pz * az) / aa, 0.0), 1.0)
            qx, qy, qz = px - t * ax, py - t * ay, pz - t * az
            out[k, i] = math.sqrt(qx * qx + qy * qy + qz * qz) - r[7]
    return out


def swept_depth3d(
    p0: NDArray, p1: NDArray, obstacles: Sequence[SceneObstacle3D], robot_radius: float
) -> float:
    """How far the straight paths ``p0[i] -> p1[i]`` pass through safe zones (m; <= 0: none).

    The 3D form of :func:`vine_mujoco.core.zones.swept_depth`: a path's deepest entry into
    a safe zone (``r_r`` from the surface, :func:`path_clearances`) is measured beyond the
    sagitta of its chord over a zone of radius ``R`` (``R - sqrt(R^2 - c^2 / 4)``, capped
    at ``r_r``: a path that enters the obstacle itself passed through it whatever its
    length), ``R`` being ``r_o + r_r`` for a sphere or a cylinder and ``r_r`` for a box
    (its zone's rounded edges), and beyond the deeper of its ends (a resting contact's
    penetration).
    """
    p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
    if not obstacles or p0.shape[0] == 0:
        return 0.0
    rr = robot_radius
    inside = rr - path_clearances(p0, p1, obstacles)  # (K, M) deepest entry into each zone
    rows = pack_obstacles(obstacles)
    at0 = rr - signed_distances(np.ascontiguousarray(p0), rows)
    at1 = rr - signed_distances(np.ascontiguousarray(p1), rows)
    half = 0.5 * np.linalg.norm(p1 - p0, axis=1)[None, :]
    big = np.array([rr if isinstance(ob, Box) else ob.radius + rr for ob in obstacles])[:, None]
    sag = np.minimum(big - np.sqrt(np.maximum(big * big - half * half, 0.0)), rr)
    return float(np.max(inside - np.maximum(sag, np.maximum(at0, at1))))


__all__ = [
    "BOX",
    "CAPSULE",
    "SPHERE",
    "box_distance",
    "chord_parameters",
    "clearance_constraints",
    "pack_obstacles",
    "path_clearances",
    "segment_feet",
    "segment_gap",
    "signed_distances",
    "surface_distances",
    "swept_depth3d",
]
