"""Train SB3 agents on :class:`~vine_mujoco.envs.VineNavEnv` from YAML presets.

A preset (``vine_mujoco/rl/presets/NAME.yaml``) is resolved once into a
:class:`~vine_mujoco.config.training.TrainingConfig` with the command line's overrides
(:mod:`~vine_mujoco.rl.resolve`); a :class:`TrainingRun` then goes through three steps:
:meth:`~TrainingRun.set_up` (every check, then the run folder, the envs and the model:
new, fine-tuned or resumed), :meth:`~TrainingRun.learn` (the callbacks and
``model.learn``) and :meth:`~TrainingRun.finish` (the final evaluation, the last files
and ``summary.json``). :func:`train` runs them.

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
stops training after the current step with a checkpoint; one that arrives after
training ended (during the final evaluation or the last files) marks the run
interrupted too, and a resume with the same budget completes it.
"""

from __future__ import annotations

import contextlib
import time
import warnings
from dataclasses import replace
from pathlib import Path
from typing import Any

import gymnasium as gym
import torch
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.utils import set_random_seed
from stable_baselines3.common.vec_env import VecEnv

from vine_mujoco.config.outputs import check_output_dir, write_json
from vine_mujoco.config.task import NavConfig
from vine_mujoco.config.training import TrainingConfig
from vine_mujoco.rl.agents import gradient_steps
from vine_mujoco.rl.build import (
    build_model,
    check_init_model,
    env_spaces,
    make_envs,
    resume_model,
    run_logger,
)
from vine_mujoco.rl.callbacks import ActorAverage, EvalHook, GoalSetEval, TrainingProgress
from vine_mujoco.rl.checkpoints import (
    Checkpoints,
    StopOnSignal,
    check_average,
    read_average,
    save_model,
)
from vine_mujoco.rl.presets import load_clone_preset, load_preset3d
from vine_mujoco.rl.resolve import (
    algorithm_kwargs,
    check_buffer_memory,
    evaluation_set,
    resolve_preset,
    task_config,
    with_curriculum,
)
from vine_mujoco.rl.rundir import (
    check_resume,
    refuse_existing_run,
    remove_failed_start,
    remove_run,
    run_files,
    run_lock,
    write_config,
)
from vine_mujoco.rl.schedules import EpisodeSchedule

NEW_STATE = {"timesteps": 0, "episodes": 0, "best": [-1.0, 0.0], "train_seconds": 0.0}
"""The training state of a run that starts."""


