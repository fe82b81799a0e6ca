"""Obstacles in space (spheres, cylinders, boxes), the 3D base pose, and their checks.

The spatial counterpart of :mod:`vine_mujoco.config.obstacles`. Every quantity is in SI
units (m, rad) and in the world frame. The vine's own frame has its base at the origin,
heading +x, its first bending direction +y and its second +z (``phi = 0`` and ``phi =
pi/2`` of paper Eq. 1-2, :mod:`vine_mujoco.reference.kinematics3d`); a
:class:`BasePose3D` places it in the world. Invalid values raise a one-line
``ValueError`` naming the field and its range; nothing is clamped.

The vine keeps its segment ends ``r_o + r_r`` from every obstacle (paper Eq. 4): from a
sphere's centre, from a cylinder's axis segment, and ``r_r`` from a box's surface (the
box itself is the body, ``r_o = 0``). :meth:`surface_distance` gives the signed distance
of one point to an obstacle's surface (negative inside); the array forms and their
gradients are :mod:`vine_mujoco.core.geometry3d`'s.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.checks import check_finite, check_positive
from vine_mujoco.config.obstacles import MIN_OBSTACLE_SIZE, WORLD_BOUND, Obstacle, Wall


def _finite(obj: object, kind: str, names: Sequence[str]) -> None:
    for name in names:
        object.__setattr__(obj, name, check_finite(f"{kind} {name}", getattr(obj, name)))


def _size(obj: object, kind: str, name: str) -> None:
    value = check_positive(f"{kind} {name}", getattr(obj, name))
    if value < MIN_OBSTACLE_SIZE:
        raise ValueError(f"{kind} {name} must be >= {MIN_OBSTACLE_SIZE:g} m, got {value!r}")
    object.__setattr__(obj, name, value)


def _point_segment(p: Sequence[float], a: Sequence[float], b: Sequence[float]) -> float:
    """Distance (m) of the point ``p`` to the segment ``a -> b`` (3D; ``a == b``: a point)."""
    d = [b[i] - a[i] for i in range(3)]
    dd = sum(x * x for x in d)
    t = 0.0 if dd == 0.0 else sum((p[i] - a[i]) * d[i] for i in range(3)) / dd
    t = min(max(t, 0.0), 1.0)
    return math.dist(p, [a[i] + t * d[i] for i in range(3)])


@dataclass(frozen=True)
class Sphere:
    """A ball of radius ``r`` about ``(x, y, z)``."""

    x: float
    """Centre x (m)."""
    y: float
    """Centre y (m)."""
    z: float
    """Centre z (m)."""
    r: float
    """Radius r_o (m), >= 1e-4 (:data:`~vine_mujoco.config.obstacles.MIN_OBSTACLE_SIZE`)."""

    def __post_init__(self) -> None:
        _finite(self, "sphere", ("x", "y", "z"))
        _size(self, "sphere", "r")

    @property
    def radius(self) -> float:
        """r_o (m): the distance of the surface from the centre."""
        return self.r

    @property
    def axis(self) -> tuple[float, ...]:
        """The centre twice ``(x, y, z, x, y, z)``: a capsule's axis of length 0 (m)."""
        return (self.x, self.y, self.z, self.x, self.y, self.z)

    def surface_distance(self, p: Sequence[float]) -> float:
        """Signed distance (m) of the point ``p`` to the surface, negative inside."""
        return math.dist(p, (self.x, self.y, self.z)) - self.r


@dataclass(frozen=True)
class Cylinder:
    """A cylinder of radius ``r`` about the segment (x1, y1, z1) -> (x2, y2, z2), round ends.

    Every point within ``r`` of the axis segment: a capsule (its ends are half balls), so
    that its distance is a point-segment distance, smooth everywhere outside it. The axis
    may point anywhere; a vertical post (``x1 == x2``, ``y1 == y2``) is the common case,
    and one that reaches past the vine on both sides of its plane acts as the planar
    package's circle.
    """

    x1: float
    """First end of the axis, x (m)."""
    y1: float
    """First end of the axis, y (m)."""
    z1: float
    """First end of the axis, z (m)."""
    x2: float
    """Second end of the axis, x (m)."""
    y2: float
    """Second end of the axis, y (m)."""
    z2: float
    """Second end of the axis, z (m)."""
    r: float
    """Radius r_o (m), >= 1e-4."""

    def __post_init__(self) -> None:
        _finite(self, "cylinder", ("x1", "y1", "z1", "x2", "y2", "z2"))
        _size(self, "cylinder", "r")
        if self.axis[:3] == self.axis[3:]:
            raise ValueError(
                f"cylinder ends must differ (a cylinder of length 0 is a sphere: use sphere), "
                f"got {self.axis[:3]} twice"
            )

    @property
    def radius(self) -> float:
        """r_o (m): the distance of the surface from the axis segment."""
        return self.r

    @property
    def axis(self) -> tuple[float, ...]:
        """The axis segment ``(x1, y1, z1, x2, y2, z2)`` (m)."""
        return (self.x1, self.y1, self.z1, self.x2, self.y2, self.z2)

    @property
    def length(self) -> float:
        """Length of the axis segment (m)."""
        return math.dist(self.axis[:3], self.axis[3:])

    def surface_distance(self, p: Sequence[float]) -> float:
        """Signed distance (m) of the point ``p`` to the surface, negative inside."""
        return _point_segment(p, self.axis[:3], self.axis[3:]) - self.r


