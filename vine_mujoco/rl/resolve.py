"""A preset resolved into what a training run builds: its tasks, SB3 keywords and goal set.

A preset (``vine_mujoco/rl/presets/NAME.yaml``, schema in
:mod:`vine_mujoco.config.training`) is parsed once into a
:class:`~vine_mujoco.config.training.TrainingConfig` with the command line's overrides
applied (:func:`resolve_preset`); the functions here derive from it the training task,
the evaluation task and its goal set, and the algorithm's keyword arguments. None of
them writes anything.
"""

from __future__ import annotations

import inspect
import os
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3 import HerReplayBuffer
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.utils import LinearSchedule

from vine_mujoco.config.scene import RandomScene
from vine_mujoco.config.task import GoalCurriculum, NavConfig, scenario
from vine_mujoco.config.training import TrainingConfig
from vine_mujoco.envs.goals import sample_goals
from vine_mujoco.rl.agents import ALGORITHM_CLASSES
from vine_mujoco.rl.buffers import MirroredReplayBuffer
from vine_mujoco.rl.planning import hard_goal_pool
from vine_mujoco.rl.presets import load_preset, preset_from_mapping


def resolve_preset(
    preset: str | Path | dict[str, Any] | TrainingConfig,
    timesteps: int | None = None,
    n_envs: int | None = None,
    seed: int | None = None,
    backend: str | None = None,
    learning_rate: float | None = None,
    scene: str | None = None,
) -> TrainingConfig:
    """The preset with the command line's overrides applied, validated.

    Raises:
        ValueError: For an invalid preset or override (naming it).
    """
    if isinstance(preset, TrainingConfig):
        cfg = preset
    elif isinstance(preset, dict):
        cfg = preset_from_mapping(dict(preset))
    else:
        cfg = load_preset(preset)
    changes: dict[str, Any] = {}
    for key, value, low in (("timesteps", timesteps, 1), ("n_envs", n_envs, 1), ("seed", seed, 0)):
        if value is not None:
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ValueError(f"{key} must be an integer >= {low}, got {value!r}")
            changes[key] = value
    if backend is not None:
        changes["env"] = replace(cfg.env, backend=backend)
    if scene is not None:
        changes["scene"] = scene
        if scene != "random":  # a fixed scene replaces the preset's generator too
            changes["random_scene"] = RandomScene()
    if learning_rate is not None:
        kwargs = {**cfg.algorithm.kwargs, "learning_rate": learning_rate}
        try:
            changes["algorithm"] = replace(cfg.algorithm, kwargs=kwargs)
        except ValueError as exc:
            raise ValueError(str(exc).replace("kwargs.learning_rate", "learning_rate")) from None
    return replace(cfg, **changes) if changes else cfg


def task_config(cfg: TrainingConfig) -> NavConfig:
    """The training task of a preset: its env section in its scenario (and scene).

    The base pose is the scene file's, else the env section's (``TrainingConfig.base``).
    """
    random = cfg.random_scene if cfg.scene == "random" else None
    goal = scenario(cfg.scenario).goal
    return replace(cfg.env, goal=goal, obstacles=cfg.obstacles, random_scene=random, base=cfg.base)


def with_curriculum(cfg: TrainingConfig, task: NavConfig, progress: bool) -> NavConfig:
    """``task`` with the preset's goal curriculum; a fixed goal keeps ``task`` as it is.

    ``curriculum.hard_goals`` draws from a pool of goals the planner needs at least
    ``curriculum.hard_goal_steps`` steps for (:func:`~vine_mujoco.rl.planning.hard_goal_pool`,
    searched once and cached; ``progress`` shows that search).
    """
    if task.goal is not None:
        return task
    c = cfg.curriculum
    pool: tuple = ()
    if c.hard_goals > 0.0:
        pool = hard_goal_pool(task, c.hard_goal_steps, seed=cfg.seed, progress=progress)
        pool = tuple(map(tuple, pool))
    curriculum = GoalCurriculum(
        near_base_goals=c.near_base_goals,
        failed_goal_replay=c.failed_goal_replay,
        hard_goals=c.hard_goals if pool else 0.0,
        hard_goal_pool=pool,
    )
    return replace(task, curriculum=curriculum)


