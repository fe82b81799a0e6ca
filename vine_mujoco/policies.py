"""Baseline policies for :class:`~vine_mujoco.envs.VineNavEnv`, and SB3 models as policies.

A policy is a callable ``policy(obs, env) -> action``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.envs.nav import VineNavEnv
from vine_mujoco.envs.scenarios import Policy

__all__ = ["Policy", "greedy_policy", "make_policy", "random_policy", "sb3_policy"]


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


def sb3_policy(path: str | Path) -> Policy:
    """A saved Stable-Baselines3 model (``.zip``), acting deterministically.

    Raises:
        ValueError: If the file does not exist or is not a model SB3 can load.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"policy: model file {str(path)!r} does not exist")
    from stable_baselines3 import DQN

    try:
        model = DQN.load(str(path), device="cpu")
    except Exception as exc:  # noqa: BLE001 - SB3 raises many types for bad files
        raise ValueError(f"policy: {str(path)!r} is not a loadable SB3 DQN model ({exc})") from None
    return lambda obs, env: int(model.predict(obs, deterministic=True)[0])


def make_policy(name: str, seed: int | None = None) -> Policy:
    """``"random"``, ``"greedy"`` or a path to an SB3 ``.zip``."""
    if name == "random":
        return random_policy(seed)
    if name == "greedy":
        return greedy_policy()
    if name.endswith(".zip"):
        return sb3_policy(name)
    raise ValueError(f"policy must be 'random', 'greedy' or a path to an SB3 .zip, got {name!r}")
