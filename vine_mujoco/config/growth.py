"""Growth that can be blocked: the tip-growth rule both models follow.

The paper's interaction model (Eq. 3-4) gives the vine's shape at a given length; it has
no answer for growth into a blocked space. A tip-everting vine grows at its tip only: the
tip advances along its heading, and the laid body does not move with it. When the
growing tip meets an obstacle it either slides along the surface (the body deflects as
the equilibrium dictates) or stalls (it cannot advance; the body does not pass through
and does not buckle). This module is that rule, in one place, for both models
(:class:`vine_mujoco.physics.sim.VineSim` and :class:`vine_mujoco.reference.vine.AnalyticVine`
implement :class:`GrowthModel`):

1. **Free growth to first touch.** The tip's growth path (the tip segment lengthened
   along its heading, new segments at the target curvature) is followed until it would
   first touch a safe circle (radius ``r_o + r_r``, Eq. 4); the vine grows that far
   exactly, then steers and settles (the whole step, when nothing is touched).
2. **Sliding or stalling.** With the tip in contact (within :data:`CONTACT_TOL` of one or
   more safe circles), the growth direction is projected onto the cone of directions
   that do not enter any of them (frictionless unilateral contacts). The tip stalls when
   that projection is no longer than ``sin(atan(mu))``, ``mu`` =
   :attr:`VineConfig.tip_friction`: for one contact, when the heading lies within the
   friction cone (``tan(theta) <= mu``, theta the angle between the heading and the
   inward normal); a gap narrower than the vine always stalls it, since no direction
   that advances along the heading enters neither circle. Otherwise it slides: the
   vine grows by at most :func:`increment` more and settles, and this repeats.
3. **No growth past a jam.** A sliding increment that leaves the tip wedged (touching
   two or more zones and stalled there, :func:`jammed`) is cut to the least growth that
   jams it: past that the tip cannot advance, and the growth would go into the body.
4. The length actually grown is the state; ``blocked`` says that growth was cut short.

What the tip must not grow into are *safe zones*: capsules given by a centre line
``(x1, y1, x2, y2)`` and a safe radius (``axes`` (K, 4) and ``reach`` (K,), see
:func:`vine_mujoco.config.physical.safe_zones`). A circle's centre line is its centre
twice (a zone of zero length, handled by the circle's exact formulas); a wall's is its
centre line. Distances are to the centre line, less the safe radius.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numba import njit
from numpy.typing import NDArray

CONTACT_TOL = 1e-3
"""A tip within this distance (m) of a safe circle touches it (resting contacts sit
within about 0.2 mm of the surface on MuJoCo, at it on the analytic model)."""
LENGTH_EPS = 1e-9
"""Growth shorter than this (m) is none."""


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
def _distances(points: NDArray, axes: NDArray, out: NDArray) -> None:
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
    _distances(np.asarray(points, dtype=float), np.asarray(axes, dtype=float), out)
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


def _round(axis: NDArray[np.float64]) -> bool:
    """Whether a zone is a circle (its centre line of zero length)."""
    return bool(axis[0] == axis[2] and axis[1] == axis[3])


class GrowthModel(Protocol):
    """What the growth rule needs of a model (both backends provide it)."""

    @property
    def length(self) -> float:
        """Current length (m)."""

    def tip(self) -> NDArray[np.float64]:
        """Tip position (x, y), m."""

    def tip_heading(self) -> float:
        """Heading of the tip (rad from +x)."""

    def push_heading(self) -> float:
        """Heading the growing tip pushes along, for the stall and the slide (rad from +x).

        The continuum's tangent at the tip, on both models.
        """

    def growth_path(self, ds: float) -> NDArray[np.float64]:
        """Points the tip passes growing ``ds`` with the body as it is (a polyline).

        From the tip on, of arc length ``ds``.
        """

    def grow(self, ds: float) -> None:
        """Lengthen by ``ds`` at the tip (no settle)."""

    def steer(self, dkappa: float) -> None:
        """Change the target curvature (no settle)."""

    def settle(self) -> SettleInfo:
        """Reach the equilibrium."""

    def points(self) -> NDArray[np.float64]:
        """Segment ends, base first (m)."""

    def circles(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """What the tip must not grow into: safe zones' centre lines (K, 4), safe radii (K,)."""

    def tip_gap(self, axes: NDArray[np.float64], reach: NDArray[np.float64]) -> float:
        """The least distance from the tip to a zone's surface (m; ``inf``: none)."""

    def penetration(self) -> float:
        """The deepest a segment end lies inside what it must not enter (m; <= 0: none)."""

    def plan_round(
        self,
        left: float,
        axes: NDArray[np.float64],
        reach: NDArray[np.float64],
        friction: float,
        growth_increment: float,
        last: bool,
    ) -> tuple[bool, float, bool]:
        """One round's plan of the growth rule: ``(near, u, blocked)`` (:class:`SafeZones`)."""

    def advance(
        self, u: float, dkappa: float, steer: bool, measure: bool
    ) -> tuple[SettleInfo, float]:
        """Grow by ``u``, steer, settle; and the depth reached (:class:`SafeZones`)."""

    def get_state(self) -> object:
        """A state to :meth:`set_state`."""

    def set_state(self, state: object) -> None:
        """Return to a :meth:`get_state`."""


