"""Gymnasium environments, registered by ``import vine_mujoco``.

``vine_mujoco/VineNav-v2`` is the paper's task (:class:`VineNavEnv`);
``vine_mujoco/VineNavGoal-v2`` its goal-conditioned form (:class:`GoalVineNavEnv`, for
HER). The v0 ids are registered to refuse (:mod:`~vine_mujoco.envs.versions`).

Modules: :mod:`~vine_mujoco.envs.nav` (the env), :mod:`~vine_mujoco.envs.goal_env`,
:mod:`~vine_mujoco.envs.backends`, :mod:`~vine_mujoco.envs.observations`,
:mod:`~vine_mujoco.envs.actions`, :mod:`~vine_mujoco.envs.rewards`,
:mod:`~vine_mujoco.envs.hooks` (planner hooks), :mod:`~vine_mujoco.envs.goals` (goal
sampling), :mod:`~vine_mujoco.envs.episodes` (the episode loop),
:mod:`~vine_mujoco.envs.rendering`, :mod:`~vine_mujoco.envs.make` (the env of a
:class:`NavConfig`) and :mod:`~vine_mujoco.envs.versions` (the ids).
"""

from vine_mujoco.config.task import NavConfig
from vine_mujoco.envs.goal_env import GoalVineNavEnv
from vine_mujoco.envs.make import make_env
from vine_mujoco.envs.nav import VineNavEnv
from vine_mujoco.envs.versions import ENV_ID, GOAL_ENV_ID, register_envs

__all__ = [
    "ENV_ID",
    "GOAL_ENV_ID",
    "GoalVineNavEnv",
    "NavConfig",
    "VineNavEnv",
    "make_env",
    "register_envs",
]
