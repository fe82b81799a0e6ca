"""Checkpoints and interrupts: the files ``--resume`` reads back, and the signal handling.

A run's checkpoint is ``out/checkpoints/``: ``latest.zip`` (the model),
``latest_replay.pkl`` (its replay buffer), ``latest_average.pt`` (the actor's average,
with ``algorithm.actor_average``) and ``latest_state.json`` (:func:`read_state`), each
written atomically, the state last. :class:`StopOnSignal` turns SIGINT (Ctrl-C) and
SIGTERM into a clean stop with such a checkpoint.
"""

from __future__ import annotations

import contextlib
import json
import signal
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import torch
from stable_baselines3.common.callbacks import BaseCallback

from vine_mujoco.config.outputs import atomic_path, write_json

STATE_FILE = "latest_state.json"
"""The training state beside ``latest.zip`` and ``latest_replay.pkl``."""
AVERAGE_FILE = "latest_average.pt"
"""The actor's average beside them, for ``algorithm.actor_average``."""
STATE_KEYS = ("timesteps", "episodes", "best", "train_seconds")
"""The keys every training state holds; ``last_eval`` (timesteps and gradient steps of
the last evaluation) is read where present."""


def save_model(model: Any, path: Path) -> None:
    """``model.save`` to a temporary zip renamed over ``path`` (never a truncated model)."""
    with atomic_path(path, name=path.name) as tmp:
        model.save(tmp)


class StopOnSignal(BaseCallback):
    """Stop training cleanly at the next step after SIGINT (Ctrl-C) or SIGTERM.

    Its handlers are in place while :meth:`handling` is open. While training runs, the
    first signal sets :attr:`received` and ends ``learn`` after the current step; a
    second SIGINT interrupts at once, but never while a checkpoint is written
    (:attr:`saving`). Once ``learn`` has ended (:attr:`finishing`) signals are noted,
    not raised, while training writes its last files; :meth:`settle` then gives the
    run's outcome. A signal that comes after an outcome of "no signal" is passed on to
    the handlers there were before, when :meth:`handling` closes: none is lost.
    """

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self) -> None:
        super().__init__()
        self.received: int | None = None
        """The first signal received, or None."""
        self.finishing = False
        self.saving = False
        self._settled: bool | None = None
        self._late: int | None = None
        self._old: dict[int, Any] = {}

    def requested(self) -> bool:
        """Whether a signal asked training to stop."""
        return self.received is not None

    def _handler(self, signum: int, frame: Any) -> None:
        if self._settled is not None:  # the outcome is out: pass a new signal on later
            if not self._settled and self._late is None:
                self._late = signum
            return
        insist = self.received is not None and signum == signal.SIGINT
        if insist and not (self.finishing or self.saving):
            raise KeyboardInterrupt
        if self.received is None:
            self.received = signum

    def settle(self) -> bool:
        """The run's outcome: whether a signal arrived (the run then counts as interrupted)."""
        self._settled = self.received is not None
        return self._settled

    @contextlib.contextmanager
    def handling(self) -> Iterator[StopOnSignal]:
        """Install the handlers for the block; on leaving, restore the previous ones.

        A signal that arrived after :meth:`settle` said "no signal" is raised again
        then, for the previous handlers (Python's SIGINT handler raises
        ``KeyboardInterrupt``). Outside the main thread no handler is installed.
        """
        for sig in self.SIGNALS:
            try:
                self._old.setdefault(sig, signal.signal(sig, self._handler))
            except ValueError:  # not the main thread: no handler, the default stays
                pass
        try:
            yield self
        finally:
            for sig, old in self._old.items():
                signal.signal(sig, old)
            self._old.clear()
            late, self._late = self._late, None
            if late is not None:
                signal.raise_signal(late)

    def _on_training_end(self) -> None:
        self.finishing = True

    def _on_step(self) -> bool:
        return self.received is None


class Checkpoints(BaseCallback):
    """Save model, replay buffer and training state every ``freq`` steps (``--resume``).

    Files in ``out/checkpoints/`` (the module docstring), each written atomically, the
    state last: a resume checks that the state and the model agree on the timesteps.
    Not SB3's ``CheckpointCallback``: that one keeps every checkpoint under a new name
    (with the replay buffer, about 30 MB each at 200,000 transitions) and knows nothing
    of the episode schedule or the best evaluation; a resume needs the latest of all
    three, together.

    Args:
        out: The run folder.
        freq: Environment steps between checkpoints.
        state: Returns the training state to store (:data:`STATE_KEYS`, ``last_eval``).
        guard: The signal handler that must not interrupt a checkpoint being written.
        average: Returns the actor's average to store (``latest_average.pt``), or None
            when training keeps none.
    """

    def __init__(
        self,
        out: Path,
        freq: int,
        state: Callable[[], dict[str, Any]],
        guard: StopOnSignal | None = None,
        average: Callable[[], dict[str, Any]] | None = None,
    ) -> None:
        super().__init__()
        self.dir, self.freq, self.state = out / "checkpoints", freq, state
        self.guard, self.average = guard, average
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
                    torch.save(self.average(), tmp)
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
    for key in STATE_KEYS:
        if key not in state:
            raise ValueError(f"resume: checkpoint state {str(path)!r} lacks {key!r}")
    last = state.get("last_eval", [-1, -1])
    if not (isinstance(last, list) and len(last) == 2 and all(type(v) is int for v in last)):
        raise ValueError(
            f"resume: checkpoint state {str(path)!r}: last_eval must be two integers "
            f"[timesteps, gradient steps], got {last!r}"
        )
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
