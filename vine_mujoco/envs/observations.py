"""The env's observations: their spaces and their values, for each ``NavConfig.observation``.

``"paper"``: the paper's 9-D vector; ``"scene"``: it and range readings from the tip;
``"surfaces"``: it and the obstacle surfaces nearest the tip; ``"obstacles"``: it, the
goal in the tip's frame, the tip's pose and the obstacles nearest the tip listed in the
tip's frame; ``"goal"``: Gymnasium's goal-conditioned mapping.
:class:`~vine_mujoco.envs.nav.VineNavEnv`'s docstring holds the tables (entries, units,
bounds); :func:`observation_kind` tells the kinds apart from a space alone (for saved
agents).
"""

from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces
from numba import njit
from numpy.typing import NDArray

from vine_mujoco.config.task import WORLD_BOUND, NavConfig
from vine_mujoco.core.compiled import EntryPoints
from vine_mujoco.core.geometry import nearest_foot
from vine_mujoco.core.zones import nearest_surfaces, nearest_zones, ray_ranges
from vine_mujoco.envs.backends import Backend

GOAL_FREE = np.array([0, 1, 2, 3, 6, 7])
"""Entries of the paper's observation that do not depend on the goal (``observation="goal"``:
s, kappa, ds/dt, dkappa/dt, x_o, y_o)."""

DISTANCE_BOUND = 30.0
"""Upper bound of the observed tip-goal distance (m)."""
POSE_ENTRIES = 6
"""Entries of ``observation="obstacles"`` after the paper's 9, before the obstacle list:
the goal in the tip's frame (x, y), cos and sin of the tip's heading, the tip (x, y)."""
ZONE_ENTRIES = 7
"""Entries per listed obstacle of ``observation="obstacles"``
(:func:`~vine_mujoco.core.zones.nearest_zones`)."""


def observation_kind(space: spaces.Space) -> str:
    """Which ``NavConfig.observation`` the env's observation space ``space`` is.

    A mapping is ``"goal"``; a vector of the paper's 9 ``"paper"``; longer,
    ``"obstacles"`` when the entry after the 9 (the goal's x in the tip's frame) has a
    negative lower bound, ``"surfaces"`` when the entries after the 9 are triples whose
    second (a bearing's cosine) has the lower bound -1, else ``"scene"`` (range readings,
    bounded below by 0).
    """
    if isinstance(space, spaces.Dict):
        return "goal"
    if space.shape[0] <= 9:
        return "paper"
    if space.low[9] < 0.0:
        return "obstacles"
    return "surfaces" if space.shape[0] > 10 and space.low[10] < 0.0 else "scene"


def observation_space(c: NavConfig) -> spaces.Box | spaces.Dict:
    """The observation space of the task ``c`` (float32; bounds as the docstring's tables)."""
    low = np.array(
        [0, -c.kappa_max, 0, -c.curvature_rate] + [-WORLD_BOUND] * 4 + [0], dtype=np.float32
    )
    high = np.array(
        [c.s_max, c.kappa_max, c.growth_rate, c.curvature_rate]
        + [WORLD_BOUND] * 4
        + [DISTANCE_BOUND],
        dtype=np.float32,
    )
    if c.observation == "scene":
        low = np.concatenate([low, np.zeros(c.rays, dtype=np.float32)])
        high = np.concatenate([high, np.full(c.rays, c.ray_range, dtype=np.float32)])
    if c.observation == "surfaces":
        low = np.concatenate([low, np.tile(np.float32([0, -1, -1]), c.surfaces)])
        high = np.concatenate([high, np.tile(np.float32([c.ray_range, 1, 1]), c.surfaces)])
    if c.observation == "obstacles":
        far, w = 4 * WORLD_BOUND, WORLD_BOUND
        pose_low = np.float32([-far, -far, -1, -1, -w, -w])
        zone_low = np.float32([0, -far, -far, -far, -far, 0, 0])
        zone_high = np.float32([far, far, far, far, far, w, 1])
        low = np.concatenate([low, pose_low, np.tile(zone_low, c.surfaces)])
        high = np.concatenate([high, -pose_low, np.tile(zone_high, c.surfaces)])
    if c.observation != "goal":
        return spaces.Box(low, high, dtype=np.float32)
    world = np.full(2, WORLD_BOUND, dtype=np.float32)
    return spaces.Dict(
        {
            "observation": spaces.Box(low[GOAL_FREE], high[GOAL_FREE], dtype=np.float32),
            "achieved_goal": spaces.Box(-world, world, dtype=np.float32),
            "desired_goal": spaces.Box(-world, world, dtype=np.float32),
        }
    )


