"""Train SB3 agents on :class:`~vine_mujoco.envs.VineNavEnv` from YAML presets.

A preset (``vine_mujoco/rl/presets/NAME.yaml``, schema in
:mod:`vine_mujoco.config.training`) names the scenario, the environment's parameters
(reward weights among them), the curriculum, the algorithm with its SB3 keyword
arguments, the exploration schedule, the evaluation and the budget. It is parsed once
into a :class:`~vine_mujoco.config.training.TrainingConfig`, the command line's
overrides applied, and everything below takes that.

Outputs go to ``--out`` (default ``runs/NAME``): ``monitor.csv`` (one line per
training episode: return ``r`` in the training reward's units, steps ``l``), SB3's
``progress.csv`` and TensorBoard events, ``eval.csv`` (periodic evaluation on a fixed
goal set, the paper's reward), ``best_model.zip``, ``final_model.zip``,
``checkpoints/`` (model, replay buffer and training state, for ``--resume``),
``config.json`` (the resolved preset and command) and ``summary.json``.

A folder that holds a run is never overwritten unless told (``overwrite=True``);
``resume=True`` continues it: the model, its replay buffer, the exploration schedule
and the counters come back, ``monitor.csv``, ``progress.csv`` and ``eval.csv`` are
appended to, and ``summary.json`` covers the whole run. SIGINT (Ctrl-C) or SIGTERM
stops training after the current step with a checkpoint.
"""

from __future__ import annotations

import inspect
import json
import os
import time
import warnings
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from gymnasium.wrappers import TimeLimit
from stable_baselines3 import HerReplayBuffer
from stable_baselines3.common.callbacks import CallbackList
from stable_baselines3.common.logger import CSVOutputFormat, Logger, TensorBoardOutputFormat
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.utils import LinearSchedule, set_random_seed
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

from vine_mujoco.config.outputs import check_output_dir, write_json
from vine_mujoco.config.scene import RandomScene, Scene
from vine_mujoco.config.task import GoalCurriculum, NavConfig, scenario
from vine_mujoco.config.training import TrainingConfig
from vine_mujoco.envs.goals import sample_goals
from vine_mujoco.envs.nav import VineNavEnv
from vine_mujoco.rl.agents import (
    ALGORITHM_CLASSES,
    agent_env_options,
    agent_path,
    check_agent_file,
    load_agent,
)
from vine_mujoco.rl.buffers import MirroredReplayBuffer
from vine_mujoco.rl.callbacks import (
    AVERAGE_FILE,
    ActorAverage,
    Checkpoints,
    EpisodeSchedule,
    GoalSetEval,
    StopOnSignal,
    check_average,
    gradient_steps,
    read_average,
    read_state,
    save_model,
)
from vine_mujoco.rl.features import ObservationFeatures
from vine_mujoco.rl.planning import hard_goal_pool
from vine_mujoco.rl.presets import load_preset, preset_from_mapping, preset_to_mapping

RUN_FILES = (
    "config.json",
    "summary.json",
    "eval.csv",
    "progress.csv",
    "best_model.zip",
    "final_model.zip",
    "checkpoints/latest.zip",
    "checkpoints/latest_replay.pkl",
    f"checkpoints/{AVERAGE_FILE}",
    "checkpoints/latest_state.json",
    "*monitor.csv",
    "events.out.tfevents.*",
)
"""What a run writes into its folder (``overwrite`` removes exactly these, and
``checkpoints/`` if that leaves it empty; other files stay)."""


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
    """The training task of a preset: its env section in its scenario (and scene)."""
    random = cfg.random_scene if cfg.scene == "random" else None
    goal = scenario(cfg.scenario).goal
    return replace(cfg.env, goal=goal, obstacles=cfg.obstacles, random_scene=random)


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


def _check_buffer_memory(kwargs: dict[str, Any], obs_dim: int) -> None:
    """Refuse, before any work, a replay buffer larger than the memory available.

    Per transition SB3 stores the observation and the next one (float32), the action
    (int64), the reward, the done and the timeout flags (float32). Where the OS gives no
    figure, a ``MemoryError`` later is still a one-line error at the CLI.
    """
    size = int(kwargs.get("buffer_size", 1_000_000))
    need = size * (2 * 4 * obs_dim + 8 + 3 * 4)
    have = _available_memory()
    if have is not None and need > have:
        raise ValueError(
            f"algorithm.kwargs.buffer_size: a replay buffer of {size} transitions needs about "
            f"{need / 2**30:.3g} GiB, more than the {have / 2**30:.3g} GiB available"
        )


