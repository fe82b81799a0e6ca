"""Training callbacks: the exploration schedule, periodic evaluation, checkpoints, SIGINT.

Their state (episodes done, the best evaluation so far) is part of a checkpoint
(:class:`Checkpoints`), so ``--resume`` continues the schedule and keeps the best model
where an uninterrupted run would.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import signal
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback

from vine_mujoco.config.outputs import atomic_path, write_json, write_text
from vine_mujoco.config.task import NavConfig
from vine_mujoco.config.training import ExplorationConfig
from vine_mujoco.envs.episodes import run_episode
from vine_mujoco.envs.nav import VineNavEnv


# --- schedules -------------------------------------------------------------------------
class EpisodeEpsilon:
    """A picklable exploration schedule whose value the callback sets."""

    def __init__(self, value: float) -> None:
        self.value = value

    def __call__(self, progress_remaining: float) -> float:
        """The current epsilon (SB3 schedule signature)."""
        return self.value


class EpisodeSchedule(BaseCallback):
    """Episode-based schedules: epsilon per episode (DQN), learning after N episodes (all).

    Args:
        exploration: The preset's exploration section (epsilon per episode, or a linear
            decay over a fraction of ``total`` steps; learning after N episodes).
        total: Total timesteps of the run (for ``fraction``).
        episodes: Episodes already done (a resumed run continues its schedule).
    """

    def __init__(self, exploration: ExplorationConfig, total: int, episodes: int = 0) -> None:
        super().__init__()
        self.config = exploration
        self.total = total
        self.episodes = episodes

    def _on_training_start(self) -> None:
        # epsilon-greedy is DQN's; the continuous algorithms explore through their policies
        self.greedy = hasattr(self.model, "exploration_schedule")
        self.schedule = EpisodeEpsilon(self.config.initial)
        if self.greedy:
            self.model.exploration_schedule = self.schedule
        if self.episodes < self.config.learning_starts_episodes:
            self.model.learning_starts = 2**62  # set when enough episodes are in
        self._update()

    @property
    def epsilon(self) -> float:
        """The exploration rate for the current episode count and step."""
        ex = self.config
        if ex.per_episode is not None:
            eps = ex.initial - ex.per_episode * self.episodes
        else:
            done = self.model.num_timesteps / max(1.0, ex.fraction * self.total)
            eps = ex.initial + (ex.final - ex.initial) * min(1.0, done)
        return max(ex.final, eps)

    def _update(self) -> None:
        if not self.greedy:
            return
        self.schedule.value = self.epsilon
        self.model.exploration_rate = self.schedule.value

    def _on_step(self) -> bool:
        finished = int(np.sum(self.locals["dones"]))
        if finished:
            self.episodes += finished
            starts = self.config.learning_starts_episodes
            if self.episodes >= starts and self.model.learning_starts > 2**61:
                self.model.learning_starts = self.model.num_timesteps
        self._update()
        self.logger.record("rollout/episodes", self.episodes)
        return True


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
    """

    def __init__(
        self,
        config: NavConfig,
        goals: np.ndarray,
        freq: int,
        max_steps: int,
        out: Path,
        seed: int,
        best: tuple[float, float] = (-1.0, 0.0),
        at_start: bool = False,
    ) -> None:
        super().__init__()
        self.config, self.goals, self.freq, self.max_steps = config, goals, freq, max_steps
        self.at_start = at_start
        self.out, self.seed = out, seed
        self.best = tuple(best)
        self.last_timesteps = -1
        """Timesteps of the last completed evaluation (-1: none yet)."""
        self.last_updates = -1
        """The model's gradient steps at the last completed evaluation (-1: none yet)."""
        self.should_stop = lambda: False
        """Checked between episodes: True abandons the evaluation (e.g. after SIGTERM)."""
        self.on_eval: Any = None
        """Called with each ``eval.csv`` row; True ends training (e.g. a pruned trial)."""
        self.stopped = False
        """Whether :attr:`on_eval` ended training."""
        self.weights: Any = contextlib.nullcontext
        """A context manager factory: the weights evaluated and saved as the best model
        are the model's while it is open (:meth:`ActorAverage.swapped`)."""
        self._next = freq

    def _on_training_start(self) -> None:
        self.env = VineNavEnv.from_config(self.config)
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

    def evaluate(self) -> dict[str, float] | None:
        """Evaluate the current model; save it if it is the best so far.

        Returns:
            The ``eval.csv`` row, or None when :attr:`should_stop` abandoned it.
        """
        from vine_mujoco.rl.agents import model_actor  # agents imports this module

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


