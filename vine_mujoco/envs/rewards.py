"""The task's reward: the paper's two terms and their weighting (``NavConfig``'s reward fields).

:class:`~vine_mujoco.envs.nav.VineNavEnv`'s docstring holds the table; the goal-conditioned
env recomputes the same terms for any tip and goal (``GoalVineNavEnv.compute_reward``).
"""

from __future__ import annotations

import math

from vine_mujoco.config.task import NavConfig


def reward_terms(d: float, config: NavConfig) -> tuple[float, float]:
    """The paper's reward at tip-goal distance ``d``: ``(r_goal, r_distance)``, unweighted.

    ``r_goal = success_reward`` when ``d < d_max`` (the episode ends), else
    ``r_distance = 1 - ln(1 + d) / ln(1 + d_max)``; the paper's reward is their sum.
    """
    if d < config.d_max:
        return config.success_reward, 0.0
    return 0.0, 1.0 - math.log1p(d) / math.log1p(config.d_max)


def step_reward_terms(
    config: NavConfig, d: float, last_d: float, terminated: bool
) -> tuple[float, float]:
    """The weighted terms ``(reward_goal, reward_distance)`` of a step from ``last_d`` to ``d``.

    Args:
        config: The task (``distance_reward``, ``potential_discount`` and the weights).
        d: The tip-goal distance after the step (m).
        last_d: The distance before it (m); read only by ``distance_reward="potential"``.
        terminated: Whether the step ends the episode on success (the potential is then 0).

    Returns:
        The two terms; the step's reward is exactly their sum.
    """
    r_goal, r_dist = reward_terms(d, config)
    if config.distance_reward == "potential":
        r_dist = last_d - config.potential_discount * (0.0 if terminated else d)
    if config.goal_weight != 1.0:
        r_goal = config.goal_weight * r_goal
    if config.distance_weight != 1.0:
        r_dist = config.distance_weight * r_dist
    return r_goal, r_dist


__all__ = ["reward_terms", "step_reward_terms"]
