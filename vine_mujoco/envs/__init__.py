"""Gymnasium environments, registered by ``import vine_mujoco``.

``vine_mujoco/VineNav-v2`` is the paper's task (:class:`VineNavEnv`);
``vine_mujoco/VineNavGoal-v2`` its goal-conditioned form (:class:`GoalVineNavEnv`, for
HER); ``vine_mujoco/VineNav3D-v0`` the task in space (:class:`VineNav3DEnv`). The
planar v0 and v1 ids are registered to refuse (:mod:`~vine_mujoco.envs.versions`).

Modules: :mod:`~vine_mujoco.envs.nav` (the env), :mod:`~vine_mujoco.envs.goal_env`,
:mod:`~vine_mujoco.envs.backends`, :mod:`~vine_mujoco.envs.observations`,
:mod:`~vine_mujoco.envs.actions`, :mod:`~vine_mujoco.envs.rewards`,
:mod:`~vine_mujoco.envs.hooks` (planner hooks), :mod:`~vine_mujoco.envs.goals` (goal
sampling), :mod:`~vine_mujoco.envs.episodes` (the episode loop),
:mod:`~vine_mujoco.envs.rendering`, :mod:`~vine_mujoco.envs.make` (the env of a
:class:`NavConfig`), :mod:`~vine_mujoco.envs.versions` (the ids), and in 3D
:mod:`~vine_mujoco.envs.nav3d`, :mod:`~vine_mujoco.envs.spaces3d` and
:mod:`~vine_mujoco.envs.rendering3d`.
"""

from vine_mujoco.config.task import NavConfig
from vine_mujoco.envs.goal_env import GoalVineNavEnv
from vine_mujoco.envs.make import make_env
from vine_mujoco.envs.nav import VineNavEnv
from vine_mujoco.envs.nav3d import VineNav3DEnv
from vine_mujoco.envs.versions import ENV3D_ID, ENV_ID, GOAL_ENV_ID, register_envs

__all__ = [
    "ENV3D_ID",
    "ENV_ID",
    "GOAL_ENV_ID",
    "GoalVineNavEnv",
    "NavConfig",
    "VineNav3DEnv",
    "VineNavEnv",
    "make_env",
    "register_envs",
]
