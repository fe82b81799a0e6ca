"""The exploration schedule: epsilon per episode (DQN) and learning after N episodes (all).

:class:`EpisodeEpsilon` is the schedule object a DQN model holds, pickled into its zip
(``exploration_schedule``); :class:`EpisodeSchedule` is the training callback that sets
it. Both take their state from a checkpoint (the episodes done), so ``--resume``
continues the schedule where an uninterrupted run would be.
"""

from __future__ import annotations

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from vine_mujoco.config.training import ExplorationConfig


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
