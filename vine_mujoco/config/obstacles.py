"""Obstacles (circles and walls), the base pose, and their checks.

Every quantity is in SI units (m, rad). Obstacles and the base pose are given in the
world frame; the vine's own frame has its base at the origin, heading +x (the default
base pose). Invalid values raise ``ValueError`` naming the entry; nothing is clamped.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from vine_mujoco.config.checks import check_finite, check_positive

WORLD_BOUND = 10.0
"""Goals and obstacle centres must lie within |x|, |y| <= WORLD_BOUND (m)."""


MIN_OBSTACLE_SIZE = 1e-4
"""Smallest obstacle radius or wall half-thickness (m): MuJoCo refuses to compile a body
whose geoms give it no inertia it can resolve (below about 1e-5 m), and a vine 10 cm
wide meets nothing smaller as an obstacle."""


def _check_size(name: str, value: float) -> None:
    if value < MIN_OBSTACLE_SIZE:
        raise ValueError(f"{name} must be >= {MIN_OBSTACLE_SIZE:g} m, got {value!r}")


@dataclass(frozen=True)
class Obstacle:
    """A circular obstacle in the plane (a vertical cylinder in MuJoCo)."""

    x: float
    """Centre x coordinate (m)."""
    y: float
    """Centre y coordinate (m)."""
    radius: float
    """Radius r_o (m), > 0."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "x", check_finite("obstacle x", self.x))
        object.__setattr__(self, "y", check_finite("obstacle y", self.y))
        object.__setattr__(self, "radius", check_positive("obstacle radius", self.radius))
        _check_size("obstacle radius", self.radius)

    @property
    def center(self) -> tuple[float, float]:
        """The centre (x, y) in metres."""
        return (self.x, self.y)

    @property
    def axis(self) -> tuple[float, float, float, float]:
        """The obstacle as a capsule's axis ``(x1, y1, x2, y2)``: its centre, twice (m)."""
        return (self.x, self.y, self.x, self.y)


@dataclass(frozen=True)
class Wall:
    """A straight wall in the plane: a capsule from (x1, y1) to (x2, y2), half-thickness h.

    In the vine's plane it is every point within ``half_thickness`` of the segment from
    (x1, y1) to (x2, y2) (a rectangle with round ends); MuJoCo holds it as a capsule
    lying in that plane. The vine keeps ``h + r_r`` from its centre line (the paper's
    Eq. 4 form, with the distance to a segment in place of the distance to a centre).
    """

    x1: float
    """First end, x (m)."""
    y1: float
    """First end, y (m)."""
    x2: float
    """Second end, x (m)."""
    y2: float
    """Second end, y (m)."""
    half_thickness: float
    """Half its thickness h (m), > 0."""

    def __post_init__(self) -> None:
        for name in ("x1", "y1", "x2", "y2"):
            object.__setattr__(self, name, check_finite(f"wall {name}", getattr(self, name)))
        object.__setattr__(
            self, "half_thickness", check_positive("wall half_thickness", self.half_thickness)
        )
        _check_size("wall half_thickness", self.half_thickness)
        if self.x1 == self.x2 and self.y1 == self.y2:
            raise ValueError(
                f"wall ends must differ (a wall of length 0 is a circle: use circle), "
                f"got ({self.x1}, {self.y1}) twice"
            )

    @property
    def radius(self) -> float:
        """Distance from the centre line to the surface, ``half_thickness`` (m)."""
        return self.half_thickness

    @property
    def axis(self) -> tuple[float, float, float, float]:
        """Its centre line ``(x1, y1, x2, y2)`` (m)."""
        return (self.x1, self.y1, self.x2, self.y2)

    @property
    def length(self) -> float:
        """Length of its centre line (m)."""
        return math.hypot(self.x2 - self.x1, self.y2 - self.y1)


def obstacle_values(ob: Obstacle | Wall) -> list[float]:
    """``ob`` as the numbers :func:`as_obstacles` reads: ``[x, y, r]``, ``[x1, y1, x2, y2, h]``."""
    if isinstance(ob, Wall):
        return [ob.x1, ob.y1, ob.x2, ob.y2, ob.half_thickness]
    return [ob.x, ob.y, ob.radius]


SceneObstacle = Obstacle | Wall
"""One obstacle of a scene: a circle or a wall. Both give ``axis`` (a capsule's centre
line; a circle's is its centre twice) and ``radius`` (its distance to the surface)."""


PAPER_OBSTACLE = Obstacle(1.0, 2.0, 0.5)
"""The obstacle of the paper's third experiment: centre (1, 2), radius 0.5 m."""


@dataclass(frozen=True)
class BasePose:
    """Where the vine's base stands in the world, and where its body starts to head.

    The models compute in the vine's own frame (the base at the origin, heading +x); a
    base pose places that frame in the world: a world point ``w`` is ``R(heading) v +
    (x, y)`` of the vine-frame point ``v``. The default is the identity (the paper's
    frame), under which nothing is transformed.
    """

    x: float = 0.0
    """Base x (m), within |x| <= :data:`WORLD_BOUND`."""
    y: float = 0.0
    """Base y (m), within |y| <= :data:`WORLD_BOUND`."""
    heading: float = 0.0
    """Initial heading of the body (rad from +x toward +y), finite."""

    def __post_init__(self) -> None:
        for name in ("x", "y", "heading"):
            object.__setattr__(self, name, check_finite(f"base {name}", getattr(self, name)))
        if max(abs(self.x), abs(self.y)) > WORLD_BOUND:
            raise ValueError(
                f"base must lie within |x|, |y| <= {WORLD_BOUND} m, got ({self.x}, {self.y})"
            )

    @property
    def identity(self) -> bool:
        """Whether this is the default pose (the origin, heading +x)."""
        return self.x == 0.0 and self.y == 0.0 and self.heading == 0.0

    @classmethod
    def from_value(cls, value: Any) -> BasePose:
        """:func:`as_base` (a preset's ``base: [x, y, heading]``)."""
        return as_base(value)


