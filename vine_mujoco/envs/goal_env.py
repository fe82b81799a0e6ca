"""``GoalVineNavEnv``: the navigation task as a goal-conditioned env, for HER."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.envs.nav import VineNavEnv


class GoalVineNavEnv(VineNavEnv):
    """:class:`VineNavEnv` with ``observation="goal"`` and a vectorised ``compute_reward``.

    The observation is Gymnasium's goal-conditioned mapping: ``observation`` (s, kappa,
    ds/dt, dkappa/dt, x_o, y_o: the paper's entries that do not depend on the goal),
    ``achieved_goal`` (the tip) and ``desired_goal`` (the goal), all float32. SB3's
    ``HerReplayBuffer`` relabels stored transitions with other goals and asks
    :meth:`compute_reward` for their rewards, so the reward is a function of the tip and
    the goal alone: the paper's distance term (``distance_reward="paper"``), the success
    term, the weights. Everything else (actions, physics, ``info``, both backends) is
    :class:`VineNavEnv`'s. The distance behind the reward, the success and the
    termination is measured between the float32 tip and goal of the observation, so
    that ``compute_reward(obs["achieved_goal"], obs["desired_goal"], info)`` is exactly
    the step's reward (it differs from the float64 distance by about 1e-7 m).

    Args:
        **kwargs: As :class:`VineNavEnv` (``observation`` is ``"goal"``).
    """

    goal_conditioned = True

    def __init__(self, **kwargs: Any) -> None:
        if kwargs.setdefault("observation", "goal") != "goal":
            raise ValueError(f"observation must be 'goal' here, got {kwargs['observation']!r}")
        super().__init__(**kwargs)

    def compute_reward(
        self, achieved_goal: NDArray, desired_goal: NDArray, info: Any = None
    ) -> NDArray[np.float64] | float:
        """The reward for tips ``achieved_goal`` aiming at ``desired_goal`` (leading axes)."""
        goal, dist = self._terms(self._goal_distance(achieved_goal, desired_goal))
        reward = goal + dist
        return float(reward) if reward.ndim == 0 else reward

    # --- VineNavEnv hooks ----------------------------------------------------------------
    def _distance(self) -> float:
        return float(self._goal_distance(self._backend.tip, self._goal_v))

    def _reward_terms(self, d: float, terminated: bool) -> tuple[float, float]:
        self._last_d = d
        goal, dist = self._terms(np.asarray(d))
        return float(goal), float(dist)

    # --- helpers -------------------------------------------------------------------------
    @staticmethod
    def _goal_distance(a: NDArray, g: NDArray) -> NDArray[np.float64]:
        a = np.asarray(a, dtype=np.float32).astype(float)
        g = np.asarray(g, dtype=np.float32).astype(float)
        return np.sqrt(np.sum((a - g) ** 2, axis=-1))

    def _terms(self, d: NDArray) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        c = self.config
        hit = d < c.d_max
        goal = np.where(hit, c.goal_weight * c.success_reward, 0.0)
        dist = np.where(hit, 0.0, c.distance_weight * (1.0 - np.log1p(d) / math.log1p(c.d_max)))
        return goal, dist