@dataclass(frozen=True)
class SettleInfo:
    """What one quasi-static settle did."""

    substeps: int
    """Settling substeps taken (MuJoCo steps; 0 on the analytic model)."""
    converged: bool
    """Whether it converged: MuJoCo within ``SimConfig.max_substeps``, the optimiser by
    its own test."""


@dataclass(frozen=True)
class GrowthStep:
    """What one control step's growth did."""

    grown: float
    """Length actually grown (m), at most the requested ``ds``."""
    blocked: bool
    """Whether growth was cut short (the tip stalled against an obstacle)."""
    substeps: int
    """Settling substeps spent, over every settle of the step (MuJoCo; 0 analytic)."""
    converged: bool
    """Whether every settle of the step converged."""
    settles: int
    """Settles the step took (1 when the tip touched nothing)."""


@njit(cache=True)
def increment(growth_increment: float, reach: NDArray[np.float64]) -> float:
    """Most length grown between two settles while the tip slides on an obstacle (m).

    ``growth_increment``, and at most a quarter of the smallest safe radius ``reach`` of
    the zones the tip slides on: the tip then never goes past the near half of a circle
    (or of a wall's round end) it slides on before the settle; the zones it does not
    touch bound the increment by its first touch of them instead.
    """
    if reach.size == 0:
        return growth_increment
    return min(growth_increment, 0.25 * np.min(reach))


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
def _first_touch(path: NDArray, axes: NDArray, reach: NDArray, use: NDArray) -> float:
    """:func:`first_touch` over the zones with ``use`` set (compiled)."""
    total = 0.0
    for j in range(path.shape[0] - 1):
        total += math.hypot(path[j + 1, 0] - path[j, 0], path[j + 1, 1] - path[j, 1])
    near = np.zeros(axes.shape[0], dtype=np.bool_)
    start = np.empty((1, axes.shape[0]))
    _distances(path[:1], axes, start)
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
        _first_touch(np.asarray(path, dtype=float), axes, np.asarray(reach, dtype=float), use)
    )


@njit(cache=True)
def _slide(hx: float, hy: float, normals: NDArray) -> tuple[float, float]:
    """:func:`slide` of the heading ``(hx, hy)`` (compiled)."""
    m = normals.shape[0]
    inside = True
    for i in range(m):
        if normals[i, 0] * hx + normals[i, 1] * hy < 0.0:
            inside = False
    if inside:
        return hx, hy
    bx, by = 0.0, 0.0  # the cone's apex: always feasible
    best_gap = hx * hx + hy * hy
    for i in range(m):
        nx, ny = normals[i, 0], normals[i, 1]
        along = hx * nx + hy * ny
        cx, cy = hx - along * nx, hy - along * ny
        ok = True
        for j in range(m):
            if normals[j, 0] * cx + normals[j, 1] * cy < -1e-12:
                ok = False
        if ok:
            gap = (cx - hx) * (cx - hx) + (cy - hy) * (cy - hy)
            if gap < best_gap:
                bx, by, best_gap = cx, cy, gap
    return bx, by


