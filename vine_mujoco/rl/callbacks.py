"""Training callbacks: episode schedules, periodic evaluation, checkpoints."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from vine_mujoco.envs.nav import NavConfig, VineNavEnv
from vine_mujoco.envs.scenarios import run_episode


# --- schedules -------------------------------------------------------------------------
class EpisodeEpsilon:
    """A picklable exploration schedule whose value the callback sets."""

    def __init__(self, value: float) -> None:
        self.value = value

    def __call__(self, progress_remaining: float) -> float:
        """The current epsilon (SB3 schedule signature)."""
        return self.value


class EpisodeSchedule(BaseCallback):
    """Episode-based schedules: epsilon per episode, learning after N episodes.

    Args:
        learning_starts_episodes: Gradient updates begin after this many episodes.
        initial, final: Epsilon bounds.
        per_episode: Epsilon decrement per finished episode (the paper: 0.05), or None.
        fraction: Linear decay over this fraction of ``total`` steps instead, or None.
        total: Total timesteps (for ``fraction``).
    """

    def __init__(
        self,
        learning_starts_episodes: int,
        initial: float,
        final: float,
        per_episode: float | None = None,
        fraction: float | None = None,
        total: int = 1,
    ) -> None:
        super().__init__()
        self.n_start = learning_starts_episodes
        self.initial, self.final = initial, final
        self.per_episode, self.fraction, self.total = per_episode, fraction, total
        self.episodes = 0
        self._start_steps = 0

    def _on_training_start(self) -> None:
        self.schedule = EpisodeEpsilon(self.initial)
        self.model.exploration_schedule = self.schedule
        self._start_steps = self.model.num_timesteps
        if self.episodes < self.n_start:
            self.model.learning_starts = 2**62  # set when enough episodes are in
        self._update()

    def _update(self) -> None:
        if self.per_episode is not None:
            eps = self.initial - self.per_episode * self.episodes
        else:
            done = self.model.num_timesteps / max(1.0, self.fraction * self.total)
            eps = self.initial + (self.final - self.initial) * min(1.0, done)
        self.schedule.value = max(self.final, eps)
        self.model.exploration_rate = self.schedule.value

    def _on_step(self) -> bool:
        finished = int(np.sum(self.locals["dones"]))
        if finished:
            self.episodes += finished
            if self.episodes >= self.n_start and self.model.learning_starts > 2**61:
                self.model.learning_starts = self.model.num_timesteps
        self._update()
        self.logger.record("rollout/episodes", self.episodes)
        return True


class GoalSetEval(BaseCallback):
    """Every ``freq`` steps, run the greedy policy on a fixed goal set; keep the best model.

    Best = highest success rate, then fewest mean steps. Rows go to ``eval.csv``.
    """

    def __init__(
        self, config: NavConfig, goals: np.ndarray, freq: int, max_steps: int, out: Path, seed: int
    ) -> None:
        super().__init__()
        self.config, self.goals, self.freq, self.max_steps = config, goals, freq, max_steps
        self.out, self.seed = out, seed
        self.best: tuple[float, float] = (-1.0, 0.0)
        self._next = freq

    def _on_training_start(self) -> None:
        self.env = VineNavEnv.from_config(self.config)
        self._next = (self.model.num_timesteps // self.freq + 1) * self.freq

    def _on_step(self) -> bool:
        if self.model.num_timesteps < self._next:
            return True
        self._next += self.freq
        self.evaluate()
        return True

    def evaluate(self) -> dict[str, float]:
        """Evaluate the current model; save it if it is the best so far."""
        model = self.model

        def act(obs: np.ndarray, env: VineNavEnv) -> int:
            return int(model.predict(obs, deterministic=True)[0])

        eps = [
            run_episode(self.env, act, g, self.seed + i, self.max_steps)
            for i, g in enumerate(self.goals)
        ]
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
        path = self.out / "eval.csv"
        new = not path.exists()
        with path.open("a", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(row))
            if new:
                w.writeheader()
            w.writerow(row)
        if (rate, -steps) > self.best:
            self.best = (rate, -steps)
            model.save(self.out / "best_model.zip")
        return row


class Checkpoints(BaseCallback):
    """Save the model and its replay buffer every ``freq`` steps (``--resume`` reads them)."""

    def __init__(self, out: Path, freq: int) -> None:
        super().__init__()
        self.dir, self.freq = out / "checkpoints", freq
        self._next = freq

    def _on_training_start(self) -> None:
        self._next = (self.model.num_timesteps // self.freq + 1) * self.freq

    def _on_step(self) -> bool:
        if self.model.num_timesteps >= self._next:
            self._next += self.freq
            self.save()
        return True

    def save(self) -> None:
        """Write ``latest.zip`` and ``latest_replay.pkl``."""
        self.dir.mkdir(parents=True, exist_ok=True)
        self.model.save(self.dir / "latest.zip")
        self.model.save_replay_buffer(self.dir / "latest_replay.pkl")