class TrainingRun:
    """One training run of a resolved preset into ``out``: set up, learn, finish.

    Args:
        cfg: The resolved preset (:func:`~vine_mujoco.rl.resolve.resolve_preset`).
        out: The run folder.
        resume: Continue the run in ``out`` from its checkpoint.
        overwrite: Replace the run in ``out`` (its files are removed first).
        progress: Show SB3's progress bar (and the hard-goal search's).
        on_eval: Called with each evaluation's ``eval.csv`` row; returning True from a
            periodic one ends training (``summary["stopped"]``).
    """

    def __init__(
        self,
        cfg: TrainingConfig,
        out: Path,
        resume: bool = False,
        overwrite: bool = False,
        progress: bool = True,
        on_eval: EvalHook | None = None,
    ) -> None:
        self.cfg, self.out, self.resume, self.overwrite = cfg, out, resume, overwrite
        self.progress, self.on_eval = progress, on_eval
        self.stop = StopOnSignal()
        self.state: dict[str, Any] = dict(NEW_STATE)
        self.task: NavConfig | None = None
        self.venv: VecEnv | None = None
        self.model: BaseAlgorithm | None = None
        self.schedule: EpisodeSchedule | None = None
        self.evaluation: GoalSetEval | None = None
        self.checkpoints: Checkpoints | None = None
        self._saved_average: dict[str, Any] | None = None
        self._started = 0.0

    # --- set-up ------------------------------------------------------------------------
    def set_up(self) -> None:
        """Check everything, then make the run folder, the envs, the model and the logger.

        Raises:
            ValueError: For ``resume`` with ``overwrite``, an ``out`` that holds a run
                (without either) or cannot be written, a run that cannot be resumed,
                keywords the algorithm refuses, an unfit ``init_model`` or a replay buffer
                larger than the memory; all before any training. A start that fails
                leaves no run behind.
        """
        cfg, out = self.cfg, self.out
        if self.resume and self.overwrite:
            raise ValueError("resume and overwrite: give at most one")
        check_output_dir(out, "out")
        existing = run_files(out)
        if self.resume:
            self.state = check_resume(cfg, out)
            if cfg.algorithm.actor_average is not None:
                self._saved_average = read_average(out)
        elif not self.overwrite:
            refuse_existing_run(out, existing)
        task = task_config(cfg)
        kwargs = algorithm_kwargs(cfg)
        spaces = env_spaces(task, cfg.scene)
        check_buffer_memory(kwargs, gym.spaces.flatdim(spaces["observation_space"]))
        if not self.resume:
            check_init_model(cfg, spaces)
        self.task = task = with_curriculum(cfg, task, self.progress)
        if self.overwrite:
            remove_run(out, existing)
        created = not out.exists()
        out.mkdir(parents=True, exist_ok=True)
        set_random_seed(cfg.seed)
        torch.manual_seed(cfg.seed)
        venv = None
        try:
            venv = make_envs(cfg, task, out, self.resume)
            if self.resume:
                model = resume_model(out, venv, spaces, self.state["timesteps"])
            else:
                model = build_model(cfg, venv, kwargs, spaces)
        except BaseException:
            if venv is not None:
                venv.close()
            if not self.resume:  # a start that failed leaves no run behind
                remove_failed_start(out, created)
            raise
        self.venv, self.model = venv, model
        if self._saved_average is not None:
            check_average(self._saved_average, model.actor, out)
        model.set_logger(run_logger(out))

    # --- learning ----------------------------------------------------------------------
    def _callbacks(self) -> list[BaseCallback]:
        """The callbacks, each built with its collaborators; :attr:`stop` first."""
        cfg, state = self.cfg, self.state
        average = None
        if cfg.algorithm.actor_average is not None:
            average = ActorAverage(cfg.algorithm.actor_average, self._saved_average)
        self.schedule = EpisodeSchedule(cfg.exploration, cfg.timesteps, int(state["episodes"]))
        eval_task, goals = evaluation_set(cfg, self.task)
        ev = cfg.eval
        self.evaluation = GoalSetEval(
            eval_task,
            goals,
            ev.frequency,
            ev.max_steps,
            self.out,
            ev.seed,
            best=tuple(state["best"]),
            at_start=ev.at_start,
            last=tuple(state.get("last_eval", (-1, -1))),
            weights=average.swapped if average is not None else contextlib.nullcontext,
            should_stop=self.stop.requested,
            on_eval=self.on_eval,
        )
        self.checkpoints = Checkpoints(
            self.out,
            cfg.checkpoint_frequency,
            self.training_state,
            guard=self.stop,
            average=average.state if average is not None else None,
        )
        callbacks = [self.schedule, self.evaluation, self.checkpoints]
        if average is not None:
            callbacks.insert(0, average)
        return [self.stop, *callbacks]  # the signal's step first

    def training_state(self) -> dict[str, Any]:
        """The state a checkpoint stores (:func:`~vine_mujoco.rl.checkpoints.read_state`)."""
        return {
            "timesteps": int(self.model.num_timesteps),
            "episodes": self.schedule.episodes,
            "best": list(self.evaluation.best),
            "train_seconds": float(self.state["train_seconds"])
            + time.perf_counter()
            - self._started,
            "last_eval": self.evaluation.last,
        }

    def learn(self) -> None:
        """``model.learn`` up to the budget, under :attr:`stop`'s handlers.

        Ends early on a signal (after the current step) or when :attr:`on_eval` says
        so. A run resumed at its budget (its last segment interrupted after training)
        takes no step.
        """
        callbacks = self._callbacks()
        if self.progress:
            callbacks.append(TrainingProgress())
        self._started = time.perf_counter()
        write_config(self.out, self.cfg, self.resume, self.overwrite)
        self.model.learn(
            total_timesteps=max(0, self.cfg.timesteps - self.model.num_timesteps),
            callback=CallbackList(callbacks),
            reset_num_timesteps=not self.resume,
        )

    # --- summary -----------------------------------------------------------------------
    def finish(self) -> dict[str, Any]:
        """The final evaluation and model, the last checkpoint, and ``summary.json``.

        Unless a signal ended training: the final evaluation (when no evaluation has
        scored this model; a signal abandons it) and ``final_model.zip``. Always the
        checkpoint, then the summary; ``interrupted`` is whether a signal arrived at any
        point so far (a signal after that is passed on when :attr:`stop`'s handlers go).

        Returns:
            The summary: paths, steps, seconds, the best evaluation, ``interrupted``,
            ``stopped`` and ``gradient_steps``.
        """
        cfg, out, model, evaluation = self.cfg, self.out, self.model, self.evaluation
        if not self.stop.requested():
            evaluation.evaluate_final()
            save_model(model, out / "final_model.zip")
        self.checkpoints.save()
        self.venv.close()
        final = self.training_state()
        interrupted = self.stop.settle()
        evaluated = evaluation.best[0] >= 0.0
        summary = {
            "out": str(out),
            "preset": cfg.name,
            "backend": self.task.backend,
            "timesteps": final["timesteps"],
            "episodes": final["episodes"],
            "train_seconds": final["train_seconds"],
            "steps_per_s": final["timesteps"] / max(final["train_seconds"], 1e-9),
            "best_eval": (
                {"success_rate": evaluation.best[0], "mean_steps": -evaluation.best[1]}
                if evaluated
                else None
            ),
            "best_model": str(out / "best_model.zip") if evaluated else None,
            "interrupted": interrupted,
            "stopped": evaluation.stopped,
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
                stacklevel=4,
            )
        return summary

    def run(self) -> dict[str, Any]:
        """:meth:`learn` then :meth:`finish`, under :attr:`stop`'s signal handlers."""
        with self.stop.handling():
            self.learn()
            return self.finish()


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
    on_eval: EvalHook | None = None,
    scene: str | None = None,
) -> dict[str, Any]:
    """Train an agent from a preset; returns a summary (paths, steps, seconds).

    A clone chain (``kind: clone``, :class:`~vine_mujoco.config.clone.CloneChainConfig`)
    runs :class:`~vine_mujoco.rl.train_clone.CloneChainRun` (set labels of the planner over
    random scenes, DAgger and the clones' fits); of the overrides it takes ``seed`` and
    ``n_envs`` (its labelling processes, default 2).

    A 3D preset (``scenario: 3d-...``, :class:`~vine_mujoco.config.clone3d.Clone3DConfig`)
    runs :func:`~vine_mujoco.rl.train3d.train3d` (behaviour cloning of the 3D planner with
    DAgger); of the overrides it takes ``seed`` and ``learning_rate`` (``timesteps``,
    ``n_envs``, ``scene``, ``on_eval`` and another backend than ``mujoco`` are refused).

    The summary's ``gradient_steps`` counts the learner's updates: 0 when the run ended
    before learning started (``exploration.learning_starts_episodes``), which also
    warns (the saved models are then the starting one). Its ``interrupted`` says a
    signal stopped the run, during training or after it: ``resume`` continues it.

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
    if isinstance(preset, (str, Path)):
        chain = load_clone_preset(preset)
        if chain is not None:
            return _train_chain(
                chain,
                out,
                timesteps,
                n_envs,
                seed,
                backend,
                learning_rate,
                resume,
                overwrite,
                progress,
                on_eval,
                scene,
            )
        cfg3 = load_preset3d(preset)
        if cfg3 is not None:
            given = {"timesteps": timesteps, "n_envs": n_envs, "scene": scene, "on_eval": on_eval}
            for key, value in given.items():
                if value is not None:
                    raise ValueError(
                        f"{key}: not an option of a 3D preset (its budget is expert_goals, "
                        "rounds and round_goals; it trains on the MuJoCo backend)"
                    )
            if backend not in (None, "mujoco"):
                raise ValueError(f"backend: a 3D preset trains on mujoco, got {backend!r}")
            changes = {"seed": seed, "learning_rate": learning_rate}
            cfg3 = replace(cfg3, **{k: v for k, v in changes.items() if v is not None})
            out3 = Path(out) if out is not None else Path("runs") / cfg3.name
            from vine_mujoco.rl.train3d import train3d

            with run_lock(out3):
                return train3d(cfg3, out3, resume, overwrite, progress)
    cfg = resolve_preset(preset, timesteps, n_envs, seed, backend, learning_rate, scene)
    out = Path(out) if out is not None else Path("runs") / cfg.name
    with run_lock(out):
        run = TrainingRun(cfg, out, resume, overwrite, progress, on_eval)
        run.set_up()
        return run.run()


def _train_chain(
    chain: Any,
    out: str | Path | None,
    timesteps: int | None,
    n_envs: int | None,
    seed: int | None,
    backend: str | None,
    learning_rate: float | None,
    resume: bool,
    overwrite: bool,
    progress: bool,
    on_eval: EvalHook | None,
    scene: str | None,
) -> dict[str, Any]:
    """:func:`train` of a clone chain (its docstring)."""
    why = {
        "timesteps": "its budget is its steps' scenes and epochs",
        "learning_rate": "its fits use Adam at 0.001, cosine-decayed",
        "scene": "its scenes are random ones of the test distribution",
        "on_eval": "it has no periodic evaluation",
    }
    given = {"timesteps": timesteps, "learning_rate": learning_rate, "scene": scene}
    for key, value in {**given, "on_eval": on_eval}.items():
        if value is not None:
            raise ValueError(f"{key}: not an option of a clone preset ({why[key]})")
    if backend not in (None, "mujoco"):
        raise ValueError(f"backend: a clone preset labels on mujoco, got {backend!r}")
    if seed is not None:
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
        chain = replace(chain, seed=seed)
    workers = 2 if n_envs is None else n_envs
    path = Path(out) if out is not None else Path("runs") / chain.name
    from vine_mujoco.rl.train_clone import CloneChainRun

    with run_lock(path):
        run = CloneChainRun(chain, path, workers, resume, overwrite, progress)
        run.set_up()
        return run.run()
