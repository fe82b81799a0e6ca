"""The registered ids, one per set of dynamics, and the retired ones that refuse.

Gymnasium's rule: an id names one set of dynamics; a change that alters any trajectory
registers the next version (:class:`~vine_mujoco.envs.nav.VineNavEnv`'s docstring has the
version table). A retired version stays registered with an entry point that raises
``gymnasium.error.DeprecatedEnv``, one line naming its successor and why it was retired;
there is one set of dynamics in the code, the current one's.
"""

from __future__ import annotations

from typing import Any, NoReturn

import gymnasium as gym

ENV_ID = "vine_mujoco/VineNav-v1"
"""The paper's task: the dynamics of vine_mujoco 0.13."""
GOAL_ENV_ID = "vine_mujoco/VineNavGoal-v1"
"""Its goal-conditioned form (for HER), the same dynamics."""
MAX_EPISODE_STEPS = 100
"""Steps per episode of the registered ids (Gymnasium's ``TimeLimit``)."""

RETIRED = {
    "vine_mujoco/VineNav-v0": ENV_ID,
    "vine_mujoco/VineNavGoal-v0": GOAL_ENV_ID,
}
"""Retired id: the id that replaced it."""


def retired_message(old_id: str) -> str:
    """The one-line refusal of the retired ``old_id`` (a key of :data:`RETIRED`)."""
    return (
        f"{old_id} is retired: its dynamics changed under the same id in vine_mujoco 0.3, "
        "0.5, 0.6, 0.10, 0.11, 0.12 and 0.13 (VineNavEnv's version table); use "
        f"{RETIRED[old_id]}, which names the dynamics of 0.13 on"
    )


def refuse_vine_nav_v0(**kwargs: Any) -> NoReturn:
    """Entry point of ``vine_mujoco/VineNav-v0``: refuses (any keyword arguments).

    Raises:
        gymnasium.error.DeprecatedEnv: Always, naming ``vine_mujoco/VineNav-v1``.
    """
    raise gym.error.DeprecatedEnv(retired_message("vine_mujoco/VineNav-v0"))


def refuse_vine_nav_goal_v0(**kwargs: Any) -> NoReturn:
    """Entry point of ``vine_mujoco/VineNavGoal-v0``: refuses (any keyword arguments).

    Raises:
        gymnasium.error.DeprecatedEnv: Always, naming ``vine_mujoco/VineNavGoal-v1``.
    """
    raise gym.error.DeprecatedEnv(retired_message("vine_mujoco/VineNavGoal-v0"))


def register_envs() -> None:
    """Register the current ids (``MAX_EPISODE_STEPS`` steps each) and the retired ones, once."""
    for env_id, entry in (
        (ENV_ID, "vine_mujoco.envs.nav:VineNavEnv"),
        (GOAL_ENV_ID, "vine_mujoco.envs.goal_env:GoalVineNavEnv"),
    ):
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry, max_episode_steps=MAX_EPISODE_STEPS)
    for env_id, entry in (
        ("vine_mujoco/VineNav-v0", "vine_mujoco.envs.versions:refuse_vine_nav_v0"),
        ("vine_mujoco/VineNavGoal-v0", "vine_mujoco.envs.versions:refuse_vine_nav_goal_v0"),
    ):
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry)


__all__ = [
    "ENV_ID",
    "GOAL_ENV_ID",
    "MAX_EPISODE_STEPS",
    "RETIRED",
    "refuse_vine_nav_goal_v0",
    "refuse_vine_nav_v0",
    "register_envs",
]
