"""Paths through obstacles between two states, and chords through obstacles (stress checks).

The ``pass_throughs`` and ``chord_crossings`` counters of ``vine-mujoco stress``
(:mod:`vine_mujoco.validation.stress`): a segment end's straight path between two steps
through an obstacle (:func:`passed_through`) or through the vine's own body
(:func:`self_crossed`), and a segment chord through an obstacle's body
(:func:`vine_mujoco.core.zones.chord_crossings`); among 3D obstacles
(:mod:`vine_mujoco.validation.stress3d`) :func:`passed_through3d`. Lengths in metres.
"""

from __future__ import annotations

import numpy as np

from vine_mujoco.core.geometry3d import swept_depth3d
from vine_mujoco.core.self3d import self_swept_depth3d
from vine_mujoco.core.zones import SELF_SKIP, swept_depth


def _lengths(d: np.ndarray) -> np.ndarray:
    """The lengths of the rows of ``d`` (planar: ``np.hypot``, as this module always had)."""
    return np.hypot(*d.T) if d.shape[1] == 2 else np.linalg.norm(d, axis=1)


def _at(points: np.ndarray, length: float, arcs: np.ndarray) -> np.ndarray:
    """Points of the polyline of segment ends ``points`` at the arc positions ``arcs``."""
    seg = _lengths(np.diff(points, axis=0))
    along = np.concatenate([[0.0], np.cumsum(seg)]) * (length / max(float(np.sum(seg)), 1e-300))
    return np.column_stack([np.interp(arcs, along, points[:, i]) for i in range(points.shape[1])])


def matched_ends(
    p0: np.ndarray, s0: float, p1: np.ndarray, s1: float
) -> tuple[np.ndarray, np.ndarray]:
    """The segment ends (base left out) of two states at the same arc positions, (M, D) each.

    The same ends when the two have the same points and length; else the ends of the
    shorter vine and the points of the other at their arc positions. Any dimension D.
    """
    if p0.shape == p1.shape and s0 == s1:  # the same ends
        return p0[1:], p1[1:]
    short, length = (p0, s0) if s0 <= s1 else (p1, s1)
    seg = _lengths(np.diff(short, axis=0))
    arcs = np.cumsum(seg) * (length / max(float(np.sum(seg)), 1e-300))
    return _at(p0, s0, arcs), _at(p1, s1, arcs)


def passed_through(
    p0: np.ndarray, s0: float, p1: np.ndarray, s1: float, circles: tuple, self_contact: bool
) -> bool:
    """Whether a segment end's path from ``p0`` (length ``s0``) to ``p1`` crossed an obstacle.

    ``circles``: ``(axes, reach, robot radius, length scale)``, the obstacles' safe
    zones, the vine's radius and its declared ``VineConfig.length_scale``. With
    ``self_contact``, or its own body (:func:`self_crossed`; a step that grew is
    compared on the shorter vine's ends).
    """
    axes, reach, rr, scale = circles
    if axes.shape[0] == 0 and not self_contact:
        return False
    a, b = matched_ends(p0, s0, p1, s1)  # a grown step: the shorter vine's ends
    if self_contact and self_crossed(
        np.vstack([np.zeros((1, 2)), a]), np.vstack([np.zeros((1, 2)), b]), rr
    ):
        return True
    tol = 1e-3 * scale  # 1 mm for the default vine
    return axes.shape[0] > 0 and swept_depth(a, b, axes, reach, rr) > tol


def passed_through3d(
    p0: np.ndarray,
    s0: float,
    p1: np.ndarray,
    s1: float,
    obstacles: tuple,
    robot_radius: float,
    scale: float = 1.0,
) -> bool:
    """Whether a segment end's path from ``p0`` (length ``s0``) to ``p1`` crossed an obstacle, 3D.

    :func:`passed_through` among 3D obstacles (:func:`~vine_mujoco.core.geometry3d.
    swept_depth3d` over 1 mm times ``scale``, the vine's ``VineConfig.length_scale``),
    the ends compared at the same arc positions (:func:`matched_ends`). No self-contact.
    """
    if not obstacles:
        return False
    a, b = matched_ends(p0, s0, p1, s1)
    return swept_depth3d(a, b, obstacles, robot_radius) > 1e-3 * scale


def self_passed3d(
    p0: np.ndarray, s0: float, p1: np.ndarray, s1: float, robot_radius: float, scale: float = 1.0
) -> bool:
    """Whether the 3D vine's straight move from ``p0`` (length ``s0``) to ``p1`` crossed itself.

    With self-contact: the chains (the base, then the segment ends at the same arc
    positions, :func:`matched_ends`) moved straight from one to the other pass two segments
    :data:`SELF_SKIP` or more apart through each other beyond 1 mm times ``scale``
    (:func:`~vine_mujoco.core.self3d.self_swept_depth3d`). A candidate, as the straight
    paths of :func:`passed_through3d` are: the settle's own substeps decide.
    """
    a, b = matched_ends(p0, s0, p1, s1)
    a, b = np.vstack([p0[:1], a]), np.vstack([p1[:1], b])
    return self_swept_depth3d(a, b, robot_radius) > 1e-3 * scale


def _sides(points: np.ndarray, rr: float) -> tuple[np.ndarray, np.ndarray]:
    """Each segment end's signed distance to each far segment of its own vine, and validity.

    Row j, column k: the distance from point ``j`` (the base, 0, or a segment end) to
    segment ``k`` (``points[k] -> points[k + 1]``), signed by the side it lies on; valid
    where the segment is :data:`SELF_SKIP` or more segments from the point along the body
    and the point's foot lies inside the segment (a side is defined) within ``3 r_r``.
    """
    ends = points
    a, d = points[:-1], np.diff(points, axis=0)
    rel = ends[:, None, :] - a[None, :, :]
    dd = np.maximum(np.sum(d * d, axis=1), 1e-300)
    t = np.sum(rel * d[None], axis=2) / dd[None]
    foot = rel - t[..., None] * d[None]
    cross = d[None, :, 0] * rel[..., 1] - d[None, :, 1] * rel[..., 0]
    dist = np.hypot(foot[..., 0], foot[..., 1]) * np.sign(cross)
    j = np.arange(points.shape[0])[:, None]
    k = np.arange(points.shape[0] - 1)[None, :]
    far = (k >= j + SELF_SKIP) | (k + 1 <= j - SELF_SKIP)
    return dist, far & (t > 0.0) & (t < 1.0) & (np.abs(dist) < 3.0 * rr)


def self_crossed(p0: np.ndarray, p1: np.ndarray, rr: float) -> bool:
    """Whether a point crossed its own vine's body between two states (same points).

    The points are the segment ends and the base (a far segment swept across the fixed
    base crosses it). Topological: a point near a far part of its body (within ``3 r_r``
    of one of its segments, its foot inside it) that lies on the other side of the same
    segment in the other state passed through it. Tracking pairs of ends instead fails on a coil:
    its turns slide along each other, so a pair in contact turns about itself by a large
    angle in one step, and the chord of that relative path cuts between them.
    """
    n = min(p0.shape[0], p1.shape[0])
    d0, v0 = _sides(p0[:n], rr)
    d1, v1 = _sides(p1[:n], rr)
    return bool(np.any(v0 & v1 & (d0 * d1 < 0.0)))