def run_files(out: Path) -> list[Path]:
    """The files of a run in ``out`` (:data:`RUN_FILES`)."""
    if not out.is_dir():
        return []
    return sorted({p for pattern in RUN_FILES for p in out.glob(pattern)})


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
        env = VineNavEnv.from_config(config)
        env = TimeLimit(env, max_episode_steps=max_steps)
        env = _monitor(env, monitor, resume)
        env.reset(seed=seed)
        env.action_space.seed(seed)
        return env

    return thunk


_MISSING = object()


def _lookup(doc: Any, path: str) -> Any:
    """The value at a dotted key path of nested mappings (``algorithm.kwargs.gamma``)."""
    for key in path.split("."):
        doc = doc.get(key, _MISSING) if isinstance(doc, dict) else _MISSING
    return None if doc is _MISSING else doc


def _first_difference(a: Any, b: Any, path: str = "") -> str | None:
    """The first key path at which two nested mappings differ, or None."""
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b)):
            sub = f"{path}.{key}" if path else key
            if key not in a or key not in b:
                return sub
            found = _first_difference(a[key], b[key], sub)
            if found is not None:
                return found
        return None
    return None if a == b else path


def _with_defaults(saved: Any, defaults: Any) -> Any:
    """``saved`` with the keys it lacks taken from ``defaults`` (nested mappings).

    A run saved by an older version has the defaults of the keys it did not know.
    """
    if not (isinstance(saved, dict) and isinstance(defaults, dict)):
        return saved
    out = {k: _with_defaults(v, defaults.get(k)) for k, v in saved.items()}
    for key, value in defaults.items():
        out.setdefault(key, value)
    return out


def _obstacles_doc(cfg: TrainingConfig) -> list:
    """The training task's obstacles as they are now, in the scene file's form (JSON).

    Kept in ``config.json``: a run names its scene by file or name, and a resume checks
    that the file still holds the same obstacles. Empty for random scenes.
    """
    return json.loads(json.dumps(Scene(cfg.obstacles).to_mapping()["obstacles"]))


def _check_resume(cfg: TrainingConfig, out: Path) -> dict[str, Any]:
    """The checkpoint state of the run in ``out``, after checking it fits ``cfg``."""
    ckpt = out / "checkpoints" / "latest.zip"
    if not ckpt.is_file():
        raise ValueError(f"resume: no checkpoint at {str(ckpt)!r}")
    state = read_state(out)
    saved_path = out / "config.json"
    if saved_path.is_file():
        saved_doc = json.loads(saved_path.read_text())
        saved = saved_doc.get("preset", {})
        obstacles = saved_doc.get("obstacles")  # absent in runs of 0.8 and before
        if obstacles is not None and obstacles != _obstacles_doc(cfg):
            raise ValueError(
                f"resume: the training scene's obstacles differ from the run's config.json "
                f"(scene {cfg.scene!r}: its file changed?); restore the scene the run "
                "trained in, or train a new run"
            )
        now = json.loads(json.dumps(preset_to_mapping(cfg)))  # tuples as JSON lists
        defaults = json.loads(json.dumps(preset_to_mapping(TrainingConfig(cfg.scenario))))
        saved = _with_defaults(saved, defaults)
        saved.pop("timesteps", None)
        now.pop("timesteps", None)
        path = _first_difference(saved, now)
        if path is not None:
            there, here = _lookup(saved, path), _lookup(now, path)
            hint = {"seed": f"--seed {there}", "n_envs": f"--n-envs {there}"}.get(
                path, "the run's preset and options"
            )
            raise ValueError(
                f"resume: the preset's {path} differs from the run's config.json "
                f"({there!r} there, {here!r} now); resume with {hint}"
            )
    if state["timesteps"] >= cfg.timesteps:
        raise ValueError(
            f"resume: the run already has {state['timesteps']} timesteps, the budget is "
            f"{cfg.timesteps}; pass a larger --timesteps to extend it"
        )
    return state


def _start(
    cfg: TrainingConfig,
    task: NavConfig,
    out: Path,
    resume: bool,
    state: dict[str, Any],
    kwargs: dict[str, Any],
    spaces: dict[str, Any],
) -> tuple[Any, Any]:
    """The training envs and the model: new, fine-tuned from ``init_model``, or resumed.

    Raises:
        ValueError: For keywords the algorithm refuses when it is built, an
            ``init_model`` whose network does not fit, or an incomplete checkpoint.
    """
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
    venv = DummyVecEnv(thunks) if n == 1 else SubprocVecEnv(thunks)
    name = cfg.algorithm.name
    if resume:
        model = load_agent(out / "checkpoints" / "latest.zip", env=venv, **spaces)
        if model.num_timesteps != state["timesteps"]:
            raise ValueError(
                f"resume: the checkpoint's model has {model.num_timesteps} timesteps, its "
                f"state {state['timesteps']}: the checkpoint is incomplete"
            )
        model.load_replay_buffer(out / "checkpoints" / "latest_replay.pkl")
        return venv, model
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
        widen = _widened(path, spaces["observation_space"])
        init = load_agent(path, **{**spaces, "observation_space": None} if widen else spaces)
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
    return venv, model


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


