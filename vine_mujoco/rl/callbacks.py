"""Training callbacks: periodic evaluation on a goal set, and the actor's weight average.

Each receives its collaborators when it is constructed. Their state (the best
evaluation so far, the last evaluation, the average) is part of a checkpoint
(:mod:`~vine_mujoco.rl.checkpoints`), so ``--resume`` keeps the best model where an
uninterrupted run would. The exploration schedule is
:class:`~vine_mujoco.rl.schedules.EpisodeSchedule`; the checkpoints and the signal
handling are :class:`~vine_mujoco.rl.checkpoints.Checkpoints` and
:class:`~vine_mujoco.rl.checkpoints.StopOnSignal`.

``EpisodeEpsilon`` is importable from here as well: DQN zips that name it as
``vine_mujoco.rl.callbacks.EpisodeEpsilon`` (the shipped clutter agents) unpickle
through this name.
"""

from __future__ import annotations

import contextlib
import csv
import io
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback
from tqdm import tqdm

from vine_mujoco.config.outputs import write_text
from vine_mujoco.config.task import NavConfig
from vine_mujoco.envs.episodes import run_episode
from vine_mujoco.envs.make import make_env
from vine_mujoco.rl.agents import gradient_steps, model_actor
from vine_mujoco.rl.checkpoints import save_model
from vine_mujoco.rl.schedules import EpisodeEpsilon

__all__ = ["ActorAverage", "EpisodeEpsilon", "GoalSetEval", "append_csv_row"]

EvalHook = Callable[[dict[str, Any]], bool]
"""Called with each ``eval.csv`` row; returning True ends training (a pruned trial)."""


def _never() -> bool:
    return False


