"""A run's training envs, its logger and its model: new, fine-tuned from an agent, or resumed.

Each env is a :class:`~vine_mujoco.envs.VineNavEnv` under a ``TimeLimit`` and SB3's
``Monitor`` (``monitor.csv``, or ``envK.monitor.csv`` for several envs); a resumed run
appends to its monitors and its ``progress.csv``. The model is the preset's algorithm
with its keyword arguments passed through unchanged (:func:`build_model`); its weights
start from ``algorithm.init_model`` where the preset names one (:func:`check_init_model`
checks that agent before any work).
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import Any

import gymnasium as gym
import torch
from gymnasium.wrappers import TimeLimit
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.logger import CSVOutputFormat, Logger, TensorBoardOutputFormat
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv

from vine_mujoco.config.task import NavConfig
from vine_mujoco.config.training import TrainingConfig
from vine_mujoco.envs.make import make_env
from vine_mujoco.rl.agents import (
    ALGORITHM_CLASSES,
    agent_env_options,
    agent_path,
    check_agent_file,
    load_agent,
)
from vine_mujoco.rl.features import ObservationFeatures


class _AppendingCSV(CSVOutputFormat):
    """SB3's CSV log, continuing an existing file (its header read back) instead of truncating."""

    def __init__(self, filename: str) -> None:
        path = Path(filename)
        if not path.is_file() or path.stat().st_size == 0:
            super().__init__(filename)
            return
        self.file = open(filename, "r+")  # noqa: SIM115 - closed by the logger
        header = self.file.readline().rstrip("\n")
        self.keys = header.split(",") if header else []
        self.separator, self.quotechar = ",", '"'
        self.file.seek(0, 2)


def run_logger(out: Path) -> Logger:
    """SB3's logger for a run: ``progress.csv`` (appended to) and TensorBoard events."""
    return Logger(
        folder=str(out),
        output_formats=[
            _AppendingCSV(str(out / "progress.csv")),
            TensorBoardOutputFormat(str(out)),
        ],
    )


def _monitor(env: gym.Env, path: Path, resume: bool) -> Monitor:
    """SB3's Monitor; resuming, it appends and keeps the run's start time (``t`` goes on)."""
    if not (resume and path.is_file()):
        return Monitor(env, str(path), info_keywords=("is_success",))
    monitor = Monitor(env, str(path), info_keywords=("is_success",), override_existing=False)
    with path.open() as f:
        first = f.readline()
    if first.startswith("#"):
        monitor.t_start = float(json.loads(first[1:]).get("t_start", monitor.t_start))
    return monitor


def _make_env(task: NavConfig, max_steps: int, seed: int, monitor: Path, resume: bool):
    def thunk() -> gym.Env:
        if task.curriculum.active:
            config = replace(task, curriculum=replace(task.curriculum, seed=seed))
        else:
            config = task
        env = make_env(config)
        env = TimeLimit(env, max_episode_steps=max_steps)
        env = _monitor(env, monitor, resume)
        env.reset(seed=seed)
        env.action_space.seed(seed)
        return env

    return thunk


def make_envs(cfg: TrainingConfig, task: NavConfig, out: Path, resume: bool) -> VecEnv:
    """The ``n_envs`` training envs; env ``k`` is seeded ``seed + 1000 k``."""
    n = cfg.n_envs
    thunks = [
        _make_env(
            task,
            cfg.max_episode_steps,
            cfg.seed + 1000 * k,
            out / (f"env{k}.monitor.csv" if n > 1 else "monitor.csv"),
            resume,
        )
        for k in range(n)
    ]
    return DummyVecEnv(thunks) if n == 1 else SubprocVecEnv(thunks)


def env_spaces(task: NavConfig, scene: str | None = None) -> dict[str, gym.spaces.Space]:
    """The action and observation spaces of ``task``'s env (``load_agent``'s keywords).

    Raises:
        ValueError: As the env; one about ``task``'s obstacles begins ``scene 'FILE': ``
            when they came from the preset's ``scene`` file or name.
    """
    try:
        probe = make_env(task)
    except ValueError as exc:
        if scene is None or scene == "random" or not str(exc).startswith("obstacles["):
            raise
        raise ValueError(f"scene {scene!r}: {exc}") from None
    spaces = {"action_space": probe.action_space, "observation_space": probe.observation_space}
    probe.close()
    return spaces


def init_model_path(path: str) -> str:
    """Where ``algorithm.init_model`` is read from: a file, else a shipped agent.

    ``path`` is read relative to the current folder; one that names no file there but a
    shipped agent (``stages/clutter-1``, or its 0.13 path ``models/agents/...``) is read
    from the installed package (:func:`~vine_mujoco.rl.agents.agent_path`), so the shipped
    presets train from any folder, installed or cloned. Anything else is returned as it
    is, for the checks that report it.
    """
    try:
        return str(agent_path(path))
    except ValueError:
        return path