def gradient_steps(model: Any) -> int:
    """The gradient steps ``model`` has taken (SB3's ``_n_updates``; 0 before any)."""
    return int(getattr(model, "_n_updates", 0))


def append_csv_row(path: Path, row: dict[str, Any]) -> None:
    """Append ``row`` to the CSV at ``path`` (header first when new), rewriting it atomically."""
    old = path.read_text() if path.is_file() else ""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(row), lineterminator="\n")
    if not old:
        w.writeheader()
    w.writerow(row)
    write_text(path, old + buf.getvalue(), name="eval.csv")


def save_model(model: Any, path: Path) -> None:
    """``model.save`` to a temporary zip renamed over ``path`` (never a truncated model)."""
    with atomic_path(path, name=path.name) as tmp:
        model.save(tmp)


# --- checkpoints and interrupts --------------------------------------------------------
STATE_FILE = "latest_state.json"
"""The training state beside ``latest.zip`` and ``latest_replay.pkl``."""
AVERAGE_FILE = "latest_average.pt"
"""The actor's average (:class:`ActorAverage`) beside them, for ``algorithm.actor_average``."""


class Checkpoints(BaseCallback):
    """Save model, replay buffer and training state every ``freq`` steps (``--resume``).

    Files in ``out/checkpoints/``: ``latest.zip``, ``latest_replay.pkl``,
    ``latest_average.pt`` (with ``algorithm.actor_average``) and ``latest_state.json``
    (timesteps, episodes, best evaluation, training seconds), each written atomically,
    the state last: a resume checks that the state and the model agree on the timesteps.
    Not SB3's ``CheckpointCallback``: that one keeps every checkpoint under a new name
    (with the replay buffer, about 30 MB each at 200,000 transitions) and knows nothing
    of the episode schedule or the best evaluation; a resume needs the latest of all
    three, together.

    Args:
        out: The run folder.
        freq: Environment steps between checkpoints.
        state: A callable returning the training state to store (a dict).
    """

    def __init__(self, out: Path, freq: int, state: Any) -> None:
        super().__init__()
        self.dir, self.freq, self.state = out / "checkpoints", freq, state
        self.guard: StopOnSignal | None = None
        """The signal handler that must not interrupt a checkpoint being written."""
        self.average: ActorAverage | None = None
        """The actor's average, saved with the checkpoint (``latest_average.pt``)."""
        self._next = freq

    def _on_training_start(self) -> None:
        self._next = (self.model.num_timesteps // self.freq + 1) * self.freq

    def _on_step(self) -> bool:
        if self.model.num_timesteps >= self._next:
            self._next += self.freq
            self.save()
        return True

    def save(self) -> None:
        """Write ``latest.zip``, ``latest_replay.pkl``, ``latest_average.pt``, the state last.

        The average only when training keeps one (``algorithm.actor_average``).

        While it writes, a second Ctrl-C does not interrupt it (:attr:`StopOnSignal.saving`).
        """
        guard = self.guard
        if guard is not None:
            guard.saving = True
        try:
            self.dir.mkdir(parents=True, exist_ok=True)
            save_model(self.model, self.dir / "latest.zip")
            with atomic_path(self.dir / "latest_replay.pkl", name="latest_replay.pkl") as tmp:
                self.model.save_replay_buffer(tmp)
            if self.average is not None:
                with atomic_path(self.dir / AVERAGE_FILE, name=AVERAGE_FILE) as tmp:
                    torch.save(self.average.state(), tmp)
            write_json(self.dir / STATE_FILE, self.state(), name=STATE_FILE)
        finally:
            if guard is not None:
                guard.saving = False


def read_state(out: Path) -> dict[str, Any]:
    """The training state of the run in ``out`` (:class:`Checkpoints`), or a ValueError."""
    path = Path(out) / "checkpoints" / STATE_FILE
    try:
        state = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise ValueError(
            f"resume: cannot read the checkpoint state {str(path)!r} ({exc})"
        ) from None
    for key in ("timesteps", "episodes", "best", "train_seconds"):
        if key not in state:
            raise ValueError(f"resume: checkpoint state {str(path)!r} lacks {key!r}")
    return state


def read_average(out: Path) -> dict[str, Any]:
    """The actor's average saved with the checkpoint of the run in ``out``, or a ValueError."""
    path = Path(out) / "checkpoints" / AVERAGE_FILE
    try:
        saved = torch.load(path, weights_only=True)
    except Exception as exc:  # a missing, truncated or foreign file
        raise ValueError(
            f"resume: cannot read the actor's average {str(path)!r} ({exc}); the run trains "
            "with algorithm.actor_average, its checkpoint must hold it"
        ) from None
    ok = isinstance(saved, dict) and {"weights", "gradient_steps"} <= set(saved)
    ok = ok and isinstance(saved["weights"], dict) and type(saved["gradient_steps"]) is int
    if not ok or not all(isinstance(v, torch.Tensor) for v in saved["weights"].values()):
        raise ValueError(f"resume: {str(path)!r} is not an actor's average")
    return saved


def check_average(saved: dict[str, Any], actor: torch.nn.Module, out: Path) -> None:
    """Raise a ValueError unless ``saved`` (:func:`read_average`) fits ``actor``'s weights."""

    def layout(weights: dict[str, Any]) -> dict[str, Any]:
        return {k: (tuple(v.shape), v.dtype) for k, v in weights.items()}

    have, want = layout(saved["weights"]), layout(actor.state_dict())
    if have != want:
        path = Path(out) / "checkpoints" / AVERAGE_FILE
        raise ValueError(
            f"resume: {str(path)!r} does not fit the model's actor (its weights differ)"
        )


class StopOnSignal(BaseCallback):
    """Stop training cleanly at the next step after SIGINT (Ctrl-C) or SIGTERM.

    While training runs, the first signal sets a flag that ends ``learn`` after the
    current step (training then saves a checkpoint); a second SIGINT interrupts at once,
    but never while a checkpoint is written (:attr:`saving`). Once ``learn`` has ended
    (:attr:`finishing`) further signals are noted and ignored while training writes its
    last files; :meth:`restore` puts the previous handlers back.
    """

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self) -> None:
        super().__init__()
        self.received: int | None = None
        self.finishing = False
        self.saving = False
        self._old: dict[int, Any] = {}

    def _handler(self, signum: int, frame: Any) -> None:
        insist = self.received is not None and signum == signal.SIGINT
        if insist and not (self.finishing or self.saving):
            raise KeyboardInterrupt
        if self.received is None:
            self.received = signum

    def _on_training_start(self) -> None:
        for sig in self.SIGNALS:
            try:
                self._old.setdefault(sig, signal.signal(sig, self._handler))
            except ValueError:  # not the main thread: no handler, the default stays
                pass

    def _on_training_end(self) -> None:
        self.finishing = True

    def restore(self) -> None:
        """Put back the handlers there were before training."""
        for sig, old in self._old.items():
            signal.signal(sig, old)
        self._old.clear()

    def _on_step(self) -> bool:
        return self.received is None