def slide(heading: NDArray[np.float64], normals: NDArray[np.float64]) -> NDArray[np.float64]:
    """Projection of the unit ``heading`` onto ``{d : d . n_i >= 0}`` (outward ``normals``).

    The direction a frictionless tip pushed along ``heading`` can move in, scaled by how
    much of the push it keeps (the closest point of the cone, found exactly in 2-D).
    """
    h = np.asarray(heading, dtype=float)
    n = np.asarray(normals, dtype=float).reshape(-1, 2)
    return np.array(_slide(float(h[0]), float(h[1]), n))


@njit(cache=True)
def _normals_at(x: float, y: float, axes: NDArray, touching: NDArray) -> NDArray:
    """Outward unit normals at the tip ``(x, y)`` of the zones ``touching`` (indices)."""
    out = np.empty((touching.size, 2))
    for i in range(touching.size):
        k = touching[i]
        t = foot_parameter(x, y, axes[k, 0], axes[k, 1], axes[k, 2], axes[k, 3])
        rx = x - (axes[k, 0] + t * (axes[k, 2] - axes[k, 0]))
        ry = y - (axes[k, 1] + t * (axes[k, 3] - axes[k, 1]))
        norm = max(math.hypot(rx, ry), 1e-300)
        out[i, 0], out[i, 1] = rx / norm, ry / norm
    return out


def _normals(tip: NDArray, axes: NDArray, touching: tuple[int, ...]) -> NDArray:
    """Outward unit normals at the tip of the zones ``touching``."""
    tip = np.asarray(tip, dtype=float)
    idx = np.asarray(touching, dtype=np.int64).reshape(-1)
    return _normals_at(float(tip[0]), float(tip[1]), as_axes(axes), idx)


def _push(
    tip: NDArray, heading: float, axes: NDArray, touching: tuple[int, ...]
) -> tuple[NDArray, NDArray]:
    """The normals of the zones ``touching`` at the tip and the slide direction of the push."""
    normals = _normals(tip, axes, touching)
    return normals, np.array(_slide(math.cos(heading), math.sin(heading), normals))


@njit(cache=True)
def _stall_bound(friction: float) -> float:
    """The longest slide direction that still stalls: ``sin(atan(mu))``."""
    return friction / math.sqrt(1.0 + friction**2)


def _stalls(moved: NDArray, friction: float) -> bool:
    return float(np.hypot(moved[0], moved[1])) <= _stall_bound(friction)


def stalled(
    tip: NDArray[np.float64],
    heading: float,
    axes: NDArray[np.float64],
    friction: float,
    touching: tuple[int, ...],
) -> bool:
    """Whether the tip touching the zones ``touching`` stalls (see the module docstring)."""
    if not touching:
        return False
    return _stalls(_push(tip, heading, axes, touching)[1], friction)


@njit(cache=True)
def _boundary(axis: NDArray, r: float, sigma: NDArray) -> NDArray:
    """Points at arc positions ``sigma`` counterclockwise round a wall's capsule.

    From ``c0 - r n`` (``n`` the wall's left normal): along the right side to ``c1``,
    round the cap at ``c1``, back along the left side, round the cap at ``c0``.
    """
    c0x, c0y, c1x, c1y = axis[0], axis[1], axis[2], axis[3]
    length = math.hypot(c1x - c0x, c1y - c0y)
    ex, ey = (c1x - c0x) / length, (c1y - c0y) / length
    nx, ny = -ey, ex
    cap = math.pi * r
    perimeter = 2.0 * (length + cap)
    out = np.empty((sigma.size, 2))
    a_right, a_left = math.atan2(-ny, -nx), math.atan2(ny, nx)
    for i in range(sigma.size):
        sg = sigma[i] % perimeter
        if sg < length:
            out[i, 0], out[i, 1] = c0x - r * nx + sg * ex, c0y - r * ny + sg * ey
        elif sg < length + cap:
            th = a_right + (sg - length) / r
            out[i, 0], out[i, 1] = c1x + r * math.cos(th), c1y + r * math.sin(th)
        elif sg < 2.0 * length + cap:
            along = sg - length - cap
            out[i, 0], out[i, 1] = c1x + r * nx - along * ex, c1y + r * ny - along * ey
        else:
            th = a_left + (sg - 2.0 * length - cap) / r
            out[i, 0], out[i, 1] = c0x + r * math.cos(th), c0y + r * math.sin(th)
    return out


