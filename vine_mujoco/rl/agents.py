"""Saved agents: load an SB3 model zip of any supported algorithm, checked against the env.

:data:`ALGORITHM_CLASSES` are the algorithms a preset can train (DQN on the discrete
actions; SAC, TD3, DDPG and sb3-contrib's TQC on ``action_space="continuous"``). A zip
says which one it holds by its policy class (TD3 and DDPG share one: DDPG is TD3 with
``policy_delay = 1`` and no target smoothing), so ``load_agent`` needs no algorithm
name.

A zip pickles the classes of its observation features, replay buffer and (DQN)
exploration schedule by module path: :mod:`~vine_mujoco.rl.features`,
:mod:`~vine_mujoco.rl.buffers` and :mod:`~vine_mujoco.rl.schedules`. Zips that name them
under ``vine_mujoco.train`` (vine_mujoco 0.1's path; the shipped fixed-goal, varying-goal
and obstacle agents) load through :data:`LEGACY_MODULES`, and zips that name
``vine_mujoco.rl.callbacks.EpisodeEpsilon`` (the shipped clutter agents) through that
module's name for it.
"""

from __future__ import annotations

import sys
import types
from collections.abc import Iterator
from contextlib import contextmanager
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray
from sb3_contrib import TQC
from stable_baselines3 import DDPG, DQN, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.save_util import load_from_zip_file

from vine_mujoco.envs.nav import observation_kind
from vine_mujoco.envs.observations import POSE_ENTRIES, ZONE_ENTRIES
from vine_mujoco.rl.buffers import MirroredReplayBuffer
from vine_mujoco.rl.features import ObservationFeatures
from vine_mujoco.rl.schedules import EpisodeEpsilon

LEGACY_MODULES = {
    "vine_mujoco.train": {
        "ObservationFeatures": ObservationFeatures,
        "MirroredReplayBuffer": MirroredReplayBuffer,
        "EpisodeEpsilon": EpisodeEpsilon,
    }
}
"""Module paths of vine_mujoco 0.1 and the classes they held."""

ALGORITHM_CLASSES: dict[str, type[BaseAlgorithm]] = {
    "DQN": DQN,
    "SAC": SAC,
    "TD3": TD3,
    "DDPG": DDPG,
    "TQC": TQC,
}
"""The SB3 classes of :data:`vine_mujoco.config.training.ALGORITHMS`."""
_POLICY_MODULES = {
    "stable_baselines3.dqn.": "DQN",
    "stable_baselines3.sac.": "SAC",
    "stable_baselines3.td3.": "TD3",
    "sb3_contrib.tqc.": "TQC",
}


def algorithm_of(data: dict[str, Any]) -> str | None:
    """The algorithm (a key of :data:`ALGORITHM_CLASSES`) of a saved model's data, or None."""
    module = getattr(data.get("policy_class"), "__module__", "") + "."
    for prefix, name in _POLICY_MODULES.items():
        if module.startswith(prefix):
            if (
                name == "TD3"
                and data.get("policy_delay") == 1
                and not data.get("target_noise_clip")
            ):
                return "DDPG"
            return name
    return None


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
    if observation_space is not None and (
        type(model_observation) is not type(observation_space)
        or model_observation.shape != observation_space.shape
    ):
        raise ValueError(
            f"model {str(path)!r} observes {_describe(model_observation)}, but the "
            f"env's observation is {_describe(observation_space)}"
        )


def _describe(space: spaces.Space) -> str:
    if isinstance(space, spaces.Dict):
        return f"a mapping of {sorted(space.spaces)}"
    return f"shape {space.shape}"


SHIPPED_PREFIX = "models/agents/"
"""The folder of the shipped agents in a clone of 0.13 and before: a path under it names a
shipped agent wherever the command runs."""


def _shipped_dir() -> Path:
    return Path(str(resources.files("vine_mujoco") / "agents"))


def shipped_agents() -> list[str]:
    """The names of the agents that ship with the package (``obstacle``, ``stages/clutter-1``)."""
    root = _shipped_dir()
    return sorted(p.relative_to(root).with_suffix("").as_posix() for p in root.rglob("*.zip"))


def shipped_agent_name(text: str | Path) -> str | None:
    """The shipped agent that ``text`` names, or None.

    A shipped agent is named by its name (``obstacle``, ``stages/clutter-1``), with or
    without ``.zip``, or by its 0.13 repository path (``models/agents/obstacle.zip``).
    """
    name = str(text).removeprefix(SHIPPED_PREFIX).removesuffix(".zip")
    return name if (_shipped_dir() / f"{name}.zip").is_file() else None


def agent_path(path: str | Path) -> Path:
    """The model zip that ``path`` names: a file, else a shipped agent's file.

    An existing file is used as it is; otherwise ``path`` may name a shipped agent
    (:func:`shipped_agent_name`), read from the installed package.

    Raises:
        ValueError: If it is neither, listing the shipped agents.
    """
    p = Path(path)
    if p.is_file():
        return p
    name = shipped_agent_name(path)
    if name is not None:
        return _shipped_dir() / f"{name}.zip"
    raise ValueError(
        f"model file {str(path)!r} does not exist and names no shipped agent "
        f"(shipped: {', '.join(shipped_agents())})"
    )


