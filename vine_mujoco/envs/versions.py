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

ENV_ID = "vine_mujoco/VineNav-v2"
"""The paper's task: the dynamics of vine_mujoco 0.15."""
GOAL_ENV_ID = "vine_mujoco/VineNavGoal-v2"
"""Its goal-conditioned form (for HER), the same dynamics."""
ENV3D_ID = "vine_mujoco/VineNav3D-v0"
"""The task in space (:class:`~vine_mujoco.envs.nav3d.VineNav3DEnv`), MuJoCo backend."""
MAX_EPISODE_STEPS = 100
"""Steps per episode of the registered ids (Gymnasium's ``TimeLimit``)."""

_V0_WHY = (
    "its dynamics changed under the same id in vine_mujoco 0.3, 0.5, 0.6, 0.10, 0.11, 0.12 and 0.13"
)
_V1_WHY = (
    "it named the dynamics of vine_mujoco 0.13-0.14, and 0.15 changed them in narrow "
    "cases (a tip grown exactly to its first touch while steering; a steered tip resting "
    "on an obstacle on the analytic backend)"
)
RETIRED = {
    "vine_mujoco/VineNav-v0": (ENV_ID, _V0_WHY),
    "vine_mujoco/VineNavGoal-v0": (GOAL_ENV_ID, _V0_WHY),
    "vine_mujoco/VineNav-v1": (ENV_ID, _V1_WHY),
    "vine_mujoco/VineNavGoal-v1": (GOAL_ENV_ID, _V1_WHY),
}
"""Retired id: the id that replaced it, and why it was retired."""


def retired_message(old_id: str) -> str:
    """The one-line refusal of the retired ``old_id`` (a key of :data:`RETIRED`)."""
    new_id, why = RETIRED[old_id]
    return (
        f"{old_id} is retired: {why} (VineNavEnv's version table); use {new_id}, which "
        "names the dynamics of 0.15 on"
    )


def refuse_retired(old_id: str) -> Any:
    """The entry point of the retired ``old_id``: it refuses, whatever its arguments.

    Raises:
        gymnasium.error.DeprecatedEnv: When called, naming the id that replaced it.
    """

    def refuse(**kwargs: Any) -> NoReturn:
        raise gym.error.DeprecatedEnv(retired_message(old_id))

    return refuse


def register_envs() -> None:
    """Register the current ids (``MAX_EPISODE_STEPS`` steps each) and the retired ones, once."""
    for env_id, entry in (
        (ENV_ID, "vine_mujoco.envs.nav:VineNavEnv"),
        (GOAL_ENV_ID, "vine_mujoco.envs.goal_env:GoalVineNavEnv"),
        (ENV3D_ID, "vine_mujoco.envs.nav3d:make_vine_nav3d"),  # render_mode="human": its error
    ):
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry, max_episode_steps=MAX_EPISODE_STEPS)
    for env_id in RETIRED:
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=refuse_retired(env_id))


__all__ = [
    "ENV3D_ID",
    "ENV_ID",
    "GOAL_ENV_ID",
    "MAX_EPISODE_STEPS",
    "RETIRED",
    "refuse_retired",
    "register_envs",
]
