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
from collections.abc import Iterable, Sequence

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.obstacles3d import (
    BasePose3D,
    Cylinder,
    SceneObstacle3D,
    check_obstacles3d,
)
from vine_mujoco.config.physical import VineConfig
from vine_mujoco.core.geometry3d import (
    pack_obstacles,
    path_clearances,
    signed_distances,
    surface_distances,
)
from vine_mujoco.core.growth import Tolerances, increment
from vine_mujoco.core.sliding import stall_bound
from vine_mujoco.core.zones import SELF_SKIP

BISECTIONS = 50
"""Bisection steps locating a first touch inside one polyline segment (2^-50 of it)."""

FOLLOW_TOL = 2e-3
"""Two settles of the same load that end with their tips within this (m, times the length
scale) reached the same equilibrium (:func:`tip_move_bound`'s continuation test)."""


def tip_move_bound(
    ds: float, dk: float, length: float, touched: bool, mu: float, scale: float = 1.0
) -> float:
    """The most a quasi-static load step may move the tip on one branch of equilibria (m).

    The free arc's bound: the growth ``ds`` plus the swing of a curvature change over the
    body ``|dk| s^2 / 2`` (``dk`` the norm of the curvature vector's change, 1/m), plus
    1 cm times ``scale`` (``VineConfig.length_scale``). A tip touching an obstacle slides
    along it at most ``ds / sin(atan(mu))`` (the growth rule stalls it beyond,
    ``mu = VineConfig.tip_friction``; unbounded when ``mu`` is 0). A settle whose tip moves
    farther may have left the branch the load's continuation follows.
    """
    if touched:  # mu = 0: a frictionless tip slides at any angle, unbounded
        grown = ds * math.sqrt(1.0 + mu * mu) / mu if mu > 0.0 else math.inf
    else:
        grown = ds
    return grown + 0.5 * dk * length**2 + 0.01 * scale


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


def swept_depth3d(
    p0: NDArray, p1: NDArray, obstacles: Sequence[SceneObstacle3D], robot_radius: float
) -> float:
    """How far the straight paths ``p0[i] -> p1[i]`` (M, 3) pass through safe zones (m; <= 0: none).

    The planar :func:`~vine_mujoco.core.zones.swept_depth` (``strict``) in 3D: each path's
    closest approach to each surface (:func:`~vine_mujoco.core.geometry3d.path_clearances`)
    measured beyond the sagitta ``R - sqrt(R^2 - c^2 / 4)`` of a chord ``c`` of the safe
    zone's round surface (``R = r_o + r_r``; a box's rounded edges, ``R = r_r``), at most
    ``robot_radius`` and none for a path longer than ``2 R``, and beyond the deeper of the
    path's ends when they already lie inside.
    """
    p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
    if not obstacles or p0.shape[0] == 0:
        return 0.0
    r = robot_radius
    half = 0.5 * np.linalg.norm(p1 - p0, axis=1)
    depth = r - path_clearances(p0, p1, obstacles)
    ends = np.maximum(r - clearances(p0, obstacles, 0.0)[0], r - clearances(p1, obstacles, 0.0)[0])
    worst = -math.inf
    for k, ob in enumerate(obstacles):
        big = ob.radius + r
        sag = np.minimum(big - np.sqrt(np.maximum(big * big - half * half, 0.0)), r)
        sag = np.where(half <= big, sag, 0.0)
        worst = max(worst, float(np.max(depth[k] - np.maximum(sag, ends[k]))))
    return worst


def body_zones(
    points: NDArray, tip: NDArray, heading: NDArray, robot_radius: float
) -> tuple[Cylinder, ...]:
    """The body's own zones for the growing tip, with self-contact: capsules about its chords.

    ``points`` (n + 1, 3), base first: each segment :data:`~vine_mujoco.core.zones.SELF_SKIP`
    or more before the tip's (``i <= n - 1 - SELF_SKIP``) as a :class:`Cylinder` of radius
    ``r_r`` along its chord (a safe radius of ``2 r_r`` about the axis), leaving out those
    wholly behind the tip (both ends more than ``2 r_r`` behind it along ``heading``): the
    growing tip cannot run into them.
    """
    pts = np.asarray(points, dtype=float)
    behind = (pts - np.asarray(tip, dtype=float)) @ np.asarray(heading, dtype=float)
    out = []
    for i in range(pts.shape[0] - 1 - SELF_SKIP):
        if behind[i] < -2.0 * robot_radius and behind[i + 1] < -2.0 * robot_radius:
            continue
        out.append(Cylinder(*pts[i].tolist(), *pts[i + 1].tolist(), robot_radius))
    return tuple(out)