def as_base(value: Any) -> BasePose:
    """A :class:`BasePose` from itself, ``None`` (the default) or ``(x, y, heading)``.

    Raises:
        ValueError: For anything else, or numbers :class:`BasePose` refuses.
    """
    if value is None:
        return BasePose()
    if isinstance(value, BasePose):
        return value
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Iterable):
        raise ValueError(f"base must be (x, y, heading), got {value!r}")
    values = list(value)
    if len(values) != 3:
        raise ValueError(f"base must be (x, y, heading), got {value!r}")
    return BasePose(*values)


def as_obstacles(obstacles: Iterable[Any] | None) -> tuple[SceneObstacle, ...]:
    """Normalise obstacles to a tuple of :class:`Obstacle` and :class:`Wall`.

    Each entry is an :class:`Obstacle` or a :class:`Wall`, a circle ``(x, y, r)``, a wall
    ``(x1, y1, x2, y2, h)``, or one-key mappings ``{"circle": [x, y, r]}`` and
    ``{"wall": [x1, y1, x2, y2, h]}`` (the scene file's form).

    Raises:
        ValueError: Naming the entry (``obstacles[2]``) if it is none of those, or a
            number is not finite, or a radius or half-thickness is not > 0.
    """
    if obstacles is None:
        return ()
    if isinstance(obstacles, (str, bytes)) or not isinstance(obstacles, Iterable):
        raise ValueError(f"obstacles must be a list of obstacles, got {obstacles!r}")
    out: list[SceneObstacle] = []
    for k, ob in enumerate(obstacles):
        if isinstance(ob, (Obstacle, Wall)):
            out.append(ob)
            continue
        kind, values = None, ob
        if isinstance(ob, Mapping):
            if len(ob) != 1 or next(iter(ob)) not in ("circle", "wall"):
                raise ValueError(
                    f"obstacles[{k}] must have one key, 'circle' or 'wall', got {dict(ob)!r}"
                )
            kind, values = next(iter(ob.items()))
        try:
            nums = [float(v) for v in values]
        except (TypeError, ValueError):
            nums = []
        if kind in (None, "circle") and len(nums) == 3:
            make = Obstacle
        elif kind in (None, "wall") and len(nums) == 5:
            make = Wall
        else:
            want = {
                None: "(x, y, radius) or (x1, y1, x2, y2, half_thickness)",
                "circle": "circle: [x, y, radius]",
                "wall": "wall: [x1, y1, x2, y2, half_thickness]",
            }[kind]
            raise ValueError(f"obstacles[{k}] must be {want}, got {ob!r}")
        try:
            out.append(make(*nums))
        except ValueError as err:
            raise ValueError(f"obstacles[{k}]: {err}") from None
    return tuple(out)


def point_axis_distance(x: float, y: float, ob: SceneObstacle) -> float:
    """Distance (m) from the point (x, y) to the centre line of ``ob`` (a circle's: its centre)."""
    x1, y1, x2, y2 = ob.axis
    dx, dy = x2 - x1, y2 - y1
    dd = dx * dx + dy * dy
    t = 0.0 if dd == 0.0 else min(max(((x - x1) * dx + (y - y1) * dy) / dd, 0.0), 1.0)
    return math.hypot(x - x1 - t * dx, y - y1 - t * dy)


def check_obstacles_clear_of_base(
    obstacles: Sequence[SceneObstacle], robot_radius: float, base: BasePose | None = None
) -> None:
    """Raise if an obstacle covers the vine's base (the origin, or ``base``'s position).

    The base is clamped there, so an obstacle whose centre line is closer than
    ``radius + robot_radius`` to it leaves no feasible shape.
    """
    bx, by = (0.0, 0.0) if base is None else (base.x, base.y)
    where = "the origin" if base is None or (bx, by) == (0.0, 0.0) else f"the base ({bx}, {by})"
    for k, ob in enumerate(obstacles):
        reach = ob.radius + robot_radius
        d = point_axis_distance(bx, by, ob)
        if d < reach:
            what, size = (
                ("centre", "radius")
                if isinstance(ob, Obstacle)
                else ("centre line", "half_thickness")
            )
            raise ValueError(
                f"obstacles[{k}] covers the base: its {what} must be at least "
                f"{size} + robot_radius = {reach:.4g} m from {where}, got {d:.4g} m"
            )


def check_obstacles(
    obstacles: Any, robot_radius: float, base: BasePose | None = None
) -> tuple[SceneObstacle, ...]:
    """The one validation of obstacles (circles and walls; :func:`as_obstacles`'s forms).

    Args:
        obstacles: The obstacles, in the world frame.
        robot_radius: r_r (m).
        base: Where the vine's base stands (default the origin).

    Raises:
        ValueError: Naming the entry (``obstacles[2]``) for one that is malformed, whose
            centre (a wall's ends) lies beyond :data:`WORLD_BOUND`, or that covers the
            vine's base.
    """
    obs = as_obstacles(obstacles)
    for k, o in enumerate(obs):
        if max(abs(v) for v in o.axis) > WORLD_BOUND:
            what = "centre" if isinstance(o, Obstacle) else "ends"
            raise ValueError(f"obstacles[{k}] {what} must lie within |x|, |y| <= {WORLD_BOUND} m")
    check_obstacles_clear_of_base(obs, robot_radius, base)
    return obs
