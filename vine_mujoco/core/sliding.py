"""The tip sliding on safe zones: the cone of free directions, the stall and the slide path.

With the tip in contact with one or more zones, the growth direction is projected onto
the cone of directions that enter none of them (frictionless unilateral contacts,
:func:`slide`); the tip stalls when that projection is no longer than
``sin(atan(mu))`` (:func:`stalled`), and otherwise moves along the surface of the zone
that constrains it (:func:`slide_path`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from vine_mujoco.core.geometry import as_axes, foot_parameter


@njit(cache=True)
def slide_kernel(hx: float, hy: float, normals: NDArray) -> tuple[float, float]:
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
    return np.array(slide_kernel(float(h[0]), float(h[1]), n))


@njit(cache=True)
def normals_at(x: float, y: float, axes: NDArray, touching: NDArray) -> NDArray:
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
    return normals_at(float(tip[0]), float(tip[1]), as_axes(axes), idx)


def _push(
    tip: NDArray, heading: float, axes: NDArray, touching: tuple[int, ...]
) -> tuple[NDArray, NDArray]:
    """The normals of the zones ``touching`` at the tip and the slide direction of the push."""
    normals = _normals(tip, axes, touching)
    return normals, np.array(slide_kernel(math.cos(heading), math.sin(heading), normals))


@njit(cache=True)
def stall_bound(friction: float) -> float:
    """The longest slide direction that still stalls: ``sin(atan(mu))``."""
    return friction / math.sqrt(1.0 + friction**2)


def _stalls(moved: NDArray, friction: float) -> bool:
    return float(np.hypot(moved[0], moved[1])) <= stall_bound(friction)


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
def slide_arc(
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
    arc = slide_arc(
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
