"""Gymnasium environments; ``import vine_mujoco`` registers ``vine_mujoco/VineNav-v0``."""

from vine_mujoco.config.task import NavConfig
from vine_mujoco.envs.nav import VineNavEnv

ENV_ID = "vine_mujoco/VineNav-v0"

__all__ = ["ENV_ID", "NavConfig", "VineNavEnv", "register_envs"]


def register_envs() -> None:
    """Register ``vine_mujoco/VineNav-v0`` (100 steps per episode) once."""
    import gymnasium as gym

    if ENV_ID not in gym.registry:
        gym.register(
            id=ENV_ID,
            entry_point="vine_mujoco.envs.nav:VineNavEnv",
            max_episode_steps=100,
        )
