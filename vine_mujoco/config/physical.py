"""The vine's physical parameters, the MuJoCo solver's settings, obstacles, shape queries.

Every physical quantity is in SI units (m, 1/m, rad, s). Invalid values raise
``ValueError`` naming the field and the allowed range; nothing is clamped.

Conventions used throughout the package: the vine is planar in the x-y plane,
its base at the origin and its initial heading +x; a positive curvature bends
toward +y. See :mod:`vine_mujoco.reference.kinematics` for the mapping onto the paper's
frame.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.checks import (
    check_finite,
    check_int_at_least,
    check_int_in,
    check_nonnegative,
    check_positive,
)

MAX_SEGMENTS = 120
"""Most segments of a vine: the largest count the fidelity study validates (``vine-mujoco
fidelity``'s convergence). Beyond it the MuJoCo chain's settling, one Newton step
without contact, drifts from the exact equilibrium (``vine-mujoco shape --kappa 0.1``:
0.3 mm at 100 segments over 8 m, 11 mm at 188 over 15 m), and MuJoCo's MJCF nesting
ends at 1,023 bodies."""
WORLD_BOUND = 10.0
"""Goals and obstacle centres must lie within |x|, |y| <= WORLD_BOUND (m)."""
BACKENDS = ("mujoco", "analytic")
"""The two models of the vine, one vocabulary everywhere: ``"mujoco"`` (the MJCF chain,
:mod:`vine_mujoco.physics`) and ``"analytic"`` (the paper's models, closed form and the
interaction optimiser, :mod:`vine_mujoco.reference`)."""
BACKEND_ALIASES = {"reference": "analytic"}
"""Other names accepted for a backend (the analytic model is the validation reference)."""
CONTACT_FORMS = ("ends", "chords")
"""Where the vine collides, on both models: spheres of the robot radius at its segment
ends (the paper's Eq. 4) or the closest points of its chords (capsules)."""


def check_backend(name: str) -> str:
    """The canonical backend name of ``name`` (aliases resolved), or a ``ValueError``."""
    canonical = BACKEND_ALIASES.get(name, name)
    if canonical not in BACKENDS:
        known = sorted((*BACKENDS, *BACKEND_ALIASES))
        raise ValueError(f"backend must be one of {known}, got {name!r}")
    return canonical


def check_contact(contact: str) -> str:
    """``contact`` if it is one of :data:`CONTACT_FORMS`, else a ``ValueError``."""
    if contact not in CONTACT_FORMS:
        raise ValueError(f"contact must be one of {CONTACT_FORMS}, got {contact!r}")
    return contact


def check_self_contact(self_contact: object, contact: str, vine: VineConfig | None = None) -> bool:
    """Validate the ``self_contact`` switch: a bool, only with ``contact="ends"``.

    With ``vine``, also ``segment_length >= robot_radius``: segment ends three segments
    apart (``vine_mujoco.core.zones.SELF_SKIP``) lie at least two segment lengths apart
    along the body, which must hold ``2 r_r`` on a straight vine.
    """
    if not isinstance(self_contact, bool | np.bool_):
        raise ValueError(f"self_contact must be true or false, got {self_contact!r}")
    self_contact = bool(self_contact)  # numpy's bool too
    if self_contact and contact != "ends":
        raise ValueError(f"self_contact needs contact='ends', got contact={contact!r}")
    if self_contact and vine is not None and vine.segment_length < vine.robot_radius:
        raise ValueError(
            f"self_contact needs segment_length >= robot_radius (ends three segments apart "
            f"must keep 2 robot radii on a straight vine), got segment_length "
            f"{vine.segment_length} m < robot_radius {vine.robot_radius} m"
        )
    return self_contact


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


@dataclass(frozen=True)
class VineConfig:
    """Physical parameters of the vine, shared by the reference model and MuJoCo.

    The strain energy of the paper's Eq. 3 is the discretisation of the continuum
    energy ``E = ∫ gamma1 (kappa - kappa_t)^2 ds + ∫ gamma2 (dkappa/ds)^2 ds``.
    With N sub-segments of length ``delta`` the paper's weights are
    ``g1 = gamma1 * delta`` and ``g2 = gamma2 / delta`` (see :meth:`paper_weights`),
    so results converge as the segment count grows. At 0.1 m segments the paper's
    two weights are equal (g1 = g2 = 0.1 J).
    """

    segment_length: float = 0.08
    """Nominal sub-segment length delta (m). The MuJoCo vine grows by adding segments
    of this length at the tip (the tip segment may be shorter). The default keeps a
    3 m free vine's tip within 1 mm of the closed-form arc (the error is O(delta^2))."""
    gamma1: float = 1.0
    """Bending weight gamma1 (J m): penalises kappa - kappa_t along the body."""
    gamma2: float = 0.01
    """Smoothness weight gamma2 (J m^3): penalises the curvature gradient."""
    robot_radius: float = 0.05
    """Robot (capsule) radius r_r (m): the safe distance of the paper's Eq. 4."""
    max_length: float = 5.0
    """Longest length the vine can grow to (m); sizes the MuJoCo segment pool."""
    tip_friction: float = 0.3
    """Friction coefficient mu of the growing tip on an obstacle (>= 0): the tip stalls
    when its heading lies within the friction cone of the contact (``tan(theta) <= mu``,
    theta from the inward normal) and slides otherwise (:mod:`vine_mujoco.core.growth`).
    The paper's model has no growth into contact; this is ours."""
    growth_increment: float = 0.05
    """Most length grown between two settles while the tip slides on an obstacle (m;
    at most a quarter of the smallest safe radius is used)."""

    def __post_init__(self) -> None:
        for name in (
            "segment_length",
            "gamma1",
            "gamma2",
            "robot_radius",
            "max_length",
            "growth_increment",
        ):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        object.__setattr__(
            self, "tip_friction", check_nonnegative("tip_friction", self.tip_friction)
        )
        if self.segment_length > self.max_length:
            raise ValueError(
                f"segment_length must be <= max_length ({self.max_length}), "
                f"got {self.segment_length}"
            )
        if self.max_segments > MAX_SEGMENTS:
            raise ValueError(
                f"segment_length must be >= max_length / {MAX_SEGMENTS} = "
                f"{self.max_length / MAX_SEGMENTS:.4g} m (at most {MAX_SEGMENTS} segments), "
                f"got {self.segment_length}"
            )

    @property
    def max_segments(self) -> int:
        """Number of segments needed to reach :attr:`max_length`."""
        return segments_for_length(self.max_length, self.segment_length)

    @property
    def max_curvature(self) -> float:
        """Largest |curvature| a segment can hold (1/m): a segment turns by at most pi."""
        return math.pi / self.segment_length

    def paper_weights(self, delta: float) -> tuple[float, float]:
        """Return the paper's (g1, g2) of Eq. 3 for sub-segments of length ``delta``."""
        delta = check_positive("delta", delta)
        return self.gamma1 * delta, self.gamma2 / delta


def segments_for_length(length: float, segment_length: float) -> int:
    """Number of segments of nominal length ``segment_length`` that make ``length``.

    The last segment may be shorter; a length that is a whole multiple (to 1e-9)
    uses whole segments only.
    """
    n = math.ceil(length / segment_length - 1e-9)
    return max(1, n)


def edge_lengths(length: float, segment_length: float) -> NDArray[np.float64]:
    """Lengths of the segments that make a vine of ``length``: whole segments, shorter tip.

    The vine's layout on both backends: the body is laid at the tip, so a segment keeps
    its place along the body as the vine grows (:func:`segments_for_length` of them).
    """
    length = check_positive("length", length)
    n = segments_for_length(length, segment_length)
    edges = np.full(n, segment_length)
    edges[-1] = length - (n - 1) * segment_length
    return edges


@dataclass(frozen=True)
class SimConfig:
    """Numerical settings of the MuJoCo quasi-static solver.

    The vine is modelled as quasi-static (light, slow): segments carry a tiny mass and
    every spring an armature ``h^2 K``, so one Euler step from rest (metric ``M + h^2 K``)
    is a Newton step on the strain energy, and a control step settles to the
    equilibrium in a few substeps.
    """

    timestep: float = 0.1
    """MuJoCo timestep h of one settling substep (s). Only the ratio of mass to
    h^2 K matters for a quasi-static vine; the control step is always dt."""
    segment_mass: float = 1e-8
    """Mass of one segment (kg), concentrated at its hinge. Tiny on purpose."""
    max_substeps: int = 400
    """Most MuJoCo substeps spent settling one control step."""
    tolerance: float = 3e-6
    """Settled when no joint angle changes by more than this in one substep (rad)."""

    max_penetration: float = 3e-4
    """A settling substep that would end deeper than this in an obstacle (m) is cut
    back, so that no segment jumps into or through an obstacle it was not touching."""
    pool_stage: int = 8
    """Segments per pool stage: the simulator holds models of 8, 16, ... segments (up to
    ``VineConfig.max_segments``) and steps the smallest that fits the vine, because a
    MuJoCo step costs the whole pool, active or not."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "timestep", check_positive("timestep", self.timestep))
        object.__setattr__(
            self, "max_penetration", check_positive("max_penetration", self.max_penetration)
        )
        object.__setattr__(self, "segment_mass", check_positive("segment_mass", self.segment_mass))
        object.__setattr__(self, "tolerance", check_positive("tolerance", self.tolerance))
        object.__setattr__(
            self, "max_substeps", check_int_at_least("max_substeps", self.max_substeps, 1)
        )
        object.__setattr__(self, "pool_stage", check_int_at_least("pool_stage", self.pool_stage, 1))


@dataclass(frozen=True)
class ShapeQuery:
    """One equilibrium-shape problem: the quasi-static protocol's inputs."""

    length: float
    """Vine length L (m), > 0."""
    kappa: float
    """Final target curvature K (1/m)."""
    obstacles: tuple[SceneObstacle, ...] = ()
    """Circular obstacles."""
    segments: int | None = None
    """Sub-segment count N; default ``ceil(L / VineConfig.segment_length)``."""
    vine: VineConfig = field(default_factory=VineConfig)
    """Physical parameters."""
    ramp_steps: int = 20
    """Target curvature is ramped 0 -> K in this many equal increments."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "length", check_positive("length", self.length))
        object.__setattr__(self, "kappa", check_finite("kappa", self.kappa))
        object.__setattr__(
            self, "obstacles", check_obstacles(self.obstacles, self.vine.robot_radius)
        )
        if self.segments is not None:
            object.__setattr__(
                self, "segments", check_int_in("segments", self.segments, 1, MAX_SEGMENTS)
            )
        if self.n_segments > MAX_SEGMENTS:
            raise ValueError(
                f"length must be <= {MAX_SEGMENTS} segments of {self.vine.segment_length:g} m "
                f"= {MAX_SEGMENTS * self.vine.segment_length:g} m (or ask for fewer segments), "
                f"got {self.length}"
            )
        object.__setattr__(self, "ramp_steps", check_int_at_least("ramp_steps", self.ramp_steps, 1))
        limit = math.pi * self.n_segments / self.length  # a segment turns by at most pi
        if abs(self.kappa) > limit:
            raise ValueError(
                f"kappa must be in [-{limit:.4g}, {limit:.4g}] 1/m for {self.n_segments} "
                f"segments over {self.length:g} m (a segment turns by at most pi), "
                f"got {self.kappa!r}"
            )

    @property
    def n_segments(self) -> int:
        """The sub-segment count actually used."""
        if self.segments is not None:
            return self.segments
        return segments_for_length(self.length, self.vine.segment_length)


def point_axis_distance(x: float, y: float, ob: SceneObstacle) -> float:
    """Distance (m) from the point (x, y) to the centre line of ``ob`` (a circle's: its centre)."""
    x1, y1, x2, y2 = ob.axis
    dx, dy = x2 - x1, y2 - y1
    dd = dx * dx + dy * dy
    t = 0.0 if dd == 0.0 else min(max(((x - x1) * dx + (y - y1) * dy) / dd, 0.0), 1.0)
    return math.hypot(x - x1 - t * dx, y - y1 - t * dy)


def check_obstacles_clear_of_base(obstacles: Sequence[SceneObstacle], robot_radius: float) -> None:
    """Raise if an obstacle covers the vine's base (the origin).

    The base is clamped at the origin, so an obstacle whose centre line is closer than
    ``radius + robot_radius`` to it leaves no feasible shape.
    """
    for k, ob in enumerate(obstacles):
        reach = ob.radius + robot_radius
        d = point_axis_distance(0.0, 0.0, ob)
        if d < reach:
            what, size = (
                ("centre", "radius")
                if isinstance(ob, Obstacle)
                else (
                    "centre line",
                    "half_thickness",
                )
            )
            raise ValueError(
                f"obstacles[{k}] covers the base: its {what} must be at least "
                f"{size} + robot_radius = {reach:.4g} m from the origin, got {d:.4g} m"
            )


def check_obstacles(obstacles: Any, robot_radius: float) -> tuple[SceneObstacle, ...]:
    """The one validation of obstacles (circles and walls; :func:`as_obstacles`'s forms).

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
    check_obstacles_clear_of_base(obs, robot_radius)
    return obs