@njit(cache=True)
def _boundary_position(axis: NDArray, r: float, px: float, py: float) -> float:
    """Arc position (:func:`_boundary`) of the foot of ``(px, py)`` on a wall's capsule."""
    c0x, c0y, c1x, c1y = axis[0], axis[1], axis[2], axis[3]
    length = math.hypot(c1x - c0x, c1y - c0y)
    ex, ey = (c1x - c0x) / length, (c1y - c0y) / length
    nx, ny = -ey, ex
    t = min(max(((px - c0x) * ex + (py - c0y) * ey) / length, 0.0), 1.0)
    rx, ry = px - (c0x + t * length * ex), py - (c0y + t * length * ey)
    cap = math.pi * r
    if 0.0 < t < 1.0:
        return t * length if rx * nx + ry * ny < 0.0 else length + cap + (1.0 - t) * length
    th = math.atan2(ry, rx)
    if t >= 1.0:
        turn = (th - math.atan2(-ny, -nx)) % (2.0 * math.pi)
        return length + r * min(turn, math.pi)
    turn = (th - math.atan2(ny, nx)) % (2.0 * math.pi)
    return 2.0 * length + cap + r * min(turn, math.pi)


@njit(cache=True)
def _spaced(length: float, pieces: int) -> NDArray:
    """``np.linspace(0, length, pieces + 1)``, as numpy computes it."""
    out = np.arange(pieces + 1) * (length / pieces)
    out[pieces] = length
    return out


@njit(cache=True)
def _slide_arc(
    x: float,
    y: float,
    axes: NDArray,
    reach: NDArray,
    touching: NDArray,
    normals: NDArray,
    dx: float,
    dy: float,
    length: float,
) -> NDArray:
    """:func:`slide_path` (compiled): an empty (0, 2) array where it is ``None``."""
    i = -1
    for j in range(touching.size):
        if abs(dx * normals[j, 0] + dy * normals[j, 1]) < 1e-9:
            i = j
            break
    if i < 0 or dx * dx + dy * dy == 0.0:
        return np.empty((0, 2))
    k = touching[i]
    nx, ny = normals[i, 0], normals[i, 1]
    sign = 1.0 if nx * dy - ny * dx > 0.0 else -1.0  # counterclockwise or not
    pieces = max(1, math.ceil(length / 0.005))
    if not (axes[k, 0] == axes[k, 2] and axes[k, 1] == axes[k, 3]):
        s0 = _boundary_position(axes[k], reach[k], x, y)
        return _boundary(axes[k], reach[k], s0 + sign * _spaced(length, pieces))
    angles = math.atan2(ny, nx) + sign * _spaced(length / reach[k], pieces)
    out = np.empty((pieces + 1, 2))
    for j in range(pieces + 1):
        out[j, 0] = axes[k, 0] + reach[k] * math.cos(angles[j])
        out[j, 1] = axes[k, 1] + reach[k] * math.sin(angles[j])
    return out


def slide_path(
    tip: NDArray[np.float64],
    heading: float,
    axes: NDArray[np.float64],
    reach: NDArray[np.float64],
    touching: tuple[int, ...],
    length: float,
    push: tuple[NDArray, NDArray] | None = None,
) -> NDArray[np.float64] | None:
    """Where the tip sliding on the zones ``touching`` goes over ``length`` (m).

    Along the surface of the zone that constrains the slide (:func:`slide`), from the
    tip's foot on it, as chords of at most 5 mm (a circle's arc; a wall's sides and
    round ends); ``None`` when no zone constrains it (the tip then moves along its own
    growth path). ``push``: the normals and slide direction, if already computed.
    """
    axes = as_axes(axes)
    normals, d = _push(tip, heading, axes, touching) if push is None else push
    tip = np.asarray(tip, dtype=float)
    arc = _slide_arc(
        float(tip[0]),
        float(tip[1]),
        axes,
        np.asarray(reach, dtype=float),
        np.asarray(touching, dtype=np.int64).reshape(-1),
        np.asarray(normals, dtype=float).reshape(-1, 2),
        float(d[0]),
        float(d[1]),
        float(length),
    )
    return None if arc.shape[0] == 0 else arc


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
def _deepest(points: NDArray, axes: NDArray, reach: NDArray) -> float:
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