@dataclass(frozen=True)
class Box:
    """A box of half-sizes (hx, hy, hz) about (cx, cy, cz), turned by ``yaw`` about +z.

    Its faces are flat and its edges sharp: the vine keeps ``r_r`` from its surface.
    """

    cx: float
    """Centre x (m)."""
    cy: float
    """Centre y (m)."""
    cz: float
    """Centre z (m)."""
    hx: float
    """Half-size along the box's own x axis (m), >= 1e-4."""
    hy: float
    """Half-size along the box's own y axis (m), >= 1e-4."""
    hz: float
    """Half-size along z (m), >= 1e-4."""
    yaw: float = 0.0
    """Rotation of the box's x axis from the world's +x toward +y (rad), finite."""

    def __post_init__(self) -> None:
        _finite(self, "box", ("cx", "cy", "cz", "yaw"))
        for name in ("hx", "hy", "hz"):
            _size(self, "box", name)

    @property
    def radius(self) -> float:
        """r_o of Eq. 4 for a box: 0 (the box itself is the body), m."""
        return 0.0

    @property
    def center(self) -> tuple[float, float, float]:
        """The centre (m)."""
        return (self.cx, self.cy, self.cz)

    @property
    def half(self) -> tuple[float, float, float]:
        """The half-sizes (m)."""
        return (self.hx, self.hy, self.hz)

    def surface_distance(self, p: Sequence[float]) -> float:
        """Signed distance (m) of the point ``p`` to the surface, negative inside."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        dx, dy, dz = p[0] - self.cx, p[1] - self.cy, p[2] - self.cz
        local = (c * dx + s * dy, -s * dx + c * dy, dz)
        d = [abs(v) - h for v, h in zip(local, self.half, strict=True)]
        outside = math.sqrt(sum(max(v, 0.0) ** 2 for v in d))
        return outside + min(max(d), 0.0)


SceneObstacle3D = Sphere | Cylinder | Box
"""One obstacle of a 3D scene."""

PLANAR_FORMS = {
    Obstacle: "a circle is a planar entry; in a 3D scene write it as a vertical cylinder, "
    "cylinder: [x, y, z1, x, y, z2, r]",
    Wall: "a wall is a planar entry; in a 3D scene write it as a box, "
    "box: [cx, cy, cz, hx, hy, hz, yaw]",
}
"""What a planar obstacle in a 3D scene is told: its 3D form."""


def obstacle3d_values(ob: SceneObstacle3D) -> tuple[str, list[float]]:
    """``ob`` as its scene entry: ``("sphere", [x, y, z, r])``, a cylinder's or a box's.

    A box's yaw is written only when it is not 0.
    """
    if isinstance(ob, Sphere):
        return "sphere", [ob.x, ob.y, ob.z, ob.r]
    if isinstance(ob, Cylinder):
        return "cylinder", [*ob.axis, ob.r]
    values = [*ob.center, *ob.half]
    return "box", values + ([ob.yaw] if ob.yaw != 0.0 else [])


def as_obstacles3d(obstacles: Iterable[Any] | None) -> tuple[SceneObstacle3D, ...]:
    """Obstacles as a tuple of :class:`Sphere`, :class:`Cylinder` and :class:`Box`.

    Raises:
        ValueError: Naming the entry (``obstacles[2]``) for anything else; a planar circle
            or wall is told its 3D form (:data:`PLANAR_FORMS`).
    """
    if obstacles is None:
        return ()
    if isinstance(obstacles, (str, bytes)) or not isinstance(obstacles, Iterable):
        raise ValueError(f"obstacles must be a list of 3D obstacles, got {obstacles!r}")
    out = []
    for k, ob in enumerate(obstacles):
        if type(ob) in PLANAR_FORMS:
            raise ValueError(f"obstacles[{k}]: {PLANAR_FORMS[type(ob)]}")
        if not isinstance(ob, (Sphere, Cylinder, Box)):
            raise ValueError(f"obstacles[{k}] must be a Sphere, a Cylinder or a Box, got {ob!r}")
        out.append(ob)
    return tuple(out)


def _unit(v: Sequence[float]) -> tuple[float, float, float]:
    n = math.sqrt(sum(x * x for x in v))
    return (v[0] / n, v[1] / n, v[2] / n)


@dataclass(frozen=True)
class BasePose3D:
    """Where the vine's base stands in space and where its body starts to head.

    A world point is ``R v + (x, y, z)`` of the vine-frame point ``v``, where the columns
    of ``R`` (:attr:`rotation`) are the heading ``t`` and the two bending directions:
    ``n1 = unit(e_z x t)`` (horizontal: ``phi = 0`` bends in the horizontal plane, as the
    planar package does) and ``n2 = t x n1``; a vertical heading takes ``n1 = +y``. With a
    heading in the x-y plane at angle ``theta`` this is the planar
    :class:`~vine_mujoco.config.obstacles.BasePose` ``(x, y, theta)`` at height ``z``.
    """

    x: float = 0.0
    """Base x (m), within |x| <= :data:`~vine_mujoco.config.obstacles.WORLD_BOUND`."""
    y: float = 0.0
    """Base y (m), within the world bound."""
    z: float = 0.0
    """Base z (m), within the world bound."""
    heading: tuple[float, float, float] = (1.0, 0.0, 0.0)
    """Initial heading of the body: a direction, finite and not zero; stored as the unit
    vector along it (a given vector is divided by its norm)."""

    def __post_init__(self) -> None:
        _finite(self, "base", ("x", "y", "z"))
        if max(abs(self.x), abs(self.y), abs(self.z)) > WORLD_BOUND:
            raise ValueError(
                f"base must lie within |x|, |y|, |z| <= {WORLD_BOUND} m, "
                f"got ({self.x}, {self.y}, {self.z})"
            )
        h = self.heading
        if isinstance(h, (str, bytes)) or not isinstance(h, Iterable) or len(list(h)) != 3:
            raise ValueError(f"base heading must be a direction (dx, dy, dz), got {h!r}")
        h = tuple(check_finite(f"base heading[{i}]", v) for i, v in enumerate(h))
        if not any(h):
            raise ValueError("base heading must be a direction (dx, dy, dz) other than 0")
        object.__setattr__(self, "heading", _unit(h))

    @property
    def position(self) -> NDArray[np.float64]:
        """The base position (3,) in metres."""
        return np.array([self.x, self.y, self.z])

    @property
    def identity(self) -> bool:
        """Whether this is the default pose (the origin, heading +x)."""
        return (self.x, self.y, self.z) == (0.0, 0.0, 0.0) and self.heading == (1.0, 0.0, 0.0)

    @property
    def rotation(self) -> NDArray[np.float64]:
        """The vine frame in the world: columns (t, n1, n2), a proper rotation (3, 3)."""
        t = np.array(self.heading)
        n1 = np.cross([0.0, 0.0, 1.0], t)
        norm = float(np.linalg.norm(n1))
        n1 = np.array([0.0, 1.0, 0.0]) if norm < 1e-12 else n1 / norm
        n1 = n1 - (n1 @ t) * t  # exactly orthogonal (a vertical heading's +y already is)
        n1 /= np.linalg.norm(n1)
        return np.column_stack([t, n1, np.cross(t, n1)])


def check_obstacles3d(
    obstacles: Any, robot_radius: float, base: BasePose3D | None = None
) -> tuple[SceneObstacle3D, ...]:
    """The one validation of 3D obstacles (:func:`as_obstacles3d`'s forms).

    Raises:
        ValueError: Naming the entry (``obstacles[2]``) for one that is malformed, whose
            centre (a cylinder's ends) lies beyond the world bound, or that covers the
            vine's base (its surface closer than ``robot_radius`` to the base position).
    """
    robot_radius = check_positive("robot_radius", robot_radius)
    base = BasePose3D() if base is None else base
    obs = as_obstacles3d(obstacles)
    for k, o in enumerate(obs):
        where = o.center if isinstance(o, Box) else o.axis
        if max(abs(v) for v in where) > WORLD_BOUND:
            what = "ends" if isinstance(o, Cylinder) else "centre"
            raise ValueError(
                f"obstacles[{k}] {what} must lie within |x|, |y|, |z| <= {WORLD_BOUND} m"
            )
        gap = o.surface_distance((base.x, base.y, base.z))
        if gap < robot_radius:
            raise ValueError(
                f"obstacles[{k}] covers the base: its surface must be at least robot_radius = "
                f"{robot_radius:.4g} m from the base ({base.x}, {base.y}, {base.z}), "
                f"got {gap:.4g} m"
            )
    return obs