@njit(cache=True)
def _paper_observation(
    s: float,
    kappa: float,
    ds_rate: float,
    dk_rate: float,
    xg: float,
    yg: float,
    x: float,
    y: float,
    axes: NDArray,
    reach: NDArray,
    d: float,
) -> NDArray[np.float32]:
    """The paper's observation (float32): the obstacle is the zone nearest the tip ``(x, y)``.

    Its centre, a wall's nearest centre-line point (:func:`nearest_foot`); (0, 0)
    without obstacles. One compiled call for what the env would do in several.
    """
    xo = yo = 0.0
    if reach.size:
        xo, yo = nearest_foot(x, y, axes, reach)
    obs = np.empty(9, np.float32)
    obs[0], obs[1], obs[2], obs[3], obs[4] = s, kappa, ds_rate, dk_rate, xg
    obs[5], obs[6], obs[7], obs[8] = yg, xo, yo, d
    return obs


_PAPER_OBSERVATION = EntryPoints(_paper_observation)
"""Its entry point: floats and the safe zones (the same types on every call)."""


def observe(
    c: NavConfig,
    backend: Backend,
    zones: tuple[NDArray, NDArray],
    s: float,
    kappa: float,
    rates: tuple[float, float],
    goal: NDArray,
    d: float,
) -> NDArray[np.float32] | dict[str, NDArray[np.float32]]:
    """The observation of task ``c`` in the current state, an element of its space.

    Args:
        c: The task (its ``observation``, ``rays``, ``surfaces``, ``ray_range``).
        backend: The vine (its tip, after a reset, and heading).
        zones: The obstacles' safe zones ``(axes, reach)``
            (:func:`~vine_mujoco.core.zones.safe_zones`).
        s: Length grown (m).
        kappa: Target curvature (1/m).
        rates: ``(ds/dt, dkappa/dt)`` achieved in the last step (m/s, 1/m/s).
        goal: The goal (x, y) (m).
        d: The tip-goal distance (m).
    """
    (ds, dk), (xg, yg), (x, y) = rates, goal.tolist(), backend.tip.tolist()
    args = (float(s), float(kappa), float(ds), float(dk), xg, yg, x, y, *zones, float(d))
    obs = _PAPER_OBSERVATION.entry(None, args)(*args)
    if c.observation == "paper":
        return obs
    if c.observation == "scene":
        rays = ray_ranges(backend.tip, backend.heading(), c.rays, c.ray_range, *zones)
        return np.concatenate([obs, rays.astype(np.float32)])
    if c.observation == "surfaces":
        near = nearest_surfaces(backend.tip, backend.heading(), c.surfaces, c.ray_range, *zones)
        return np.concatenate([obs, near.ravel().astype(np.float32)])
    if c.observation == "obstacles":
        tip, h = backend.tip, backend.heading()
        near = nearest_zones(tip, h, c.surfaces, *zones)
        ch, sh = math.cos(h), math.sin(h)
        gx, gy = xg - x, yg - y
        pose = [ch * gx + sh * gy, -sh * gx + ch * gy, ch, sh, x, y]  # goal in the tip frame
        return np.concatenate([obs, np.float32(pose), near.ravel().astype(np.float32)])
    return {
        "observation": obs[GOAL_FREE],
        "achieved_goal": backend.tip.astype(np.float32),
        "desired_goal": obs[4:6].copy(),
    }


__all__ = [
    "GOAL_FREE",
    "POSE_ENTRIES",
    "ZONE_ENTRIES",
    "observation_kind",
    "observation_space",
    "observe",
]
