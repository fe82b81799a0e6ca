"""The tip-growth rule's spatial pieces: touches, the slide cone, first touch, jams.

:func:`vine_mujoco.core.growth.grow_step` is the rule (free growth to first touch, sliding
or stalling, no growth past a jam, accepted increments); it asks the model for one
round's plan, and the 3D model (:class:`vine_mujoco.physics.sim3d.VineSim3D`) answers with
these functions, the planar kernels' counterparts for spheres, cylinders and boxes. What the
tip must not grow into is each obstacle's safe zone (paper Eq. 4): points whose signed
distance to the surface is below ``r_r`` (``r_o + r_r`` from a sphere's centre or a
cylinder's axis). A zone is named by its index into the obstacle tuple. Lengths in m.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.obstacles3d import SceneObstacle3D
from vine_mujoco.core.geometry3d import path_clearances, surface_distances
from vine_mujoco.core.sliding import stall_bound

BISECTIONS = 50
"""Bisection steps locating a first touch inside one polyline segment (2^-50 of it)."""


def clearances(
    points: NDArray, obstacles: Sequence[SceneObstacle3D], robot_radius: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Clearances (K, M) of ``points`` (M, 3) from each safe zone, and the outward normals.

    A clearance is the signed surface distance less ``robot_radius`` (negative: inside the
    zone); the normals (K, M, 3) are the distance's unit gradients.
    """
    dist, normal = surface_distances(points, obstacles)
    return dist - robot_radius, normal


def slide_direction(heading: NDArray, normals: NDArray) -> NDArray[np.float64]:
    """The heading projected onto the cone of directions that enter no touched zone.

    Minimises ``|d - heading|`` subject to ``d . n_k >= 0`` for every outward normal
    ``n_k`` (rows of ``normals``, (C, 3)): frictionless unilateral contacts. The cone is
    polyhedral, so its projection lies on one face: each subset of at most three normals
    is tried as the active set, and the nearest feasible candidate wins (C is the number
    of zones the tip touches, a few).
    """
    h = np.asarray(heading, dtype=float)
    normals = np.asarray(normals, dtype=float).reshape(-1, 3)
    if np.all(normals @ h >= 0.0):
        return h.copy()
    best, best_gap = np.zeros(3), math.inf
    for size in range(1, min(3, normals.shape[0]) + 1):
        for subset in itertools.combinations(range(normals.shape[0]), size):
            n = normals[list(subset)]
            gram = n @ n.T
            if abs(np.linalg.det(gram)) < 1e-12:
                continue
            lam = np.linalg.solve(gram, n @ h)
            if np.any(lam > 0.0):  # a multiplier pulling inward: not this face
                continue
            d = h - n.T @ lam
            if np.all(normals @ d >= -1e-12) and (gap := float(np.linalg.norm(d - h))) < best_gap:
                best, best_gap = d, gap
    return best


def stalls(heading: NDArray, normals: NDArray, friction: float) -> bool:
    """Whether the tip stalls: its slide direction no longer than ``sin(atan(mu))``."""
    return float(np.linalg.norm(slide_direction(heading, normals))) <= stall_bound(friction)


def first_touch(path: NDArray, obstacles: Sequence[SceneObstacle3D], robot_radius: float) -> float:
    """Arc length along the polyline ``path`` (P, 3) to where it first enters a safe zone.

    ``inf`` when it enters none. The path starts clear of ``obstacles`` (those the tip
    touches are left out by the caller); within the first segment that dips in, the
    crossing is found by bisection (:data:`BISECTIONS`).
    """
    path = np.asarray(path, dtype=float)
    if path.shape[0] < 2 or not obstacles:
        return math.inf
    a, b = path[:-1], path[1:]
    low = path_clearances(a, b, obstacles).min(axis=0) - robot_radius
    hit = np.flatnonzero(low < 0.0)
    if hit.size == 0:
        return math.inf
    i = int(hit[0])
    before = float(np.sum(np.linalg.norm(b[:i] - a[:i], axis=1)))
    lo, hi = 0.0, 1.0  # the fraction of segment i: clear at lo, a dip by hi
    for _ in range(BISECTIONS):
        mid = 0.5 * (lo + hi)
        end = a[i] + mid * (b[i] - a[i])
        if path_clearances(a[i][None], end[None], obstacles).min() - robot_radius < 0.0:
            hi = mid
        else:
            lo = mid
    return before + lo * float(np.linalg.norm(b[i] - a[i]))


def touching(
    tip: NDArray, obstacles: Sequence[SceneObstacle3D], robot_radius: float, tol: float
) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """The zones the tip touches (clearance at most ``tol``) and their outward normals (C, 3)."""
    if not obstacles:
        return np.zeros(0, dtype=np.int64), np.zeros((0, 3))
    gap, normal = clearances(np.asarray(tip, dtype=float)[None], obstacles, robot_radius)
    near = np.flatnonzero(gap[:, 0] <= tol)
    return near, normal[near, 0]


__all__ = [
    "BISECTIONS",
    "clearances",
    "first_touch",
    "slide_direction",
    "stalls",
    "touching",
]