def train(
    preset: str | Path | dict[str, Any] | TrainingConfig,
    out: str | Path | None = None,
    timesteps: int | None = None,
    n_envs: int | None = None,
    seed: int | None = None,
    backend: str | None = None,
    learning_rate: float | None = None,
    resume: bool = False,
    overwrite: bool = False,
    progress: bool = True,
    on_eval: Callable[[dict[str, Any]], bool] | None = None,
    scene: str | None = None,
) -> dict[str, Any]:
    """Train an agent from a preset; returns a summary (paths, steps, seconds).

    The summary's ``gradient_steps`` counts the learner's updates: 0 when the run ended
    before learning started (``exploration.learning_starts_episodes``), which also
    warns (the saved models are then the starting one).

    Args:
        preset: Preset name, YAML path, mapping, or a resolved :class:`TrainingConfig`.
        out: Output directory (default ``runs/<preset name>``).
        timesteps: Override the preset's budget (environment steps of the whole run).
        n_envs: Override the number of parallel environments.
        seed: Override the preset's seed (reaches numpy, torch and the envs).
        backend: Override the training backend (``mujoco`` or ``analytic``).
        learning_rate: Override the learning rate.
        resume: Continue the run in ``out`` from its checkpoint.
        overwrite: Replace the run in ``out`` (its files are removed first).
        progress: Show SB3's progress bar.
        on_eval: Called with each periodic evaluation's ``eval.csv`` row; returning True
            ends training there (``summary["stopped"]``; a sweep's pruned trial).
        scene: Override the preset's ``scene`` (a scene file or a shipped scene's name).

    Raises:
        ValueError: For an invalid preset or override, an ``out`` that holds a run
            (without ``resume`` or ``overwrite``) or cannot be written, or a run that
            cannot be resumed; all before any training.
    """
    cfg = resolve_preset(preset, timesteps, n_envs, seed, backend, learning_rate, scene)
    if resume and overwrite:
        raise ValueError("resume and overwrite: give at most one")
    out = Path(out) if out is not None else Path("runs") / cfg.name
    check_output_dir(out, "out")
    existing = run_files(out)
    state = {"timesteps": 0, "episodes": 0, "best": [-1.0, 0.0], "train_seconds": 0.0}
    saved_average = None
    if resume:
        state = _check_resume(cfg, out)
        if cfg.algorithm.actor_average is not None:
            saved_average = read_average(out)
    elif existing and not overwrite:
        names = ", ".join(str(p.relative_to(out)) for p in existing[:3])
        names += ", ..." if len(existing) > 3 else ""
        raise ValueError(
            f"out: {str(out)!r} holds a run ({names}); pass --resume to continue it or "
            "--overwrite to replace it"
        )
    task = task_config(cfg)
    kwargs = algorithm_kwargs(cfg)
    probe = VineNavEnv.from_config(task)
    spaces = {"action_space": probe.action_space, "observation_space": probe.observation_space}
    probe.close()
    _check_buffer_memory(kwargs, gym.spaces.flatdim(probe.observation_space))
    if cfg.algorithm.init_model is not None and not resume:
        path = init_model_path(cfg.algorithm.init_model)
        widen = _widened(path, spaces["observation_space"])
        try:
            init_algorithm = check_agent_file(
                path, **{**spaces, "observation_space": None} if widen else spaces
            )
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
    pool: tuple = ()
    c = cfg.curriculum
    if c.hard_goals > 0.0 and task.goal is None:
        pool = hard_goal_pool(task, c.hard_goal_steps, seed=cfg.seed, progress=progress)
        pool = tuple(map(tuple, pool))
    if task.goal is None:
        task = replace(
            task,
            curriculum=GoalCurriculum(
                near_base_goals=c.near_base_goals,
                failed_goal_replay=c.failed_goal_replay,
                hard_goals=c.hard_goals if pool else 0.0,
                hard_goal_pool=pool,
            ),
        )
    if overwrite:
        for path in existing:
            path.unlink()
        if (out / "checkpoints").is_dir() and not any((out / "checkpoints").iterdir()):
            (out / "checkpoints").rmdir()
    created = not out.exists()
    out.mkdir(parents=True, exist_ok=True)
    s = cfg.seed
    set_random_seed(s)
    torch.manual_seed(s)
    try:
        venv, model = _start(cfg, task, out, resume, state, kwargs, spaces)
    except BaseException:
        if not resume:  # a start that failed leaves no run behind (the folder can be reused)
            for path in run_files(out):
                path.unlink()
            if created:
                for folder in sorted((p for p in out.rglob("*") if p.is_dir()), reverse=True):
                    if not any(folder.iterdir()):
                        folder.rmdir()
                if not any(out.iterdir()):
                    out.rmdir()
        raise
    if saved_average is not None:
        check_average(saved_average, model.actor, out)
    model.set_logger(
        Logger(
            folder=str(out),
            output_formats=[
                _AppendingCSV(str(out / "progress.csv")),
                TensorBoardOutputFormat(str(out)),
            ],
        )
    )
    sched = EpisodeSchedule(cfg.exploration, cfg.timesteps, episodes=int(state["episodes"]))
    ev = cfg.eval
    eval_task = eval_config(task)
    if eval_task.random_scene is not None:
        # episode i: the scene and a goal of its own, drawn from the reset's seed (seed + i)
        # (a fixed goal stays fixed: the env's own goal)
        eval_task = replace(eval_task, reachable_goals_only=ev.reachable_goals)
        goals = [None] * ev.episodes
    elif eval_task.goal is not None:
        goals = np.array([eval_task.goal])
    else:
        goals = sample_goals(eval_task, ev.episodes, ev.seed, ev.reachable_goals)
    evalcb = GoalSetEval(
        eval_task,
        goals,
        ev.frequency,
        ev.max_steps,
        out,
        ev.seed,
        best=tuple(state["best"]),
        at_start=ev.at_start,
    )
    start = time.perf_counter()

    def training_state() -> dict[str, Any]:
        return {
            "timesteps": int(model.num_timesteps),
            "episodes": sched.episodes,
            "best": list(evalcb.best),
            "train_seconds": float(state["train_seconds"]) + time.perf_counter() - start,
        }

    ckcb = Checkpoints(out, cfg.checkpoint_frequency, training_state)
    callbacks = [sched, evalcb, ckcb]
    if cfg.algorithm.actor_average is not None:
        average = ActorAverage(cfg.algorithm.actor_average, saved_average)
        evalcb.weights = average.swapped
        ckcb.average = average
        callbacks.insert(0, average)
    stop = StopOnSignal()
    ckcb.guard = stop
    evalcb.should_stop = lambda: stop.received is not None
    evalcb.on_eval = on_eval
    doc = {
        "preset": preset_to_mapping(cfg),
        "command": {"resume": resume, "overwrite": overwrite, "out": str(out)},
        "obstacles": _obstacles_doc(cfg),
    }
    write_json(out / "config.json", doc, name="config.json")
    try:
        model.learn(
            total_timesteps=cfg.timesteps - model.num_timesteps,
            callback=CallbackList([stop, *callbacks]),  # the handlers first: at_start evaluates
            progress_bar=progress,
            reset_num_timesteps=not resume,
        )
        stop.finishing = True  # further signals are noted, not acted on, until the end
        interrupted = stop.received is not None
        if not interrupted:
            # the final evaluation, reported like the others: unless the last one saw
            # this model (SB3 ends on a whole rollout, possibly steps after it)
            unseen = evalcb.last_updates != gradient_steps(model)
            if evalcb.last_timesteps != model.num_timesteps and unseen and not evalcb.stopped:
                row = evalcb.evaluate()
                if row is not None and on_eval is not None:
                    on_eval(row)
            save_model(model, out / "final_model.zip")
        ckcb.save()
        venv.close()
        final = training_state()
        evaluated = evalcb.best[0] >= 0.0
        summary = {
            "out": str(out),
            "preset": cfg.name,
            "backend": task.backend,
            "timesteps": final["timesteps"],
            "episodes": final["episodes"],
            "train_seconds": final["train_seconds"],
            "steps_per_s": final["timesteps"] / max(final["train_seconds"], 1e-9),
            "best_eval": (
                {"success_rate": evalcb.best[0], "mean_steps": -evalcb.best[1]}
                if evaluated
                else None
            ),
            "best_model": str(out / "best_model.zip") if evaluated else None,
            "interrupted": interrupted,
            "stopped": evalcb.stopped,
            "gradient_steps": gradient_steps(model),
        }
        write_json(out / "summary.json", summary, name="summary.json")
        if summary["gradient_steps"] == 0 and not interrupted:
            warnings.warn(
                f"train: no gradient step was taken in {final['timesteps']} steps "
                f"({final['episodes']} episodes): learning starts after "
                f"{cfg.exploration.learning_starts_episodes} episodes "
                "(exploration.learning_starts_episodes), so the saved models are the "
                "starting one",
                UserWarning,
                stacklevel=2,
            )
    finally:
        stop.restore()
    return summary
