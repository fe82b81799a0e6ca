"""Saved agents: load an SB3 model zip, checked against the env it will act in.

Agents saved by vine_mujoco 0.1 pickled their observation features, replay buffer
and exploration schedule under the module ``vine_mujoco.train``, which is now
:mod:`vine_mujoco.rl.train` and its neighbours; :func:`load_agent` maps that old path
while it unpickles, so older zips (the shipped agents among them) load unchanged.
"""

from __future__ import annotations

import sys
import types
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from gymnasium import spaces
from stable_baselines3 import DQN
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.save_util import load_from_zip_file

from vine_mujoco.rl.buffers import MirroredReplayBuffer
from vine_mujoco.rl.callbacks import EpisodeEpsilon
from vine_mujoco.rl.features import ObservationFeatures

LEGACY_MODULES = {
    "vine_mujoco.train": {
        "ObservationFeatures": ObservationFeatures,
        "MirroredReplayBuffer": MirroredReplayBuffer,
        "EpisodeEpsilon": EpisodeEpsilon,
    }
}
"""Module paths of vine_mujoco 0.1 and the classes they held."""


@contextmanager
def legacy_module_paths() -> Iterator[None]:
    """Make the module paths of :data:`LEGACY_MODULES` importable while unpickling."""
    added = []
    for name, members in LEGACY_MODULES.items():
        if name not in sys.modules:
            module = types.ModuleType(name, "vine_mujoco 0.1 path, kept for loading old agents")
            module.__dict__.update(members)
            sys.modules[name] = module
            added.append(name)
    try:
        yield
    finally:
        for name in added:
            sys.modules.pop(name, None)


def _check_spaces(
    path: Path,
    model_action: spaces.Space,
    model_observation: spaces.Space,
    action_space: spaces.Space | None,
    observation_space: spaces.Space | None,
) -> None:
    if action_space is not None and model_action != action_space:
        raise ValueError(
            f"model {str(path)!r} acts in {model_action}, but the env's action space "
            f"is {action_space}"
        )
    if observation_space is not None and model_observation.shape != observation_space.shape:
        raise ValueError(
            f"model {str(path)!r} observes shape {model_observation.shape}, but the "
            f"env's observation has shape {observation_space.shape}"
        )


def _existing(path: str | Path) -> Path:
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"model file {str(path)!r} does not exist")
    return path


def check_agent_file(
    path: str | Path,
    action_space: spaces.Space | None = None,
    observation_space: spaces.Space | None = None,
) -> None:
    """Check that ``path`` is a saved SB3 agent for these spaces, without building it.

    Raises:
        ValueError: As :func:`load_agent`.
    """
    path = _existing(path)
    try:
        with legacy_module_paths():
            data, _, _ = load_from_zip_file(str(path), device="cpu")
        model_action, model_observation = data["action_space"], data["observation_space"]
    except Exception as exc:  # noqa: BLE001 - SB3 raises many types for bad files
        raise ValueError(f"{str(path)!r} is not a loadable SB3 model ({exc})") from None
    _check_spaces(path, model_action, model_observation, action_space, observation_space)


def load_agent(
    path: str | Path,
    action_space: spaces.Space | None = None,
    observation_space: spaces.Space | None = None,
    **kwargs: Any,
) -> BaseAlgorithm:
    """Load a saved SB3 DQN agent; check its spaces against the env's.

    Args:
        path: The model ``.zip``.
        action_space: The env's action space; the agent's must equal it.
        observation_space: The env's observation space; the agent's must have its shape.
        **kwargs: Passed to SB3's ``load`` (``env``, ``device``, ...); ``device``
            defaults to ``"cpu"``.

    Raises:
        ValueError: If the file does not exist, is not a loadable model, or was trained
            for other spaces.
    """
    path = _existing(path)
    kwargs.setdefault("device", "cpu")
    try:
        with legacy_module_paths():
            model = DQN.load(str(path), **kwargs)
    except Exception as exc:  # noqa: BLE001 - SB3 raises many types for bad files
        raise ValueError(f"{str(path)!r} is not a loadable SB3 DQN model ({exc})") from None
    _check_spaces(
        path, model.action_space, model.observation_space, action_space, observation_space
    )
    return model
