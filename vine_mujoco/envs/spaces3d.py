"""VineNav3D's actions and observations: their spaces, checks and values.

Discrete: 26 actions, the curvature vector's two rates in ``{+, 0, -}^2`` times grow in
``{0, 1}`` (0-17), then half-rate steering of one component times grow (18-25,
:data:`ACTIONS3D`); continuous: ``(steer1, steer2, grow)`` in ``[-1, 1]^3``.
The observation is the paper's state in 3D and the obstacle surfaces nearest the tip, in
the base's frame. :class:`~vine_mujoco.envs.nav3d.VineNav3DEnv`'s docstring holds the tables.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from vine_mujoco.config.obstacles import WORLD_BOUND
from vine_mujoco.config.obstacles3d import SceneObstacle3D
from vine_mujoco.config.task3d import Nav3DConfig
from vine_mujoco.core.geometry3d import surface_distances
from vine_mujoco.envs.observations import DISTANCE_BOUND

_STEER = (1.0, 0.0, -1.0)
FINE_STEER = 0.5
"""The fine actions' steering, a fraction of ``curvature_rate``."""
_FINE = ((FINE_STEER, 0.0), (-FINE_STEER, 0.0), (0.0, FINE_STEER), (0.0, -FINE_STEER))
N_COARSE3D = 18
"""The unit-rate actions 0-17 (``{+, 0, -}^2`` steering times grow)."""
ACTIONS3D = tuple((a, b, g) for a in _STEER for b in _STEER for g in (0.0, 1.0)) + tuple(
    (a, b, g) for a, b in _FINE for g in (0.0, 1.0)
)
"""The discrete actions: ``(steer1, steer2, grow)`` as fractions of ``curvature_rate``
(per component) and ``growth_rate``. Action ``6 i + 2 j + g`` (0-17) steers k1 by
``_STEER[i]``, k2 by ``_STEER[j]`` and grows if ``g``; action ``18 + 2 m + g`` (18-25)
steers by ``_FINE[m]``: k1 by +0.5, k1 by -0.5, k2 by +0.5, k2 by -0.5 (the other
component not at all) and grows if ``g``."""
_LAST = len(ACTIONS3D) - 1  # the highest discrete action
STATE_ENTRIES = 16
"""Entries of the observation before the surfaces."""
SURFACE_ENTRIES = 4
"""Entries per observed surface: the gap and the unit direction to it."""

Action3D = int | tuple[float, float, float]
"""A checked action: a discrete action's index, or a continuous action's three numbers."""


def action_space3d(c: Nav3DConfig) -> spaces.Discrete | spaces.Box:
    """``Discrete(26)``, or ``Box(-1, 1, (3,))`` float32 for ``action_space="continuous"``."""
    if c.action_space == "continuous":
        return spaces.Box(-1.0, 1.0, (3,), dtype=np.float32)
    return spaces.Discrete(len(ACTIONS3D))


def check_action3d(action: Any, continuous: bool) -> Action3D:
    """``action`` as an :data:`Action3D`.

    Raises:
        ValueError: Unless an integer in 0..25 (Python, numpy, or a one-element integer
            array), or with ``continuous`` three finite numbers in ``[-1, 1]``.
    """
    arr = np.asarray(action)
    if not continuous:
        if arr.shape not in ((), (1,)) or not np.issubdtype(arr.dtype, np.integer):
            raise ValueError(f"action must be an integer in 0..{_LAST}, got {action!r}")
        a = int(arr.reshape(()))
        if not 0 <= a < len(ACTIONS3D):
            raise ValueError(f"action must be an integer in 0..{_LAST}, got {a}")
        return a
    if arr.shape != (3,) or not np.issubdtype(arr.dtype, np.number):
        raise ValueError(
            f"action must be 3 numbers (steer1, steer2, grow) in [-1, 1], got {action!r}"
        )
    arr = arr.astype(float)
    if not np.all(np.isfinite(arr)) or np.any(np.abs(arr) > 1.0):
        raise ValueError(f"action must be finite and lie in [-1, 1]^3, got {arr.tolist()}")
    return (float(arr[0]), float(arr[1]), float(arr[2]))


