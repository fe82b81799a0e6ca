"""The vine's physical parameters, the MuJoCo solver's settings, shape queries.

Every physical quantity is in SI units (m, 1/m, rad, s). Invalid values raise
``ValueError`` naming the field and the allowed range; nothing is clamped.

Conventions used throughout the package: the vine is planar in the x-y plane,
its base at the origin and its initial heading +x; a positive curvature bends
toward +y (the vine's frame; :class:`~vine_mujoco.config.obstacles.BasePose` places it in
the world). See :mod:`vine_mujoco.reference.kinematics` for the mapping onto the paper's
frame. Obstacles and their checks are in :mod:`~vine_mujoco.config.obstacles`.
"""

from __future__ import annotations

import math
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
from vine_mujoco.config.obstacles import SceneObstacle, check_obstacles

MAX_SEGMENTS = 120
"""Most segments of a vine: the largest count the fidelity study validates (``vine-mujoco
fidelity``'s convergence). Beyond it the MuJoCo chain's settling, one Newton step
without contact, drifts from the exact equilibrium (``vine-mujoco shape --kappa 0.1``:
0.3 mm at 100 segments over 8 m, 11 mm at 188 over 15 m), and MuJoCo's MJCF nesting
ends at 1,023 bodies."""
BACKENDS = ("mujoco", "analytic")
"""The two models of the vine, one vocabulary everywhere: ``"mujoco"`` (the MJCF chain,
:mod:`vine_mujoco.physics`) and ``"analytic"`` (the paper's models, closed form and the
interaction optimiser, :mod:`vine_mujoco.reference`)."""
BACKEND_ALIASES = {"reference": "analytic"}
"""Other names accepted for a backend (the analytic model is the validation reference)."""
DEFAULT_ROBOT_RADIUS = 0.05
"""The default vine's robot radius (m)."""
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
    robot_radius: float = DEFAULT_ROBOT_RADIUS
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
    tension_length: float | None = None
    """Body tension, MuJoCo only; None (the default): none, the paper's model. A length
    ``l`` (m, > 0) pulls the tip along its heading with the follower force
    ``T = 2 gamma1 / l^2`` (N; ``2 gamma1`` is the bending stiffness EI of the continuum
    energy above, so ``l = sqrt(EI / T)``): the body is then taut between contacts, its
    bending confined to about ``l`` from each. A free straight vine stays straight; a
    steered free vine bends more, its tip turning by ``kappa_t l sinh(L / l)`` (small
    angles) instead of ``kappa_t L``. The analytic model refuses it
    (:func:`check_paper_model`)."""
    kink_radius: float | None = None
    """Wrinkling of the inflated body, MuJoCo only; None (the default): none, the paper's
    linear bending. A length ``R`` (m, > 0): the smallest bending radius the body holds
    elastically. Beyond it the body wrinkles and its bending moment stays at the
    plateau ``M = 2 gamma1 / R`` (N m; ``2 gamma1`` is the bending stiffness EI of the
    continuum energy above): the strain energy grows linearly, not quadratically, past
    curvature ``1 / R``, so a loaded body kinks where the moment peaks (at a contact, at
    the base) and stays straight between kinks, as an inflated beam does past its
    wrinkling moment. Curvature toward the target ``kappa_t`` is measured from it. The
    analytic model refuses it (:func:`check_paper_model`)."""
    length_scale: float = 1.0
    """The scene's declared length relative to the default vine's (> 0; 1.0: the default
    vine's scene, lengths of metres). Every length tolerance of growth, settling and
    contact (the growth rule's :class:`~vine_mujoco.core.growth.Tolerances`, the settle's
    :meth:`SimConfig.penetration_for`, the analytic model's, the stress counters') is its
    value for the default vine times this factor; :meth:`scaled` multiplies it, so that a
    scene scaled by any factor gives the same shape, scaled. It is declared, not derived
    from the radius: MuJoCo's resting depth in contact follows the scene's lengths, so a
    vine thin for its scene keeps the tolerances of that scene."""

    def __post_init__(self) -> None:
        for name in (
            "segment_length",
            "gamma1",
            "gamma2",
            "robot_radius",
            "max_length",
            "growth_increment",
            "length_scale",
        ):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        object.__setattr__(
            self, "tip_friction", check_nonnegative("tip_friction", self.tip_friction)
        )
        for name in ("tension_length", "kink_radius"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, check_positive(name, getattr(self, name)))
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

    def scaled(self, factor: float) -> VineConfig:
        """This vine at ``factor`` times its size: the same shapes, every length times ``factor``.

        Every length (segment, radius, maximum length, growth increment, tension length,
        kink radius)
        and the declared :attr:`length_scale` are multiplied by ``factor`` and ``gamma2``
        by ``factor ** 2``: an equilibrium depends on the
        weights only through ``gamma2 / gamma1``, an area (Eq. 3), so the strain energy of
        the scaled shape is that of the shape divided by ``factor``. Curvatures scale by
        ``1 / factor``; ``gamma1`` and the tip friction are unchanged.

        Raises:
            ValueError: If ``factor`` is not a finite number > 0.
        """
        f = check_positive("factor", factor)
        return VineConfig(
            segment_length=self.segment_length * f,
            gamma1=self.gamma1,
            gamma2=self.gamma2 * f * f,
            robot_radius=self.robot_radius * f,
            max_length=self.max_length * f,
            tip_friction=self.tip_friction,
            growth_increment=self.growth_increment * f,
            tension_length=None if self.tension_length is None else self.tension_length * f,
            kink_radius=None if self.kink_radius is None else self.kink_radius * f,
            length_scale=self.length_scale * f,
        )

    @property
    def max_segments(self) -> int:
        """Number of segments needed to reach :attr:`max_length`."""
        return segments_for_length(self.max_length, self.segment_length)

    @property
    def max_curvature(self) -> float:
        """Largest |curvature| a segment can hold (1/m): a segment turns by at most pi."""
        return math.pi / self.segment_length

    @property
    def tip_tension(self) -> float:
        """The tip's follower force ``2 gamma1 / tension_length^2`` (N); 0 without tension."""
        if self.tension_length is None:
            return 0.0
        return 2.0 * self.gamma1 / self.tension_length**2

    @property
    def kink_moment(self) -> float:
        """The wrinkled body's bending moment ``2 gamma1 / kink_radius`` (N m); inf without."""
        if self.kink_radius is None:
            return math.inf
        return 2.0 * self.gamma1 / self.kink_radius

    def paper_weights(self, delta: float) -> tuple[float, float]:
        """Return the paper's (g1, g2) of Eq. 3 for sub-segments of length ``delta``."""
        delta = check_positive("delta", delta)
        return self.gamma1 * delta, self.gamma2 / delta