class GoalSetEval(BaseCallback):
    """Every ``freq`` steps, run the greedy policy on a fixed goal set; keep the best model.

    Best = highest success rate, then fewest mean steps. Rows are appended to
    ``eval.csv`` (the file rewritten atomically each time).

    Args:
        config: The evaluation task (the paper's reward, no curriculum).
        goals: The goal set, one episode each.
        freq: Environment steps between evaluations.
        max_steps: Episode limit.
        out: The run folder.
        seed: Episode ``i`` resets with ``seed + i``.
        best: The best (success rate, -mean steps) so far (a resumed run's).
        at_start: Also evaluate when training starts, while the weights are the
            starting model's and no evaluation has scored them (``eval.csv`` absent).
        last: Timesteps and gradient steps of the last completed evaluation (a resumed
            run's), ``(-1, -1)`` for none.
        weights: A context manager factory: the weights evaluated and saved as the best
            model are the model's while it is open (:meth:`ActorAverage.swapped`).
        should_stop: Checked between episodes: True abandons the evaluation (a signal).
        on_eval: Called with each periodic evaluation's row; True ends training
            (:attr:`stopped`).
    """

    def __init__(
        self,
        config: NavConfig,
        goals: np.ndarray | list,
        freq: int,
        max_steps: int,
        out: Path,
        seed: int,
        best: tuple[float, float] = (-1.0, 0.0),
        at_start: bool = False,
        last: tuple[int, int] = (-1, -1),
        weights: Callable[[], contextlib.AbstractContextManager] = contextlib.nullcontext,
        should_stop: Callable[[], bool] = _never,
        on_eval: EvalHook | None = None,
    ) -> None:
        super().__init__()
        self.config, self.goals, self.freq, self.max_steps = config, goals, freq, max_steps
        self.at_start = at_start
        self.out, self.seed = out, seed
        self.best = tuple(best)
        # timesteps and gradient steps of the last completed evaluation (-1: none)
        self.last_timesteps, self.last_updates = (int(v) for v in last)
        self.weights, self.should_stop, self.on_eval = weights, should_stop, on_eval
        self.stopped = False
        """Whether :attr:`on_eval` ended training."""
        self._next = freq

    def _on_training_start(self) -> None:
        self.env = make_env(self.config)
        self._next = (self.model.num_timesteps // self.freq + 1) * self.freq
        # the starting weights, not yet scored: a new run, or one resumed after an
        # interrupt cut the start's evaluation short (before any gradient step)
        fresh = gradient_steps(self.model) == 0 and not (self.out / "eval.csv").is_file()
        if self.at_start and fresh:
            self._evaluate_and_report()  # SB3 cannot stop here: a stop ends the first step

    def _on_step(self) -> bool:
        if not self.stopped and self.model.num_timesteps >= self._next:
            self._next += self.freq
            self._evaluate_and_report()
        return not self.stopped

    def _evaluate_and_report(self) -> None:
        row = self.evaluate()
        if row is not None and self.on_eval is not None and self.on_eval(row):
            self.stopped = True

    @property
    def last(self) -> list[int]:
        """``[timesteps, gradient steps]`` of the last completed evaluation (for the state)."""
        return [self.last_timesteps, self.last_updates]

    def final_due(self) -> bool:
        """Whether the model is one no evaluation has scored, so a final one is due.

        Not after :attr:`stopped`, nor when the last evaluation saw these gradient steps
        or lies within the last rollout: SB3 ends on a whole rollout (``train_freq``
        steps of every env), so a run whose budget fell inside one (a resumed run, or a
        budget that is no whole number of rollouts) ends a few steps after the
        evaluation at its budget, which is the run's last.
        """
        model = self.model
        rollout = 1
        freq = getattr(model, "train_freq", None)
        if freq is not None and getattr(freq.unit, "value", None) == "step":
            rollout = freq.frequency * model.n_envs
        within = self.last_timesteps >= 0 and model.num_timesteps - self.last_timesteps < rollout
        same_updates = self.last_updates == gradient_steps(model)
        return not (self.stopped or within or same_updates)

    def evaluate_final(self) -> dict[str, float] | None:
        """The final evaluation, reported to :attr:`on_eval` (which cannot stop anything now).

        Returns:
            Its row, or None when it was not due (:meth:`final_due`) or was abandoned.
        """
        if not self.final_due():
            return None
        row = self.evaluate()
        if row is not None and self.on_eval is not None:
            self.on_eval(row)
        return row

    def evaluate(self) -> dict[str, float] | None:
        """Evaluate the current model; save it if it is the best so far.

        Returns:
            The ``eval.csv`` row, or None when :attr:`should_stop` abandoned it.
        """
        model = self.model
        with self.weights():  # the weights scored are the ones saved as the best
            act = model_actor(model)
            eps = []
            for i, g in enumerate(self.goals):
                if self.should_stop():
                    return None
                eps.append(run_episode(self.env, act, g, self.seed + i, self.max_steps))
            rate = float(np.mean([e["success"] for e in eps]))
            steps = float(np.mean([e["steps"] for e in eps]))
            row = {
                "timesteps": model.num_timesteps,
                "success_rate": rate,
                "mean_steps": steps,
                "mean_return": float(np.mean([e["return"] for e in eps])),
            }
            self.logger.record("eval/success_rate", rate)
            self.logger.record("eval/mean_steps", steps)
            append_csv_row(self.out / "eval.csv", row)
            self.last_timesteps = model.num_timesteps
            self.last_updates = gradient_steps(model)
            if (rate, -steps) > self.best:
                self.best = (rate, -steps)
                save_model(model, self.out / "best_model.zip")
            return row


class ActorAverage(BaseCallback):
    """An exponential moving average of the actor's weights (Polyak averaging of the policy).

    After every gradient step the average moves toward the live actor by ``rate``,
    ``average <- average + rate * (actor - average)``; ``n`` steps seen at once move it
    by ``1 - (1 - rate) ** n``. Training never sees the average: :meth:`swapped` lays it
    into the actor for an evaluation or a save, and puts the live weights back after.
    The actor of SAC, TD3, DDPG and TQC (SB3's ``model.actor``); the critics and the
    target networks are left alone. Weight averaging flattens the narrow peaks an
    off-policy learner's policy passes through (Nikishin et al. 2018, "Improving
    stability in deep reinforcement learning with weight averaging").

    Args:
        rate: The average's step toward the actor per gradient step, in (0, 1).
        average: A saved average (:meth:`state`, a resumed run's), or None: it starts
            as the actor's weights when training starts.
    """

    def __init__(self, rate: float, average: dict[str, Any] | None = None) -> None:
        super().__init__()
        self.rate = rate
        self.average: dict[str, torch.Tensor] | None = None
        self._seen = 0
        if average is not None:
            self.average = average["weights"]
            self._seen = int(average["gradient_steps"])

    def _on_training_start(self) -> None:
        self.actor = self.model.actor
        if self.average is None:
            self.average = {k: v.detach().clone() for k, v in self.actor.state_dict().items()}
            self._seen = gradient_steps(self.model)

    def _on_step(self) -> bool:
        self.update()
        return True

    def update(self) -> None:
        """Move the average over the gradient steps taken since the last update."""
        n = gradient_steps(self.model) - self._seen
        if n <= 0:
            return
        weight = 1.0 - (1.0 - self.rate) ** n
        with torch.no_grad():
            for key, value in self.actor.state_dict().items():
                avg = self.average[key]
                if avg.is_floating_point():
                    avg.lerp_(value, weight)
                else:
                    avg.copy_(value)
        self._seen += n

    def state(self) -> dict[str, Any]:
        """The average and the gradient steps it has seen (``torch.save``-able)."""
        self.update()
        return {"weights": self.average, "gradient_steps": self._seen}

    @contextlib.contextmanager
    def swapped(self) -> Iterator[None]:
        """The averaged weights in the actor while the block runs."""
        self.update()
        live = {k: v.detach().clone() for k, v in self.actor.state_dict().items()}
        self.actor.load_state_dict(self.average)
        try:
            yield
        finally:
            self.actor.load_state_dict(live)


def append_csv_row(path: Path, row: dict[str, Any]) -> None:
    """Append ``row`` to the CSV at ``path`` (header first when new), rewriting it atomically."""
    old = path.read_text() if path.is_file() else ""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(row), lineterminator="\n")
    if not old:
        w.writeheader()
    w.writerow(row)
    write_text(path, old + buf.getvalue(), name="eval.csv")


class TrainingProgress(BaseCallback):
    """A progress bar over the environment steps left, on stderr (stdout is for JSON).

    SB3's own bar (``progress_bar=True``) draws through rich on stdout, where
    ``vine-mujoco train`` prints its summary.
    """

    def __init__(self) -> None:
        super().__init__()
        self._bar: tqdm | None = None

    def _on_training_start(self) -> None:
        left = self.locals["total_timesteps"] - self.model.num_timesteps
        self._bar = tqdm(total=max(0, left), desc="train", unit="step", leave=False)

    def _on_step(self) -> bool:
        self._bar.update(self.training_env.num_envs)
        return True

    def _on_training_end(self) -> None:
        if self._bar is not None:
            self._bar.close()
