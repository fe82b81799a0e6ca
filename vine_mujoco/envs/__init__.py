"""Gymnasium environments, registered by ``import vine_mujoco``.

``vine_mujoco/VineNav-v0`` is the paper's task; ``vine_mujoco/VineNavGoal-v0`` its
goal-conditioned form (for HER).
"""

from vine_mujoco.config.task import NavConfig
from vine_mujoco.envs.goal_env import GoalVineNavEnv
from vine_mujoco.envs.nav import VineNavEnv

ENV_ID = "vine_mujoco/VineNav-v0"
GOAL_ENV_ID = "vine_mujoco/VineNavGoal-v0"

__all__ = ["ENV_ID", "GOAL_ENV_ID", "GoalVineNavEnv", "NavConfig", "VineNavEnv", "register_envs"]


def register_envs() -> None:
    """Register ``vine_mujoco/VineNav-v0`` and ``VineNavGoal-v0`` (100 steps each) once."""
    import gymnasium as gym

    for env_id, entry in (
        (ENV_ID, "vine_mujoco.envs.nav:VineNavEnv"),
        (GOAL_ENV_ID, "vine_mujoco.envs.goal_env:GoalVineNavEnv"),
    ):
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry, max_episode_steps=100)