def check_paper_model(vine: VineConfig) -> VineConfig:
    """``vine`` if it holds the paper's model only, else a ``ValueError``.

    The analytic model (the paper's Eq. 3-4) has no body tension (``tension_length``) and
    no wrinkling (``kink_radius``); only the MuJoCo chain models them, so both must be None.
    """
    for name, what in (("tension_length", "body tension"), ("kink_radius", "wrinkling")):
        if getattr(vine, name) is not None:
            raise ValueError(
                f"{name} must be None on the analytic backend ({what} is MuJoCo only), "
                f"got {getattr(vine, name)!r}"
            )
    return vine


def check_steered_tension(vine: VineConfig, what: str) -> None:
    """Refuse body tension on a vine that is steered.

    A follower tension bends a steered vine by ``cosh((L - s) / l)``: from ``L / l`` of 4
    on its equilibrium is ill-conditioned (tens of settles more keep turning the tip), and
    with wrinkling a steered body folds up far shorter (docs/trials.md, "Body tension").
    Replays, whose target curvature is 0, use it.

    Raises:
        ValueError: Naming ``vine.tension_length`` and ``what`` (the steered use).
    """
    if vine.tension_length is not None:
        raise ValueError(
            f"vine.tension_length: {what} steers the vine, and body tension (here "
            f"{vine.tension_length:g} m) is for replays, which do not: a steered vine under "
            "it is ill-conditioned (use a parameter file without it)"
        )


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
    """A settling substep that would end deeper than this in an obstacle is cut back, so
    that no segment jumps into or through an obstacle it was not touching. In metres for
    the default vine's scene: the settle uses it times the vine's declared
    :attr:`VineConfig.length_scale` (:meth:`penetration_for`), a given value as the
    default, so that it stays the same share of the scene's size."""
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

    def penetration_for(self, vine: VineConfig) -> float:
        """The settle's :attr:`max_penetration` for ``vine`` (m): times its length scale."""
        return self.max_penetration * vine.length_scale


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
        check_query_chain(self)
        if self.kappa != 0.0:
            check_steered_tension(self.vine, "the shape query")

    @property
    def n_segments(self) -> int:
        """The sub-segment count actually used."""
        if self.segments is not None:
            return self.segments
        return segments_for_length(self.length, self.vine.segment_length)


def check_query_chain(query: Any) -> None:
    """Check a shape query's chain: ``segments``, the length it allows, ``ramp_steps``, ``kappa``.

    ``query`` is a frozen shape query (:class:`ShapeQuery`, or the 3D one) with ``vine``,
    ``length`` (checked > 0), ``kappa`` (finite), ``segments`` (None or an integer),
    ``ramp_steps`` and ``n_segments``; the integers are normalised in place.

    Raises:
        ValueError: ``segments`` outside [1, MAX_SEGMENTS], a length of more than
            MAX_SEGMENTS segments, ``ramp_steps`` < 1, or |kappa| past pi per segment
            (a segment turns by at most pi).
    """
    if query.segments is not None:
        object.__setattr__(
            query, "segments", check_int_in("segments", query.segments, 1, MAX_SEGMENTS)
        )
    if query.n_segments > MAX_SEGMENTS:
        raise ValueError(
            f"length must be <= {MAX_SEGMENTS} segments of {query.vine.segment_length:g} m "
            f"= {MAX_SEGMENTS * query.vine.segment_length:g} m (or ask for fewer segments), "
            f"got {query.length}"
        )
    object.__setattr__(query, "ramp_steps", check_int_at_least("ramp_steps", query.ramp_steps, 1))
    limit = math.pi * query.n_segments / query.length
    if abs(query.kappa) > limit:
        raise ValueError(
            f"kappa must be in [-{limit:.4g}, {limit:.4g}] 1/m for {query.n_segments} "
            f"segments over {query.length:g} m (a segment turns by at most pi), "
            f"got {query.kappa!r}"
        )