def _read(path: Path) -> tuple[dict[str, Any], str]:
    """The saved data of a model zip and its algorithm."""
    try:
        with legacy_module_paths():
            data, _, _ = load_from_zip_file(str(path), device="cpu")
        missing = {"action_space", "observation_space"} - set(data)
        if missing:
            raise KeyError(f"no {sorted(missing)}")
    except Exception as exc:  # noqa: BLE001 - SB3 raises many types for bad files
        raise ValueError(f"{str(path)!r} is not a loadable SB3 model ({exc})") from None
    name = algorithm_of(data)
    if name is None:
        policy = getattr(data.get("policy_class"), "__name__", data.get("policy_class"))
        raise ValueError(
            f"{str(path)!r} holds a {policy} model; supported: {sorted(ALGORITHM_CLASSES)}"
        )
    return data, name


def check_agent_file(
    path: str | Path,
    action_space: spaces.Space | None = None,
    observation_space: spaces.Space | None = None,
) -> str:
    """Check that ``path`` is a saved agent for these spaces, without building it.

    Returns:
        Its algorithm (a key of :data:`ALGORITHM_CLASSES`).

    Raises:
        ValueError: As :func:`load_agent`.
    """
    path = agent_path(path)
    data, name = _read(path)
    _check_spaces(
        path, data["action_space"], data["observation_space"], action_space, observation_space
    )
    return name


def agent_env_options(path: str | Path) -> dict[str, Any]:
    """The env options a saved agent acts in: ``action_space`` and ``observation``.

    A ``Box`` action space is ``"continuous"``, a mapping observation is ``"goal"``
    (:class:`~vine_mujoco.envs.GoalVineNavEnv`), a vector longer than the paper's 9 is
    ``"scene"`` with that many rays beyond the 9 (``rays``, and ``ray_range`` its bound),
    ``"surfaces"`` with that many triples (``surfaces``, and ``ray_range`` the gaps'
    bound) or ``"obstacles"`` with that many listed zones (``surfaces``), as
    :func:`vine_mujoco.envs.nav.observation_kind` tells them apart.

    Raises:
        ValueError: As :func:`load_agent`.
    """
    data, _ = _read(agent_path(path))
    obs = data["observation_space"]
    out: dict[str, Any] = {
        "action_space": "continuous"
        if isinstance(data["action_space"], spaces.Box)
        else "discrete",
        "observation": observation_kind(obs),
    }
    if out["observation"] == "surfaces":
        out.update(surfaces=(obs.shape[0] - 9) // 3, ray_range=float(obs.high[9]))
    elif out["observation"] == "obstacles":
        out.update(surfaces=(obs.shape[0] - 9 - POSE_ENTRIES) // ZONE_ENTRIES)
    elif out["observation"] == "scene":
        out.update(rays=obs.shape[0] - 9, ray_range=float(obs.high[-1]))
    return out


def load_agent(
    path: str | Path,
    action_space: spaces.Space | None = None,
    observation_space: spaces.Space | None = None,
    **kwargs: Any,
) -> BaseAlgorithm:
    """Load a saved agent (DQN, SAC, TD3, DDPG or TQC); check its spaces against the env's.

    Args:
        path: The model ``.zip``.
        action_space: The env's action space; the agent's must equal it.
        observation_space: The env's observation space; the agent's must have its shape.
        **kwargs: Passed to SB3's ``load`` (``env``, ``device``, ...); ``device``
            defaults to ``"cpu"``.

    Raises:
        ValueError: If the file does not exist, is not a loadable model of a supported
            algorithm, or was trained for other spaces.
    """
    path = agent_path(path)
    data, name = _read(path)
    _check_spaces(
        path, data["action_space"], data["observation_space"], action_space, observation_space
    )
    kwargs.setdefault("device", "cpu")
    if "env" not in kwargs and getattr(data.get("replay_buffer_class"), "__name__", "") == (
        "HerReplayBuffer"
    ):
        # HER's buffer needs the env; acting needs no buffer (SB3 picks the plain one)
        objects = {"replay_buffer_class": None, "replay_buffer_kwargs": {}, "buffer_size": 1}
        kwargs["custom_objects"] = {**objects, **kwargs.get("custom_objects", {})}
    try:
        with legacy_module_paths():
            model = ALGORITHM_CLASSES[name].load(str(path), **kwargs)
    except Exception as exc:  # noqa: BLE001 - SB3 raises many types for bad files
        raise ValueError(f"{str(path)!r} is not a loadable SB3 {name} model ({exc})") from None
    return model


def gradient_steps(model: BaseAlgorithm) -> int:
    """The gradient steps ``model`` has taken (SB3's ``_n_updates``; 0 before any)."""
    return int(getattr(model, "_n_updates", 0))


def model_actor(model: BaseAlgorithm):
    """The model as a deterministic policy ``(obs, env) -> action`` (an index or an array)."""
    if isinstance(model.action_space, spaces.Discrete):
        return lambda obs, env: int(model.predict(obs, deterministic=True)[0])

    def act(obs: NDArray, env: Any) -> NDArray[np.float32]:
        return np.asarray(model.predict(obs, deterministic=True)[0], dtype=np.float32)

    return act
