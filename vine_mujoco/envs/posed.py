"""The env's two frames: the world's, where its inputs and ``info`` are, and the vine's.

:class:`PosedEpisode` is mixed into :class:`~vine_mujoco.envs.nav.VineNavEnv`: it maps the
episode's obstacles and goal, given in the world, into the vine's frame (where both
models, the observation and the goal sampling compute), checks them against the
observation's bounds there, and maps the contact records back for ``info``
(:class:`~vine_mujoco.config.obstacles.BasePose`, :mod:`vine_mujoco.core.frames`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.obstacles import WORLD_BOUND, BasePose, Obstacle, SceneObstacle
from vine_mujoco.config.task import NavConfig
from vine_mujoco.core.frames import obstacles_to_vine, to_vine, to_world
from vine_mujoco.core.zones import safe_zones
from vine_mujoco.envs.backends import Backend


class PosedEpisode:
    """The episode's obstacles and goal in both frames.

    The env it is mixed into holds ``config`` (its :class:`NavConfig`), ``_base`` (the
    pose) and ``_backend``; this sets ``_obstacles`` (world) and ``_vine_obstacles``,
    ``_zones`` (the vine frame's safe zones, for the observation), ``_goal`` (world) and
    ``_goal_v`` (vine frame).
    """

    config: NavConfig
    _base: BasePose
    _backend: Backend

    def _set_obstacles(self, obstacles: tuple[SceneObstacle, ...]) -> None:
        """The episode's obstacles (world frame), in the vine's frame, and their safe zones.

        Raises:
            ValueError: If an obstacle's centre (a wall's ends) lies beyond
                ``WORLD_BOUND`` in the vine's frame, where the observation bounds it.
        """
        vine = obstacles_to_vine(obstacles, self._base)
        for k, ob in enumerate(vine):
            if max(abs(v) for v in ob.axis) > WORLD_BOUND:
                what = "centre" if isinstance(ob, Obstacle) else "ends"
                raise ValueError(
                    f"obstacles[{k}] {what} must lie within |x|, |y| <= {WORLD_BOUND} m "
                    "of the base in the vine's frame (the observation's bounds)"
                )
        self._obstacles, self._vine_obstacles = obstacles, vine
        self._zones = safe_zones(vine, self.config.vine.robot_radius)

    def _goal_in_vine(self, goal: NDArray[np.float64], name: str = "goal") -> NDArray:
        """The world ``goal`` in the vine's frame, refused beyond the observation's bounds."""
        v = to_vine(goal, self._base)
        if float(np.max(np.abs(v))) > WORLD_BOUND:
            raise ValueError(
                f"{name} must lie within |x|, |y| <= {WORLD_BOUND} m of the base in the "
                f"vine's frame (the observation's bounds), got {tuple(goal.tolist())}"
            )
        return v

    def _set_goal(self, world: NDArray[np.float64] | None = None, vine=None) -> None:
        """The goal, given in the world frame or in the vine's (the other follows)."""
        if world is not None:
            self._goal, self._goal_v = world, self._goal_in_vine(world)
        else:
            v = np.array(vine, dtype=float)
            self._goal, self._goal_v = to_world(v, self._base), v

    def _world_contacts(self) -> list[dict]:
        """The backend's contact records, their ``point`` in the world frame."""
        contacts = self._backend.contact_list()
        if self._base.identity:
            return contacts
        return [
            {**c, "point": to_world(np.array(c["point"]), self._base).tolist()} for c in contacts
        ]


__all__ = ["PosedEpisode"]
