"""Drawing random scenes: the sampler of :class:`vine_mujoco.config.scene.RandomScene`.

Circles are placed first, then walls, each by rejection: a candidate is drawn (circle:
radius, x, y; wall: length, half-thickness, centre x, y, direction) and kept if its safe
zone (radius + r_r) keeps ``start_clearance`` from the base and the straight start vine,
and its surface keeps ``passage`` from every obstacle placed before it. Reproducible: the
same generator state gives the same scene.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.obstacles import Obstacle, SceneObstacle, Wall, point_axis_distance
from vine_mujoco.config.scene import RandomScene, Scene
from vine_mujoco.core.geometry import segment_distance

PLACEMENT_TRIES = 10_000
"""Candidates drawn for one obstacle before the scene is refused."""


def sample_scene(
    spec: RandomScene,
    rng: np.random.Generator,
    start: NDArray[np.float64],
    robot_radius: float,
    circles: int | None = None,
    walls: int | None = None,
    placed: tuple[SceneObstacle, ...] = (),
    keep_clear: tuple[tuple[float, float], ...] = (),
) -> Scene:
    """Draw one scene of ``spec`` (see the module docstring).

    Args:
        spec: The generator's ranges and counts.
        rng: The generator drawn from (counts first, then each candidate).
        start: The start vine, a polyline from the base (P, 2), m.
        robot_radius: r_r (m).
        circles: Circles to place instead of a drawn count.
        walls: Walls to place instead of a drawn count.
        placed: Obstacles already in the scene, kept clear of (not returned).
        keep_clear: Points no safe zone may cover (a fixed goal).

    Raises:
        ValueError: If an obstacle cannot be placed in :data:`PLACEMENT_TRIES` tries (a
            region too small for the count, the sizes and ``passage``).
    """
    n_c = circles if circles is not None else _count(rng, spec.circles)
    n_w = walls if walls is not None else _count(rng, spec.walls)
    out: list[SceneObstacle] = []
    for kind, n in (("circle", n_c), ("wall", n_w)):
        for _ in range(n):
            for _ in range(PLACEMENT_TRIES):
                ob = _candidate(spec, rng, kind)
                if _fits(spec, ob, (*placed, *out), start, robot_radius, keep_clear):
                    out.append(ob)
                    break
            else:
                raise ValueError(
                    f"random scene: cannot place {kind} {len(out) + 1} in {PLACEMENT_TRIES} "
                    "tries; fewer obstacles, smaller ones, a larger region or a smaller passage"
                )
    return Scene(tuple(out))


def _candidate(spec: RandomScene, rng: np.random.Generator, kind: str) -> SceneObstacle:
    if kind == "circle":
        r = float(rng.uniform(*spec.radius))
        return Obstacle(float(rng.uniform(*spec.x_range)), float(rng.uniform(*spec.y_range)), r)
    length = float(rng.uniform(*spec.wall_length))
    h = float(rng.uniform(*spec.half_thickness))
    x, y = float(rng.uniform(*spec.x_range)), float(rng.uniform(*spec.y_range))
    a = float(rng.uniform(0.0, math.pi))
    dx, dy = 0.5 * length * math.cos(a), 0.5 * length * math.sin(a)
    return Wall(x - dx, y - dy, x + dx, y + dy, h)


def _fits(
    spec: RandomScene,
    ob: SceneObstacle,
    others: tuple[SceneObstacle, ...],
    start: NDArray,
    rr: float,
    keep_clear: tuple[tuple[float, float], ...],
) -> bool:
    axis = np.array(ob.axis)
    gap = float(np.min(segment_distance(start[:-1], start[1:], axis)))
    if gap - ob.radius - rr <= spec.start_clearance:
        return False
    if any(point_axis_distance(x, y, ob) <= ob.radius + rr for x, y in keep_clear):
        return False
    if spec.passage <= 0.0:
        return True
    for o in others:
        gap = segment_distance(axis[None, :2], axis[None, 2:], np.array(o.axis))[0]
        if gap - ob.radius - o.radius < spec.passage:
            return False
    return True


def _count(rng: np.random.Generator, bounds: tuple[int, int]) -> int:
    lo, hi = bounds
    return lo if lo == hi else int(rng.integers(lo, hi + 1))
