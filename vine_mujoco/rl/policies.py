"""Baseline policies for :class:`~vine_mujoco.envs.VineNavEnv`, and SB3 models as policies.

A policy is a callable ``policy(obs, env) -> action``.
"""

from __future__ import annotations

import difflib
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.task import POLICIES
from vine_mujoco.envs.episodes import Policy
from vine_mujoco.envs.nav import VineNavEnv
from vine_mujoco.rl.agents import (
    agent_env_options,
    load_agent,
    model_actor,
    shipped_agent_name,
    shipped_agents,
)

__all__ = [
    "POLICIES",
    "Policy",
    "greedy_policy",
    "make_policy",
    "policy_env_options",
    "random_policy",
    "sb3_policy",
]


def random_policy(seed: int | None = None) -> Policy:
    """Uniformly random actions from its own seeded generator."""
    rng = np.random.default_rng(seed)
    return lambda obs, env: int(rng.integers(6))


def greedy_policy() -> Policy:
    """One-step look-ahead: the action whose next tip is nearest the goal (ties: lowest)."""

    def act(obs: NDArray, env: VineNavEnv) -> int:
        base = env.unwrapped if hasattr(env, "unwrapped") else env
        return int(np.argmin([base.peek_distance(a) for a in range(6)]))

    return act


def sb3_policy(path: str | Path, env: VineNavEnv | None = None) -> Policy:
    """A saved Stable-Baselines3 model (``.zip``), acting deterministically.

    Args:
        path: The model zip.
        env: When given, the model's action and observation spaces must fit it.

    Raises:
        ValueError: If the file does not exist, is not a model SB3 can load, or does
            not fit ``env``.
    """
    spaces = {}
    if env is not None:
        spaces = {"action_space": env.action_space, "observation_space": env.observation_space}
    try:
        model = load_agent(path, **spaces)
    except ValueError as exc:
        raise ValueError(f"policy: {exc}") from None
    return model_actor(model)


def policy_env_options(name: str) -> dict[str, Any]:
    """The env options policy ``name`` acts in: a model zip's own, else the paper's.

    Returns:
        ``{"action_space": ..., "observation": ...}`` (NavConfig fields).

    Raises:
        ValueError: ``policy: ...`` for a model file that is missing or not a model.
    """
    if name in POLICIES:
        return {"action_space": "discrete", "observation": "paper"}
    _check_agent_name(name)
    try:
        return agent_env_options(name)
    except ValueError as exc:
        raise ValueError(f"policy: {exc}") from None


def make_policy(name: str, seed: int | None = None, env: VineNavEnv | None = None) -> Policy:
    """``"random"``, ``"greedy"``, a shipped agent's name or a path to an SB3 ``.zip``.

    An agent is checked against ``env`` when given.
    """
    if name == "random":
        return random_policy(seed)
    if name == "greedy":
        return greedy_policy()
    _check_agent_name(name)
    return sb3_policy(name, env)


def _check_agent_name(name: str) -> None:
    """Refuse a policy name that is no built-in, no ``.zip`` and no shipped agent.

    The message lists the shipped agents and, for a near miss, the likely one.
    """
    if name.endswith(".zip") or shipped_agent_name(name) is not None:
        return
    shipped = shipped_agents()
    close = difflib.get_close_matches(name.lower(), [*POLICIES, *shipped], n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    what = f"{name!r}, a file that is not a .zip" if Path(name).is_file() else repr(name)
    raise ValueError(
        f"policy must be one of {list(POLICIES)}, a shipped agent ({', '.join(shipped)}) or "
        f"a path to an SB3 .zip, got {what}{hint}"
    )