def _widened(path: str | Path, observation_space: gym.spaces.Space) -> bool:
    """Whether ``path`` observes the paper's 9-D vector and the env its scene observation.

    Then fine-tuning starts from its weights with the range readings' inputs at zero
    (:func:`widen_state`): the agent first acts exactly as the paper-observation agent.
    """
    if not (isinstance(observation_space, gym.spaces.Box) and observation_space.shape[0] > 9):
        return False
    try:
        return agent_env_options(path)["observation"] == "paper"
    except ValueError:
        return False  # reported by the checks that follow


def _init_spaces(path: str, spaces: dict[str, Any]) -> tuple[bool, dict[str, Any]]:
    """Whether ``path`` is widened, and the spaces its agent is checked against."""
    widen = _widened(path, spaces["observation_space"])
    return widen, {**spaces, "observation_space": None} if widen else spaces


def check_init_model(cfg: TrainingConfig, spaces: dict[str, Any]) -> None:
    """Check the preset's ``algorithm.init_model`` (if any) before any work.

    Raises:
        ValueError: ``algorithm.init_model: ...`` for a file that is no agent of these
            spaces, or an agent of another algorithm.
    """
    if cfg.algorithm.init_model is None:
        return
    path = init_model_path(cfg.algorithm.init_model)
    try:
        init_algorithm = check_agent_file(path, **_init_spaces(path, spaces)[1])
    except ValueError as exc:
        raise ValueError(
            f"algorithm.init_model: {exc} (a path relative to the current folder, or "
            "to the repository for the shipped models)"
        ) from None
    if init_algorithm != cfg.algorithm.name:
        raise ValueError(
            f"algorithm.init_model: {cfg.algorithm.init_model!r} is a {init_algorithm} "
            f"agent, the preset trains {cfg.algorithm.name}"
        )


def widen_state(old: dict[str, Any], new: dict[str, Any]) -> dict[str, Any]:
    """The policy weights ``old`` (paper observation) laid into the shapes of ``new`` (scene).

    The observation's scale keeps the new one (the readings' bounds) with the old nine in
    front; a first layer's columns go to the same inputs (the nine, then the features
    after the readings), the readings' columns are zero. Other tensors are copied.
    """
    out = {}
    for key, value in old.items():
        target = new[key]
        if value.shape == target.shape:
            out[key] = value
        elif key.endswith("scale"):
            widened = target.clone()
            widened[: value.shape[0]] = value
            out[key] = widened
        elif value.dim() == 2 and value.shape[0] == target.shape[0]:
            extra = value.shape[1] - 9  # the features after the observation
            widened = torch.zeros_like(target)
            widened[:, :9] = value[:, :9]
            if extra:
                widened[:, -extra:] = value[:, 9:]
            out[key] = widened
        else:
            out[key] = value  # load_state_dict reports the mismatch
    return out


def resume_model(out: Path, venv: VecEnv, spaces: dict[str, Any], timesteps: int) -> BaseAlgorithm:
    """The checkpoint's model in ``out`` on ``venv``, with its replay buffer.

    Raises:
        ValueError: When the model's timesteps are not the state's ``timesteps`` (an
            incomplete checkpoint).
    """
    model = load_agent(out / "checkpoints" / "latest.zip", env=venv, **spaces)
    if model.num_timesteps != timesteps:
        raise ValueError(
            f"resume: the checkpoint's model has {model.num_timesteps} timesteps, its "
            f"state {timesteps}: the checkpoint is incomplete"
        )
    model.load_replay_buffer(out / "checkpoints" / "latest_replay.pkl")
    return model


def build_model(
    cfg: TrainingConfig, venv: VecEnv, kwargs: dict[str, Any], spaces: dict[str, Any]
) -> BaseAlgorithm:
    """A new model of the preset's algorithm on ``venv``, from ``init_model`` if it names one.

    Raises:
        ValueError: For keywords the algorithm refuses when it is built, or an
            ``init_model`` whose network does not fit.
    """
    name = cfg.algorithm.name
    try:
        model = ALGORITHM_CLASSES[name](
            cfg.algorithm.policy,
            venv,
            seed=cfg.seed,
            device="cpu",
            policy_kwargs={
                "net_arch": list(cfg.algorithm.net_arch),
                "features_extractor_class": ObservationFeatures,
                "features_extractor_kwargs": {"features": cfg.algorithm.features},
            },
            verbose=0,
            **kwargs,
        )
    except (ValueError, TypeError, AssertionError, KeyError) as exc:
        raise ValueError(f"algorithm.kwargs: {name} refused them ({exc})") from None
    if cfg.algorithm.init_model is not None:  # fine-tuning: a trained agent's weights
        path = init_model_path(cfg.algorithm.init_model)
        widen, init_spaces = _init_spaces(path, spaces)
        init = load_agent(path, **init_spaces)
        try:
            state = init.policy.state_dict()
            if widen:
                state = widen_state(state, model.policy.state_dict())
            model.policy.load_state_dict(state)
        except RuntimeError:
            raise ValueError(
                f"algorithm.init_model: the network of {cfg.algorithm.init_model!r} does not "
                "fit the preset's (algorithm.net_arch and algorithm.features must be the "
                "agent's own)"
            ) from None
    return model