@njit(cache=True)
def _plan_round(
    x: float,
    y: float,
    heading: float,
    path: NDArray,
    axes: NDArray,
    reach: NDArray,
    left: float,
    friction: float,
    growth_increment: float,
    last: bool,
) -> tuple[float, bool]:
    """One round of :func:`grow_step` with the tip at ``(x, y)`` near a zone (compiled).

    ``path``: the tip's growth path over ``left``; ``last``: the round limit is reached.
    Returns ``(u, blocked)``: the length to grow (0 when blocked) and whether the tip
    stalls.
    """
    n = axes.shape[0]
    use = np.ones(n, dtype=np.bool_)
    count = 0
    for k in range(n):
        gap = point_segment(x, y, axes[k, 0], axes[k, 1], axes[k, 2], axes[k, 3]) - reach[k]
        if gap <= CONTACT_TOL:
            use[k] = False
            count += 1
    touching = np.empty(count, dtype=np.int64)
    j = 0
    for k in range(n):
        if not use[k]:
            touching[j] = k
            j += 1
    dx = dy = 0.0
    normals = np.empty((0, 2))
    if count:
        normals = _normals_at(x, y, axes, touching)
        dx, dy = _slide(math.cos(heading), math.sin(heading), normals)
        if math.hypot(dx, dy) <= _stall_bound(friction):
            return 0.0, True
    if last:
        return 0.0, True
    u = left
    if path.shape[0] >= 2:
        u = min(u, _first_touch(path, axes, reach, use))
    if count:  # sliding: a bounded increment, to where it meets another
        u = min(u, increment(growth_increment, reach[touching]))
        arc = _slide_arc(x, y, axes, reach, touching, normals, dx, dy, u)
        if arc.shape[0] >= 2:
            u = min(u, _first_touch(arc, axes, reach, use))
    if u <= LENGTH_EPS:
        return 0.0, True
    return u, False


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
        if _round(axes[k]):
            c = axes[k, :2]
            t = np.clip(np.sum((c - a) * ab, axis=1) / denom, 0.0, 1.0)
            dist = np.hypot(*(a + t[:, None] * ab - c).T)
        else:
            dist = segment_distance(a, b, axes[k])
        if np.any(dist < reach[k] - 1e-9):
            return k
    return None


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


def deepest(points: NDArray, axes: NDArray, reach: NDArray) -> float:
    """The deepest any of ``points`` lies inside a safe zone (m; <= 0 when none does)."""
    axes = as_axes(axes)
    if axes.shape[0] == 0 or points.shape[0] == 0:
        return -math.inf
    return float(_deepest(np.asarray(points, dtype=float), axes, np.asarray(reach, dtype=float)))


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
        if _round(axes[k]):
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


