"""The vine's frame and the world's: a :class:`~vine_mujoco.config.obstacles.BasePose` between.

Both models compute in the vine's frame (the base at the origin, heading +x). A base pose
``(x, y, heading)`` places that frame in the world: a vine-frame point ``v`` is the world
point ``R(heading) v + (x, y)``. Obstacles given in the world are mapped into the vine's
frame once, and positions and headings are mapped back where the world asks for them.
Under the identity pose every function returns its input unchanged (the same objects),
so the default frame costs nothing and changes no number.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.obstacles import BasePose, Obstacle, SceneObstacle, Wall


def _rotation(heading: float) -> tuple[float, float]:
    return math.cos(heading), math.sin(heading)


def to_world(points: NDArray[np.float64], base: BasePose) -> NDArray[np.float64]:
    """World positions (..., 2) of vine-frame ``points`` (..., 2), m."""
    if base.identity:
        return points
    c, s = _rotation(base.heading)
    p = np.asarray(points, dtype=float)
    out = np.empty_like(p)
    out[..., 0] = c * p[..., 0] - s * p[..., 1] + base.x
    out[..., 1] = s * p[..., 0] + c * p[..., 1] + base.y
    return out


def to_vine(points: NDArray[np.float64], base: BasePose) -> NDArray[np.float64]:
    """Vine-frame positions (..., 2) of world ``points`` (..., 2), m."""
    if base.identity:
        return points
    c, s = _rotation(base.heading)
    p = np.asarray(points, dtype=float)
    dx, dy = p[..., 0] - base.x, p[..., 1] - base.y
    out = np.empty_like(p)
    out[..., 0] = c * dx + s * dy
    out[..., 1] = -s * dx + c * dy
    return out


def heading_to_world(heading: float, base: BasePose) -> float:
    """The world heading (rad from +x) of a vine-frame ``heading``."""
    return heading if base.identity else heading + base.heading


def _moved(obstacles: tuple[SceneObstacle, ...], move) -> tuple[SceneObstacle, ...]:
    out: list[SceneObstacle] = []
    for ob in obstacles:
        if isinstance(ob, Wall):
            (x1, y1), (x2, y2) = move(np.array([ob.axis[:2], ob.axis[2:]])).tolist()
            out.append(Wall(x1, y1, x2, y2, ob.half_thickness))
        else:
            ((x, y),) = move(np.array([ob.center])).tolist()
            out.append(Obstacle(x, y, ob.radius))
    return tuple(out)


def obstacles_to_vine(
    obstacles: tuple[SceneObstacle, ...], base: BasePose
) -> tuple[SceneObstacle, ...]:
    """``obstacles`` (world frame) in the vine's frame: the same sizes, moved."""
    if base.identity:
        return obstacles
    return _moved(obstacles, lambda p: to_vine(p, base))


def obstacles_to_world(
    obstacles: tuple[SceneObstacle, ...], base: BasePose
) -> tuple[SceneObstacle, ...]:
    """``obstacles`` (vine frame) in the world frame: the same sizes, moved."""
    if base.identity:
        return obstacles
    return _moved(obstacles, lambda p: to_world(p, base))


class Posed:
    """World-frame views of a model that computes in the vine's frame (both models).

    A model using it holds ``base`` (its :class:`BasePose`) and provides ``points()``,
    ``tip()`` and ``tip_heading()`` in the vine's frame.
    """

    base: BasePose

    def world_points(self) -> NDArray[np.float64]:
        """Segment ends, base first, in the world frame (m)."""
        return to_world(self.points(), self.base)

    def world_tip(self) -> NDArray[np.float64]:
        """The tip in the world frame (m)."""
        return to_world(self.tip(), self.base)

    def world_tip_heading(self) -> float:
        """The tip's heading in the world frame (rad from +x)."""
        return heading_to_world(self.tip_heading(), self.base)