def action_deltas3d(
    c: Nav3DConfig, a: Action3D, s: float, k: tuple[float, float]
) -> tuple[float, tuple[float, float]]:
    """``(ds, dk)`` of the checked action ``a`` over one step ``c.dt``, within the limits.

    The growth is at most ``s_max - s`` (m); the target ``k + dk`` stays in the disk
    ``|k| <= kappa_max`` (a step that would leave it ends on its rim, along the same
    direction from the origin).
    """
    r1, r2, grow = ACTIONS3D[a] if isinstance(a, int) else (a[0], a[1], 0.5 * (a[2] + 1.0))
    ds = min(grow * c.growth_rate * c.dt, c.s_max - s)
    step = c.curvature_rate * c.dt
    n1, n2 = k[0] + r1 * step, k[1] + r2 * step
    norm = math.hypot(n1, n2)
    if norm > c.kappa_max:
        n1, n2 = n1 * c.kappa_max / norm, n2 * c.kappa_max / norm
    return ds, (n1 - k[0], n2 - k[1])


def observation_space3d(c: Nav3DConfig) -> spaces.Box:
    """The observation space (float32; bounds as VineNav3DEnv's table)."""
    rate = math.sqrt(2.0) * c.curvature_rate
    far = 4 * WORLD_BOUND
    low = [0, -c.kappa_max, -c.kappa_max, 0, -rate, -rate] + [-far] * 3 + [-c.s_max] * 3
    high = [c.s_max, c.kappa_max, c.kappa_max, c.growth_rate, rate, rate] + [far] * 3
    high += [c.s_max] * 3
    low += [-1, -1, -1, 0] + [0, -1, -1, -1] * c.surfaces
    high += [1, 1, 1, DISTANCE_BOUND] + [c.ray_range, 1, 1, 1] * c.surfaces
    return spaces.Box(np.float32(low), np.float32(high), dtype=np.float32)


def nearest_surfaces3d(
    tip: NDArray, obstacles: tuple[SceneObstacle3D, ...], count: int, rr: float, far: float
) -> NDArray[np.float64]:
    """The ``count`` safe zones nearest ``tip`` (3,): rows ``(gap, ux, uy, uz)``, world frame.

    ``gap`` is the distance from the tip to the safe zone (``r_r`` from the surface; 0 in
    contact), ``u`` the unit direction from the tip to the surface's nearest point; a zone
    farther than ``far``, or none, reads ``(far, 0, 0, 0)``. Nearest first.
    """
    out = np.zeros((count, SURFACE_ENTRIES))
    out[:, 0] = far
    if not obstacles:
        return out
    dist, normal = surface_distances(tip[None], obstacles)
    gaps = np.maximum(dist[:, 0] - rr, 0.0)
    for row, k in enumerate(np.argsort(gaps, kind="stable")[:count]):
        if gaps[k] < far:
            out[row] = (gaps[k], *(-normal[k, 0]))
    return out


def observe3d(
    c: Nav3DConfig,
    state: tuple[float, tuple[float, float], tuple[float, float, float]],
    points: NDArray,
    goal: NDArray,
    obstacles: tuple[SceneObstacle3D, ...],
    rotation: NDArray,
    origin: NDArray,
) -> NDArray[np.float32]:
    """The observation of the current state (VineNav3DEnv's table).

    Args:
        c: The task.
        state: ``(s, k, (ds/dt, dk1/dt, dk2/dt))``: length (m), target curvature vector
            (1/m) and the rates achieved in the last step.
        points: The backbone (n + 1, 3) in the world (m), tip last.
        goal: The goal (3,) in the world (m).
        obstacles: The episode's obstacles (world frame).
        rotation: The base's rotation (3, 3) (columns: its axes in the world).
        origin: The base's position (3,) (m).
    """
    s, k, rates = state
    tip = points[-1]
    chord = tip - points[-2]
    tangent = chord / np.linalg.norm(chord)
    near = nearest_surfaces3d(tip, obstacles, c.surfaces, c.vine.robot_radius, c.ray_range)
    near[:, 1:] = near[:, 1:] @ rotation  # directions in the base's frame
    d = float(np.linalg.norm(goal - tip))
    head = [s, k[0], k[1], *rates]
    frame = np.concatenate([(goal - tip) @ rotation, (tip - origin) @ rotation, tangent @ rotation])
    return np.concatenate([head, frame, [d], near.ravel()]).astype(np.float32)


__all__ = [
    "ACTIONS3D",
    "FINE_STEER",
    "N_COARSE3D",
    "STATE_ENTRIES",
    "SURFACE_ENTRIES",
    "action_deltas3d",
    "action_space3d",
    "check_action3d",
    "nearest_surfaces3d",
    "observation_space3d",
    "observe3d",
]