def eval_config(task: NavConfig) -> NavConfig:
    """The evaluation task: the paper's reward, goals held, ended on success, no curriculum."""
    return replace(
        task,
        success_terminates=True,
        goal_change_prob=0.0,
        goal_weight=1.0,
        distance_weight=1.0,
        distance_reward="paper",
        curriculum=GoalCurriculum(),
    )


def evaluation_set(cfg: TrainingConfig, task: NavConfig) -> tuple[NavConfig, Any]:
    """The periodic evaluation's task and its goals, one episode each.

    A random scene: episode ``i`` draws its scene and a goal of its own from the reset's
    seed (``eval.seed + i``), so the goals are ``None``. A fixed goal: that goal, once.
    Otherwise ``eval.episodes`` goals sampled with ``eval.seed``.
    """
    ev = cfg.eval
    eval_task = eval_config(task)
    if eval_task.random_scene is not None:
        return replace(eval_task, reachable_goals_only=ev.reachable_goals), [None] * ev.episodes
    if eval_task.goal is not None:
        return eval_task, np.array([eval_task.goal])
    return eval_task, sample_goals(eval_task, ev.episodes, ev.seed, ev.reachable_goals)


def algorithm_kwargs(cfg: TrainingConfig) -> dict[str, Any]:
    """The SB3 keyword arguments of the preset's algorithm, checked against its signature.

    Raises:
        ValueError: ``algorithm.kwargs.KEY`` for a keyword the algorithm does not take.
    """
    algo = ALGORITHM_CLASSES[cfg.algorithm.name]
    accepted = set(inspect.signature(algo.__init__).parameters) - {"self"}
    for key in cfg.algorithm.kwargs:
        if key not in accepted:
            raise ValueError(
                f"algorithm.kwargs.{key}: {cfg.algorithm.name} takes no keyword {key!r}"
            )
    kwargs = dict(cfg.algorithm.kwargs)
    if isinstance(kwargs.get("train_freq"), list):  # YAML's [n, "step"]: SB3 takes a tuple
        kwargs["train_freq"] = tuple(kwargs["train_freq"])
    lr = kwargs.get("learning_rate", 1e-4)
    if isinstance(lr, dict):  # {initial, final}: linear over the run
        kwargs["learning_rate"] = LinearSchedule(float(lr["initial"]), float(lr["final"]), 1.0)
    kwargs["learning_starts"] = 0  # EpisodeSchedule sets it once enough episodes are in
    if cfg.algorithm.mirror_transitions:
        kwargs["replay_buffer_class"] = MirroredReplayBuffer
    if cfg.algorithm.her_goals:
        kwargs["replay_buffer_class"] = HerReplayBuffer
        kwargs["replay_buffer_kwargs"] = {
            "n_sampled_goal": cfg.algorithm.her_goals,
            "goal_selection_strategy": "future",
        }
    if cfg.algorithm.name == "DQN":
        kwargs.setdefault("train_freq", 4)  # SB3's DQN default, kept explicit
    if cfg.algorithm.action_noise is not None:
        sigma = cfg.algorithm.action_noise
        kwargs["action_noise"] = NormalActionNoise(np.zeros(2), np.full(2, sigma))
    return kwargs


def _available_memory() -> int | None:
    """Bytes of memory available now (Linux), or None where the OS does not say."""
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def check_buffer_memory(kwargs: dict[str, Any], obs_dim: int) -> None:
    """Refuse, before any work, a replay buffer larger than the memory available.

    Per transition SB3 stores the observation and the next one (float32), the action
    (int64), the reward, the done and the timeout flags (float32). Where the OS gives no
    figure, a ``MemoryError`` later is still a one-line error at the CLI.

    Raises:
        ValueError: ``algorithm.kwargs.buffer_size`` naming the sizes.
    """
    size = int(kwargs.get("buffer_size", 1_000_000))
    need = size * (2 * 4 * obs_dim + 8 + 3 * 4)
    have = _available_memory()
    if have is not None and need > have:
        raise ValueError(
            f"algorithm.kwargs.buffer_size: a replay buffer of {size} transitions needs about "
            f"{need / 2**30:.3g} GiB, more than the {have / 2**30:.3g} GiB available"
        )
