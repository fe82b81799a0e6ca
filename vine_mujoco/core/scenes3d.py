"""Drawing random 3D scenes: the sampler of :class:`vine_mujoco.config.scene3d.RandomScene3D`.

Spheres are placed first, then vertical posts, then boxes, each by rejection: a candidate
is drawn (a sphere: radius, centre; a post: radius, axis length, centre; a box: three
half-sizes, centre, yaw) and kept if its safe zone keeps ``start_clearance`` from the
base and the straight start vine (the exact least distance of the vine's chords to its
surface, :func:`~vine_mujoco.core.geometry3d.path_clearances`), no ``keep_clear`` point
lies in its safe zone, and its surface keeps ``passage`` from every obstacle placed
before it (exact between spheres and posts; a box counts as its circumscribed sphere,
which can only widen the gap). Reproducible: the same generator state gives the same
scene. Metres and radians, in the world frame of the base pose given.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.obstacles3d import BasePose3D, Box, Cylinder, SceneObstacle3D, Sphere
from vine_mujoco.config.scene3d import RandomScene3D, Scene3D
from vine_mujoco.core.geometry3d import path_clearances, segment_gap
from vine_mujoco.core.scenes import PLACEMENT_TRIES, _count


def start_line(length: float, base: BasePose3D | None = None) -> NDArray[np.float64]:
    """The straight start vine of ``length`` (m) from ``base``: its two ends (2, 3), world."""
    base = base if base is not None else BasePose3D()
    return np.stack([base.position, base.position + length * base.rotation[:, 0]])


def sample_scene3d(
    spec: RandomScene3D,
    rng: np.random.Generator,
    start: NDArray[np.float64],
    robot_radius: float,
    base: BasePose3D | None = None,
    keep_clear: tuple[tuple[float, float, float], ...] = (),
) -> Scene3D:
    """Draw one 3D scene of ``spec`` (see the module docstring).

    Args:
        spec: The generator's ranges and counts.
        rng: The generator drawn from (the three counts first, then each candidate).
        start: The start vine, a polyline from the base (P, 3), m (e.g. :func:`start_line`).
        robot_radius: r_r (m).
        base: The scene's base pose (default the origin, heading +x); kept in the scene.
        keep_clear: Points no safe zone may cover (a fixed goal), m.

    Raises:
        ValueError: If an obstacle cannot be placed in
            :data:`~vine_mujoco.core.scenes.PLACEMENT_TRIES` tries, or ``start`` is not a
            finite (P >= 2, 3) polyline.
    """
    start = np.asarray(start, dtype=float)
    if start.ndim != 2 or start.shape[0] < 2 or start.shape[1] != 3:
        raise ValueError(f"start must be a polyline of shape (P >= 2, 3), got {start.shape}")
    if not np.all(np.isfinite(start)):
        raise ValueError("start must be finite")
    counts = [_count(rng, spec.spheres), _count(rng, spec.posts), _count(rng, spec.boxes)]
    out: list[SceneObstacle3D] = []
    for kind, n in zip(("sphere", "post", "box"), counts, strict=True):
        for _ in range(n):
            for _ in range(PLACEMENT_TRIES):
                ob = _candidate(spec, rng, kind)
                if _fits(spec, ob, out, start, robot_radius, keep_clear):
                    out.append(ob)
                    break
            else:
                raise ValueError(
                    f"random scene: cannot place {kind} {len(out) + 1} in {PLACEMENT_TRIES} "
                    "tries; fewer obstacles, smaller ones, a larger region or a smaller passage"
                )
    return Scene3D(tuple(out), base if base is not None else BasePose3D())


def _centre(spec: RandomScene3D, rng: np.random.Generator) -> tuple[float, float, float]:
    return tuple(float(rng.uniform(*r)) for r in (spec.x_range, spec.y_range, spec.z_range))


def _candidate(spec: RandomScene3D, rng: np.random.Generator, kind: str) -> SceneObstacle3D:
    if kind == "sphere":
        r = float(rng.uniform(*spec.radius))
        return Sphere(*_centre(spec, rng), r)
    if kind == "post":
        r, h = float(rng.uniform(*spec.radius)), float(rng.uniform(*spec.post_height))
        x, y, z = _centre(spec, rng)
        return Cylinder(x, y, z - 0.5 * h, x, y, z + 0.5 * h, r)
    half = [float(v) for v in rng.uniform(*spec.half_size, size=3)]
    return Box(*_centre(spec, rng), *half, float(rng.uniform(0.0, math.pi)))


def _core(ob: SceneObstacle3D) -> tuple[NDArray, NDArray, float]:
    """A segment and a radius whose swept sphere holds ``ob`` (exact but for a box)."""
    if isinstance(ob, Box):
        c = np.array(ob.center)
        return c, c, float(np.linalg.norm(ob.half))
    axis = np.array(ob.axis)
    return axis[:3], axis[3:], ob.radius


def _fits(
    spec: RandomScene3D,
    ob: SceneObstacle3D,
    others: list[SceneObstacle3D],
    start: NDArray,
    rr: float,
    keep_clear: tuple[tuple[float, float, float], ...],
) -> bool:
    gap = float(np.min(path_clearances(start[:-1], start[1:], (ob,))))
    if gap - rr <= spec.start_clearance:
        return False
    if any(ob.surface_distance(p) <= rr for p in keep_clear):
        return False
    if spec.passage <= 0.0:
        return True
    a0, a1, ra = _core(ob)
    for o in others:
        b0, b1, rb = _core(o)
        if segment_gap(a0, a1, b0, b1) - ra - rb < spec.passage:
            return False
    return True


__all__ = ["sample_scene3d", "start_line"]
