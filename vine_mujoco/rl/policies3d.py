"""Policies for :class:`~vine_mujoco.envs.VineNav3DEnv`: planner, greedy, random, SB3 model.

A policy is a callable ``policy(obs, env) -> action``, as in 2D. The planner is the 3D
lattice search's (:mod:`vine_mujoco.rl.planning3d`), searched once per task and cached.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from vine_mujoco.envs.episodes import Policy
from vine_mujoco.envs.nav3d import VineNav3DEnv
from vine_mujoco.envs.spaces3d import ACTIONS3D, N_COARSE3D
from vine_mujoco.rl.agents import load_agent, model_actor, shipped_agent_name, shipped_agents

POLICIES3D = ("planner", "greedy", "random")
"""The built-in 3D policies: the lattice planner, the one-step greedy rule, uniform random."""

PLANNER_STEPS3D = 100
"""The planner policy's depth limit: ``VineNav3D-v0``'s episode length."""

SHIPPED3D_PREFIX = "3d-"
"""The shipped agents of VineNav3D: ``3d-varying-goal``, ``3d-obstacle``."""

OBS3D_FIXED = 16
"""Entries of the 3D observation before its ``surfaces`` quadruples."""


def random_policy3d(seed: int | None = None) -> Policy:
    """Uniform random actions (an index, or a point of the box) from its own generator."""
    rng = np.random.default_rng(seed)

    def act(obs: NDArray, env: Any) -> int | NDArray[np.float32]:
        space = env.action_space
        if isinstance(space, spaces.Discrete):
            return int(rng.integers(space.n))
        return rng.uniform(-1.0, 1.0, space.shape).astype(np.float32)

    return act


def greedy_policy3d() -> Policy:
    """One-step look-ahead over the 26 discrete actions: the next tip nearest the goal.

    Ties go to the lowest index. Each step tries every action
    (:meth:`VineNav3DEnv.peek_distance`), so it costs 26 settles.
    """

    def act(obs: NDArray, env: Any) -> int:
        base = env.unwrapped
        if not isinstance(base.action_space, spaces.Discrete):
            raise ValueError("policy greedy needs the discrete action space")
        return int(np.argmin([base.peek_distance(a) for a in range(base.action_space.n)]))

    return act


def policy3d_env_options(name: str) -> dict[str, Any]:
    """The :class:`~vine_mujoco.config.task3d.Nav3DConfig` options policy ``name`` acts in.

    A built-in acts in the discrete env; a model zip in the action space it was saved
    with and its number of ``surfaces``.

    Raises:
        ValueError: ``policy: ...`` for a name that is no built-in and no loadable model
            of a 3D env (a planar shipped agent included).
    """
    if name in POLICIES3D:
        return {"action_space": "discrete"}
    model = _load(name)
    obs, act = model.observation_space, model.action_space
    surfaces, rest = divmod(int(np.prod(obs.shape)) - OBS3D_FIXED, 4)
    # a model of the unit-rate actions 0-17 alone acts in the 26-action env unchanged
    discrete = isinstance(act, spaces.Discrete) and act.n in (N_COARSE3D, len(ACTIONS3D))
    box = isinstance(act, spaces.Box) and act.shape == (3,)
    if not isinstance(obs, spaces.Box) or surfaces < 1 or rest or not (discrete or box):
        raise ValueError(
            f"policy: {name!r} was not trained on VineNav3D (its spaces: {act}, {obs})"
        )
    return {"action_space": "discrete" if discrete else "continuous", "surfaces": surfaces}


def make_policy3d(name: str, seed: int | None, env: VineNav3DEnv) -> Policy:
    """``"planner"``, ``"random"``, ``"greedy"``, a shipped 3D agent or an SB3 ``.zip``.

    The planner searches ``env``'s task (its obstacles fixed) to :data:`PLANNER_STEPS3D`
    steps, or reads the search from the cache.

    Raises:
        ValueError: ``policy: ...`` for an unknown name, a file that is not a model, or
            a model of other spaces than ``env``'s.
    """
    if name == "planner":
        from vine_mujoco.rl.planning3d import PlannerPolicy3D, cached_search3d

        base = env.unwrapped if hasattr(env, "unwrapped") else env
        if base.config.action_space != "discrete":
            raise ValueError("policy planner needs the discrete action space")
        return PlannerPolicy3D(cached_search3d(base.config, PLANNER_STEPS3D))
    if name == "random":
        return random_policy3d(seed)
    if name == "greedy":
        return greedy_policy3d()
    model = _load(name)
    if not _acts_in(model.action_space, env.action_space) or (
        model.observation_space.shape != env.observation_space.shape
    ):
        raise ValueError(
            f"policy: {name!r} was trained for {model.action_space}, "
            f"{model.observation_space}; this env has {env.action_space}, "
            f"{env.observation_space}"
        )
    return model_actor(model)


def _acts_in(space: spaces.Space, env_space: spaces.Space) -> bool:
    """Whether a model of action ``space`` acts in ``env_space``.

    The same space does, and so does ``Discrete(18)`` in VineNav3D's ``Discrete(26)``: its
    actions are the unit-rate actions 0-17, unchanged.
    """
    if space == env_space:
        return True
    return (
        isinstance(space, spaces.Discrete)
        and isinstance(env_space, spaces.Discrete)
        and (space.n, env_space.n) == (N_COARSE3D, len(ACTIONS3D))
    )


def _load(name: str):
    is_file = Path(name).is_file()
    shipped = None if is_file else shipped_agent_name(name)
    if shipped is not None and not shipped.startswith(SHIPPED3D_PREFIX):
        raise ValueError(
            f"policy: {name!r} is a planar shipped agent; the 3D ones are "
            f"{[a for a in shipped_agents() if a.startswith(SHIPPED3D_PREFIX)]}"
        )
    if shipped is None and not name.endswith(".zip"):
        raise ValueError(
            f"policy must be one of {list(POLICIES3D)}, a shipped 3D agent "
            f"({[a for a in shipped_agents() if a.startswith(SHIPPED3D_PREFIX)]}) or a path "
            f"to an SB3 .zip trained on VineNav3D, got {name!r}"
        )
    if shipped is None and not is_file:
        raise ValueError(f"policy: model file {name!r} does not exist")
    try:
        return load_agent(name)
    except ValueError as exc:
        raise ValueError(f"policy: {exc}") from None


__all__ = [
    "PLANNER_STEPS3D",
    "POLICIES3D",
    "greedy_policy3d",
    "make_policy3d",
    "policy3d_env_options",
    "random_policy3d",
]