class TipZones3D:
    """``GrowthModel``'s zone queries, round plan and jam test in 3D, for both spatial models.

    A model using it calls :meth:`_place`, which keeps ``vine`` (its ``VineConfig``),
    ``base``, ``obstacles`` (the checked spheres, cylinders and boxes), ``tol``
    (``Tolerances.of(vine)``), ``_zones`` (their indices), ``_reach`` (their safe radii
    ``r_o + r_r``) and ``_rows`` (:func:`~vine_mujoco.core.geometry3d.pack_obstacles`),
    and provides ``tip()``,
    ``push_heading()`` (a unit vector) and ``growth_path(ds)`` (a polyline (P, 3)).
    """

    vine: VineConfig
    base: BasePose3D
    obstacles: tuple[SceneObstacle3D, ...]
    tol: Tolerances
    _zones: NDArray[np.int64]
    _reach: NDArray[np.float64]
    _rows: NDArray[np.float64]
    self_contact: bool = False
    """With self-contact, :meth:`circles` adds the body's own zones (:func:`body_zones`)
    after the obstacles'; the model then provides ``points()`` too."""
    _with_body: tuple[tuple[SceneObstacle3D, ...], NDArray[np.float64]] | None = None
    """The obstacles and the body's zones of the last :meth:`circles`, and their rows."""
    _body_cache: tuple | None = None
    """The chain's points of the last :meth:`circles` with self-contact, and its answers
    (the same state asks twice a step: the growth rule, then its settle's continuation)."""

    def _place(
        self,
        vine: VineConfig | None,
        obstacles: Iterable[SceneObstacle3D],
        base: BasePose3D | None,
    ) -> None:
        """Check and keep ``vine``, ``base`` and ``obstacles``, and set the safe zones.

        Raises:
            ValueError: For a ``vine`` that is not a ``VineConfig``, a ``base`` that is not
                a ``BasePose3D``, or obstacles that ``check_obstacles3d`` refuses.
        """
        self.vine = vine if vine is not None else VineConfig()
        if not isinstance(self.vine, VineConfig):
            raise ValueError(f"vine must be a VineConfig, got {self.vine!r}")
        self.base = base if base is not None else BasePose3D()
        if not isinstance(self.base, BasePose3D):
            raise ValueError(f"base must be a BasePose3D, got {self.base!r}")
        r = self.vine.robot_radius
        self.obstacles = check_obstacles3d(tuple(obstacles), r, self.base)
        self.tol = Tolerances.of(self.vine)
        self._reach = np.array([ob.radius + r for ob in self.obstacles])
        self._zones = np.arange(len(self.obstacles))
        self._rows = pack_obstacles(self.obstacles)

    def circles(self) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """What the tip must not grow into: zone indices (K,) and safe radii (K,) (m).

        The obstacles', and with self-contact the body's own after them
        (:func:`body_zones`, as they lie now; the indices name them until the next call).
        """
        if not self.self_contact:
            return self._zones, self._reach
        points = self.points()
        cached = self._body_cache
        if cached is not None and np.array_equal(cached[0], points):
            self._with_body = cached[1]
            return cached[2]
        body = body_zones(points, points[-1], self.push_heading(), self.vine.robot_radius)
        both = self.obstacles + body
        self._with_body = (both, pack_obstacles(both))
        reach = np.concatenate([self._reach, [ob.radius + self.vine.robot_radius for ob in body]])
        out = (np.arange(len(both)), reach)
        self._body_cache = (points, self._with_body, out)
        return out

    def _zone_obstacles(self, zones: NDArray) -> tuple[SceneObstacle3D, ...]:
        both = self.obstacles if self._with_body is None else self._with_body[0]
        return tuple(both[int(i)] for i in zones)

    def tip_gap(self, zones: NDArray, reach: NDArray) -> float:  # noqa: ARG002 (the protocol's)
        """The least clearance of the tip from the zones (m; ``inf``: none)."""
        if len(zones) == 0:
            return math.inf
        rows = self._rows if self._with_body is None else self._with_body[1]
        gap = signed_distances(self.tip()[None], rows[np.asarray(zones)])
        return float(gap.min()) - self.vine.robot_radius

    def plan_round(
        self,
        left: float,
        zones: NDArray,
        reach: NDArray,
        friction: float,
        growth_increment: float,
        last: bool,
    ) -> tuple[bool, float, bool]:
        """One round's plan of the growth rule: ``(near, u, blocked)``.

        Not near (the tip farther than ``left`` from every zone, to ``tol.contact``): grow
        ``left``. Touching zones (within ``tol.contact``): stall if the push heading's
        projection onto the cone of admissible directions is within the friction cone;
        else slide by at most :func:`~vine_mujoco.core.growth.increment`. The growth stops
        at its first touch of another zone, along the growth path and along the straight
        slide.
        """
        r, tol = self.vine.robot_radius, self.tol
        obs = self._zone_obstacles(zones)
        tip = self.tip()
        if not obs or self.tip_gap(zones, reach) > left + tol.contact:
            return False, left, False
        touched, normals = touching(tip, obs, r, tol.contact)
        others = tuple(o for i, o in enumerate(obs) if i not in set(touched.tolist()))
        slide = None
        if touched.size:
            slide = slide_direction(self.push_heading(), normals)
            if float(np.linalg.norm(slide)) <= stall_bound(friction):
                return True, 0.0, True
        if last:
            return True, 0.0, True
        u = min(left, first_touch(self.growth_path(left), others, r))
        if slide is not None:
            u = min(u, increment(growth_increment, np.asarray(reach)[touched]))
            ray = np.array([tip, tip + u * slide / np.linalg.norm(slide)])
            u = min(u, first_touch(ray, others, r))
        if u <= tol.length_eps:
            return True, 0.0, True
        return True, u, False


def jammed3d(model: TipZones3D, friction: float) -> bool:
    """Whether the tip is wedged: touching two or more zones (to ``tol.jam``) and stalled."""
    zones, _ = model.circles()
    if zones.size < 2:
        return False
    obs = model._zone_obstacles(zones)  # noqa: SLF001 (the rule's own model)
    touched, normals = touching(model.tip(), obs, model.vine.robot_radius, model.tol.jam)
    if touched.size < 2:
        return False
    return stalls(model.push_heading(), normals, friction)


__all__ = [
    "BISECTIONS",
    "FOLLOW_TOL",
    "TipZones3D",
    "body_zones",
    "clearances",
    "first_touch",
    "jammed3d",
    "slide_direction",
    "stalls",
    "swept_depth3d",
    "tip_move_bound",
    "touching",
]
