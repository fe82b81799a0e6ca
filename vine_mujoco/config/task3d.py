"""The navigation task in 3D: :class:`Nav3DConfig`, the keyword arguments of VineNav3D.

The paper's task (Section 3) with the bending plane free: the target is a curvature
vector ``k = (k1, k2)`` (paper Eq. 1-2, ``kappa = |k|``), the goal a point in space. The
scalar fields it shares with the planar :class:`~vine_mujoco.config.task.NavConfig` mean
the same and are checked by it (:meth:`Nav3DConfig.planar`), with the same one-line
errors. SI units (m, 1/m, s, rad).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

from vine_mujoco.config.checks import check_finite
from vine_mujoco.config.obstacles import WORLD_BOUND
from vine_mujoco.config.obstacles3d import (
    BasePose3D,
    SceneObstacle3D,
    Sphere,
    check_obstacles3d,
)
from vine_mujoco.config.physical import (
    SimConfig,
    VineConfig,
    check_backend,
    check_self_contact,
)
from vine_mujoco.config.scene3d import RandomScene3D
from vine_mujoco.config.task import NavConfig, _check_range

SHARED = (
    "s0",
    "s_max",
    "kappa_max",
    "growth_rate",
    "curvature_rate",
    "dt",
    "d_max",
    "success_reward",
    "success_terminates",
    "goal_weight",
    "distance_weight",
    "distance_reward",
    "potential_discount",
    "action_space",
    "surfaces",
    "ray_range",
    "vine",
    "sim",
)
"""The fields that mean what :class:`NavConfig`'s of the same name mean (and are checked
there)."""


def check_point3(name: str, value: Any) -> tuple[float, float, float]:
    """A finite point ``(x, y, z)`` within the world bounds (m), or a ``ValueError``."""
    if isinstance(value, (str, bytes)):
        raise ValueError(f"{name} must be (x, y, z), got {value!r}")
    try:
        x, y, z = value
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be (x, y, z), got {value!r}") from None
    p = tuple(check_finite(f"{name} {a}", v) for a, v in zip("xyz", (x, y, z), strict=True))
    if max(abs(v) for v in p) > WORLD_BOUND:
        raise ValueError(f"{name} must lie within |x|, |y|, |z| <= {WORLD_BOUND} m, got {p}")
    return p


NO_ANALYTIC_SELF_CONTACT = (
    "self_contact=True is MuJoCo-only in 3D: the analytic 3D backend (AnalyticVine3D) "
    "has no self-contact; use backend='mujoco'"
)
"""The one-line refusal of self-contact on the 3D analytic backend."""


@dataclass(frozen=True)
class Nav3DConfig:
    """Parameters of the 3D navigation task (VineNav3D's keyword arguments)."""

    s0: float = 1.0
    """Initial length (m)."""
    k0: tuple[float, float] = (0.01, 0.0)
    """Initial target curvature vector (1/m), ``|k0| <= kappa_max``: the planar kappa0."""
    s_max: float = 5.0
    """Longest length (m)."""
    kappa_max: float = 2.0
    """Largest ``|k|`` the actuators reach (1/m): a disk of target curvature vectors."""
    growth_rate: float = 1.0
    """Growth speed of the growing actions (m/s)."""
    curvature_rate: float = 0.2
    """Rate of each curvature component under a steering action (1/m/s)."""
    dt: float = 0.1
    """Control step (s)."""
    d_max: float = 0.1
    """Success radius (m)."""
    success_reward: float = 1000.0
    """The success term (paper)."""
    success_terminates: bool = True
    """Whether a success ends the episode."""
    goal_weight: float = 1.0
    """Weight of the success term."""
    distance_weight: float = 1.0
    """Weight of the distance term."""
    distance_reward: Literal["paper", "potential"] = "paper"
    """The distance term: the paper's log-distance, or potential-based shaping."""
    potential_discount: float = 0.99
    """The shaping's discount (``distance_reward="potential"``)."""
    action_space: Literal["discrete", "continuous"] = "discrete"
    """``"discrete"``: 26 actions; ``"continuous"``: ``Box(-1, 1, (3,))``."""
    surfaces: int = 4
    """Obstacle surfaces observed, nearest the tip first (1..16)."""
    ray_range: float = 2.0
    """Farthest gap to a surface observed (m)."""
    goal: tuple[float, float, float] | None = None
    """A fixed goal in the world (m), outside every safe zone; None: drawn each episode."""
    goal_x_range: tuple[float, float] = (0.0, 4.0)
    """Drawn goals, x in the base's frame (m)."""
    goal_y_range: tuple[float, float] = (-4.0, 4.0)
    """Drawn goals, y in the base's frame (m)."""
    goal_z_range: tuple[float, float] = (-2.0, 2.0)
    """Drawn goals, z in the base's frame (m)."""
    obstacles: tuple[SceneObstacle3D, ...] = ()
    """Spheres, cylinders and boxes in the world frame."""
    random_scene: RandomScene3D | None = None
    """A generator drawing the obstacles anew at every reset (in the base's frame)."""
    base: BasePose3D = BasePose3D()
    """Where the base stands and heads (default the origin, heading +x)."""
    backend: Literal["mujoco", "analytic", "reference"] = "mujoco"
    """``"mujoco"`` (:class:`~vine_mujoco.physics.sim3d.VineSim3D`) or ``"analytic"``
    (:class:`~vine_mujoco.reference.vine3d.AnalyticVine3D`); the planar aliases are accepted."""
    vine: VineConfig = field(default_factory=VineConfig)
    """Physical parameters (its ``max_length`` is set to ``s_max``)."""
    sim: SimConfig = field(default_factory=SimConfig)
    """MuJoCo settings."""
    self_contact: bool = False
    """The vine's own body is an obstacle for the rest of it (``VineSim3D``'s
    ``self_contact``; off by default). MuJoCo only: the 3D analytic backend refuses it."""

    def __post_init__(self) -> None:
        planar = self.planar()  # the shared fields' checks, with NavConfig's messages
        for name in ("s0", "s_max", "kappa_max", "growth_rate", "curvature_rate", "dt", "d_max"):
            object.__setattr__(self, name, getattr(planar, name))
        object.__setattr__(self, "vine", planar.vine)
        if isinstance(self.k0, (str, bytes)) or len(tuple(self.k0)) != 2:
            raise ValueError(f"k0 must be a curvature vector (k1, k2) in 1/m, got {self.k0!r}")
        k0 = tuple(check_finite(f"k0[{i}]", v) for i, v in enumerate(self.k0))
        if math.hypot(*k0) > self.kappa_max:
            raise ValueError(f"k0 must have |k0| <= kappa_max = {self.kappa_max}, got {k0}")
        object.__setattr__(self, "k0", k0)
        for name in ("goal_x_range", "goal_y_range", "goal_z_range"):
            object.__setattr__(self, name, _check_range(name, getattr(self, name)))
        if not isinstance(self.base, BasePose3D):
            raise ValueError(f"base must be a BasePose3D, got {self.base!r}")
        obstacles = check_obstacles3d(self.obstacles, self.vine.robot_radius, self.base)
        object.__setattr__(self, "obstacles", obstacles)
        if self.random_scene is not None:
            if not isinstance(self.random_scene, RandomScene3D):
                raise ValueError(f"random_scene must be a RandomScene3D, got {self.random_scene!r}")
            if obstacles:
                raise ValueError("random_scene: give random_scene or obstacles, not both")
        if self.goal is not None:
            goal = check_point3("goal", self.goal)
            for k, ob in enumerate(obstacles):
                if ob.surface_distance(goal) <= self.vine.robot_radius:
                    raise ValueError(
                        f"goal {goal} lies in obstacles[{k}]'s safe zone (within r_r = "
                        f"{self.vine.robot_radius:g} m of its surface): no tip gets there"
                    )
            object.__setattr__(self, "goal", goal)
        object.__setattr__(self, "backend", check_backend(self.backend))
        selfc = check_self_contact(self.self_contact, "ends", self.vine)
        if selfc and self.backend == "analytic":
            raise ValueError(NO_ANALYTIC_SELF_CONTACT)
        object.__setattr__(self, "self_contact", selfc)

    def planar(self) -> NavConfig:
        """The planar task with this task's shared fields (:data:`SHARED`): its rewards."""
        return NavConfig(observation="surfaces", **{n: getattr(self, n) for n in SHARED})


@dataclass(frozen=True)
class Scenario3D:
    """A 3D evaluation scenario: its goal ranges (base frame, m) and obstacles (world)."""

    goal_x_range: tuple[float, float]
    """Goals, x (m)."""
    goal_y_range: tuple[float, float]
    """Goals, y (m)."""
    goal_z_range: tuple[float, float]
    """Goals, z (m)."""
    obstacles: tuple[SceneObstacle3D, ...]
    """The obstacles (world frame)."""


PAPER_SPHERE = Sphere(1.0, 2.0, 0.0, 0.5)
"""The paper's obstacle (a circle of radius 0.5 m about (1, 2)) in space: a sphere."""

SCENARIOS3D: dict[str, Scenario3D] = {
    "3d-varying-goal": Scenario3D((0.0, 4.0), (-4.0, 4.0), (-4.0, 4.0), ()),
    "3d-obstacle": Scenario3D((0.0, 4.0), (-4.0, 4.0), (-4.0, 4.0), (PAPER_SPHERE,)),
}
"""The 3D scenarios: goals uniform in x in [0, 4], y and z in [-4, 4] m, without obstacles
and with :data:`PAPER_SPHERE`."""


def scenario3d(name: str) -> Scenario3D:
    """The 3D scenario ``name``, or a ``ValueError`` naming the known ones."""
    if name not in SCENARIOS3D:
        raise ValueError(f"scenario must be one of {sorted(SCENARIOS3D)}, got {name!r}")
    return SCENARIOS3D[name]


__all__ = [
    "NO_ANALYTIC_SELF_CONTACT",
    "PAPER_SPHERE",
    "SCENARIOS3D",
    "SHARED",
    "Nav3DConfig",
    "Scenario3D",
    "check_point3",
    "scenario3d",
]