class SafeZones:
    """``GrowthModel.circles`` and ``GrowthModel.penetration``, once for both models.

    A model using it holds ``_axes`` and ``_reach`` (its obstacles' safe zones,
    :func:`vine_mujoco.config.physical.safe_zones`), ``vine`` (its ``VineConfig``) and
    ``self_contact``, and provides ``points()`` and ``push_heading()``.
    """

    _axes: NDArray[np.float64]
    _reach: NDArray[np.float64]

    def circles(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """What the tip must not grow into: centre lines (K, 4) and safe radii (K,).

        The obstacles' safe zones, and with self-contact the body's own circles after
        them (:func:`body_circles`).
        """
        if not self.self_contact:
            return self._axes, self._reach
        c, r = body_circles(self.points(), self.push_heading(), self.vine.robot_radius)
        return np.vstack([self._axes, c]), np.concatenate([self._reach, r])

    def tip_gap(self, axes: NDArray[np.float64], reach: NDArray[np.float64]) -> float:
        """The least distance from the tip to a zone's surface (:func:`nearest_gap`)."""
        x, y = self.tip().tolist()
        return nearest_gap(x, y, axes, reach)

    def penetration(self) -> float:
        """The deepest a segment end lies in an obstacle (m; <= 0: none).

        With self-contact, or in the sphere of another point of the chain (the base's
        included; :func:`self_depth`).
        """
        points = self.points()
        depth = _deepest(points[1:], self._axes, self._reach) if self._reach.size else -math.inf
        if self.self_contact:
            depth = max(depth, self_depth(points, self.vine.robot_radius))
        return depth

    def plan_round(
        self,
        left: float,
        axes: NDArray[np.float64],
        reach: NDArray[np.float64],
        friction: float,
        growth_increment: float,
        last: bool,
    ) -> tuple[bool, float, bool]:
        """One round's plan of :func:`grow_step` for growing by ``left`` among ``axes``.

        ``near`` is whether the growth may meet a zone (the tip lies within ``left`` of
        one, to :data:`CONTACT_TOL`); then ``(u, blocked)`` are those of
        :func:`_plan_round` on the tip, its push heading and its growth path, else
        ``(left, False)``. (The MuJoCo model runs the same in one compiled call.)
        """
        x, y = self.tip().tolist()
        if nearest_gap(x, y, axes, reach) > left + CONTACT_TOL:
            return False, left, False
        heading, path = self.push_heading(), self.growth_path(left)
        u, blocked = _plan_round(
            x, y, heading, path, axes, reach, left, friction, growth_increment, last
        )
        return True, u, blocked

    def advance(
        self, u: float, dkappa: float, steer: bool, measure: bool
    ) -> tuple[SettleInfo, float]:
        """One settle of :func:`grow_step`: grow by ``u``, steer by ``dkappa``, settle.

        Grows only when ``u`` is above :data:`LENGTH_EPS`, steers only when ``steer``.
        Returns the settle's :class:`SettleInfo` and, when ``measure`` and the settle
        converged, :meth:`penetration` (else NaN). (The MuJoCo model runs the same in one
        compiled call.)
        """
        if u > LENGTH_EPS:
            self.grow(u)
        if steer:
            self.steer(dkappa)
        info = self.settle()
        return info, self.penetration() if measure and info.converged else math.nan


ACCEPT_DEPTH = 5e-4
"""A sliding increment whose settle leaves a segment end deeper than this inside an
obstacle (m), or does not converge, is undone and tried at half the length. (Accepting
instead any increment no deeper than the vine rested before it, for soft contacts
squeezed in a wedge, left the same 1,414 blocked steps and the same tip disagreement in
the 1,000-episode stress run, and one end 1.04 mm deep: not taken. Raising this bound to
0.8 mm left the 99th-percentile disagreement of ``vine-mujoco stress --episodes 150
--obstacles 1-6 --seed 11`` at 7.1 mm, as at this bound, with one end 0.96 mm deep: not
taken either.)"""
SLIDE_TRIES = 4
"""Tries of a sliding increment (each half the last) before the tip counts as stalled."""
JAM_TOL = 1e-5
"""A tip this close to two or more zones (m; or inside them) that stalls there is jammed
(:func:`jammed`)."""
JAM_LENGTH = 2e-6
"""How closely (m) :func:`grow_step` finds the least growth that jams the tip."""


def jammed(model: GrowthModel, friction: float) -> bool:
    """Whether the tip is wedged: touching two or more zones (to :data:`JAM_TOL`), stalled.

    In a wedge (a gap narrower than the vine, a circle against a wall) the tip cannot
    advance whatever the length grown: growth past the point where it first jams would
    go into the body (the analytic model, whose constraints are exact, bows it; MuJoCo's
    soft contacts squeeze it into the zones).
    """
    axes, reach = model.circles()
    if reach.size < 2:  # one zone never jams the tip (the paper's scenes: no cost)
        return False
    tip = model.tip()
    touching = tuple(np.flatnonzero(axis_distance(tip[None], axes)[0] - reach <= JAM_TOL).tolist())
    if len(touching) < 2:
        return False
    return stalled(tip, model.push_heading(), axes, friction, touching)


def grow_step(
    model: GrowthModel,
    ds: float,
    dkappa: float,
    friction: float,
    growth_increment: float,
) -> GrowthStep:
    """One control step of ``model``: grow by up to ``ds``, steer by ``dkappa``, settle.

    Implements the rule of the module docstring: what the tip must not grow into is
    :meth:`GrowthModel.circles`, asked again after every settle; ``friction`` is the
    tip's friction coefficient; ``growth_increment`` the most length grown between
    settles while the tip slides (capped by :func:`increment`).
    """
    start = model.length
    target = start + ds
    axes, reach = model.circles()
    if ds <= LENGTH_EPS or model.tip_gap(axes, reach) > ds + CONTACT_TOL:
        # the growth cannot meet an obstacle: one grow, steer and settle
        info = model.advance(ds, dkappa, True, False)[0]
        return GrowthStep(ds, False, info.substeps, info.converged, 1)
    limit = 8 + 4 * math.ceil(ds / increment(growth_increment, reach))
    substeps, converged, settles, blocked = 0, True, 0, False

    def run(u: float, steer: bool, measure: bool = False) -> tuple[SettleInfo, float]:
        """Grow by ``u``, steer (the step's first settle only), settle; count it."""
        nonlocal substeps, settles
        info, depth = model.advance(u, dkappa, steer, measure)
        settles += 1
        substeps += info.substeps
        return info, depth

    for rounds in range(limit + 1):
        first = rounds == 0
        left = target - model.length
        if not first and (blocked or left <= LENGTH_EPS):
            break
        u, state = left, None
        if left > LENGTH_EPS:
            if not first:
                axes, reach = model.circles()
            near, u, blocked = model.plan_round(
                left, axes, reach, friction, growth_increment, rounds == limit
            )
            if near:  # the growth may meet a zone
                if not blocked:
                    state = model.get_state()
                if blocked and not first:
                    break
        if state is None:  # no growth, or none that can meet an obstacle: one settle
            converged = run(u, first)[0].converged and converged
            continue
        # Growth among obstacles: accepted only if the settle resolves it (converged, no
        # segment end inside an obstacle); else undone and tried at half the length.
        for _ in range(SLIDE_TRIES):
            info, depth = run(u, first, True)
            if info.converged and depth <= ACCEPT_DEPTH:
                break
            model.set_state(state)
            u *= 0.5
        else:  # the tip stalls where it was; the step's steering still happens
            blocked = True
            if first:
                converged = run(0.0, True)[0].converged and converged
            continue
        if u > JAM_LENGTH and jammed(model, friction):
            # wedged: grow only as far as the tip first jams (halving to JAM_LENGTH)
            lo, hi = 0.0, u
            while hi - lo > JAM_LENGTH:
                mid = 0.5 * (lo + hi)
                model.set_state(state)
                info, depth = run(mid, first, True)
                if info.converged and depth <= ACCEPT_DEPTH and jammed(model, friction):
                    hi = mid
                else:
                    lo = mid
            model.set_state(state)
            run(hi, first, True)
    grown = model.length - start if blocked else ds  # ds itself when all of it grew
    return GrowthStep(grown, blocked, substeps, converged, settles)


__all__ = [
    "CONTACT_TOL",
    "SELF_SKIP",
    "as_axes",
    "jammed",
    "axis_distance",
    "axis_points",
    "body_circles",
    "check_start_clear",
    "self_depth",
    "self_swept_depth",
    "GrowthModel",
    "GrowthStep",
    "SafeZones",
    "SettleInfo",
    "deepest",
    "polyline_clash",
    "nearest_surfaces",
    "ray_ranges",
    "segment_distance",
    "segment_segment",
    "first_touch",
    "nearest_foot",
    "nearest_gap",
    "grow_step",
    "increment",
    "slide",
    "slide_path",
    "stalled",
    "swept_depth",
]
