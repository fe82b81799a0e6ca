"""One spatial equilibrium-shape problem: the 3D quasi-static protocol's inputs.

The counterpart of :class:`~vine_mujoco.config.physical.ShapeQuery` for the spatial
reference model (:func:`vine_mujoco.reference.interaction3d.quasi_static_shape3d`). SI
units (m, 1/m, rad); invalid values raise a one-line ``ValueError`` naming the field.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from vine_mujoco.config.checks import (
    check_finite,
    check_positive,
)
from vine_mujoco.config.obstacles3d import BasePose3D, SceneObstacle3D, check_obstacles3d
from vine_mujoco.config.physical import (
    VineConfig,
    check_query_chain,
    segments_for_length,
)


@dataclass(frozen=True)
class ShapeQuery3D:
    """The 3D protocol's inputs: a straight vine, its final target, the obstacles.

    The target curvature vector is ramped to ``kappa (cos phi, sin phi)``.
    """

    length: float
    """Vine length L (m), > 0."""
    kappa: float
    """Final target curvature K (1/m), finite (signed, as in 2D)."""
    phi: float = 0.0
    """Bending plane (rad), finite: 0 bends toward the base frame's n1 (+y at the default
    base), pi/2 toward n2 (+z)."""
    obstacles: tuple[SceneObstacle3D, ...] = ()
    """Spheres, cylinders and boxes in the world frame
    (:func:`~vine_mujoco.config.obstacles3d.check_obstacles3d`)."""
    segments: int | None = None
    """Arc count N, in [1, 120]; default ``ceil(L / VineConfig.segment_length)``."""
    vine: VineConfig = field(default_factory=VineConfig)
    """Physical parameters."""
    ramp_steps: int = 20
    """The target is ramped from 0 in this many equal increments (>= 1)."""
    base: BasePose3D = BasePose3D()
    """Where the base stands and heads (default the origin, heading +x)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "length", check_positive("length", self.length))
        object.__setattr__(self, "kappa", check_finite("kappa", self.kappa))
        object.__setattr__(self, "phi", check_finite("phi", self.phi))
        if not isinstance(self.vine, VineConfig):
            raise ValueError(f"vine must be a VineConfig, got {self.vine!r}")
        if not isinstance(self.base, BasePose3D):
            raise ValueError(f"base must be a BasePose3D, got {self.base!r}")
        obstacles = check_obstacles3d(self.obstacles, self.vine.robot_radius, self.base)
        object.__setattr__(self, "obstacles", obstacles)
        check_query_chain(self)

    @property
    def n_segments(self) -> int:
        """The arc count actually used."""
        if self.segments is not None:
            return self.segments
        return segments_for_length(self.length, self.vine.segment_length)


__all__ = ["ShapeQuery3D"]
