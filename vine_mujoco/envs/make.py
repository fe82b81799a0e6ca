"""Building the env a :class:`~vine_mujoco.config.task.NavConfig` describes."""

from __future__ import annotations

from dataclasses import fields
from typing import Any

from vine_mujoco.config.task import NavConfig
from vine_mujoco.envs.goal_env import GoalVineNavEnv
from vine_mujoco.envs.nav import VineNavEnv


def make_env(config: NavConfig, **kwargs: Any) -> VineNavEnv:
    """The env of ``config``: :class:`GoalVineNavEnv` for ``observation="goal"``.

    Any other observation gives a :class:`VineNavEnv`.

    Args:
        config: The task, every field passed to the env.
        **kwargs: The rendering arguments (``render_mode``, ``width``, ``height``).

    Raises:
        ValueError: As the env's constructor.
    """
    cls = GoalVineNavEnv if config.observation == "goal" else VineNavEnv
    return cls(**kwargs, **{f.name: getattr(config, f.name) for f in fields(NavConfig)})
