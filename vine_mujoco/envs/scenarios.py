"""The paper's three scenarios, seeded goal samples, and one evaluation episode."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import PAPER_OBSTACLE
from vine_mujoco.envs.nav import NavConfig, VineNavEnv, goal_reachable

Policy = Callable[[NDArray, VineNavEnv], int]
"""A policy maps (observation, env) to an action."""

SCENARIOS: dict[str, dict[str, Any]] = {
    "fixed-goal": {"goal": (1.0, 3.0), "obstacles": ()},
    "varying-goal": {"goal": None, "obstacles": ()},
    "obstacle": {"goal": None, "obstacles": (PAPER_OBSTACLE,)},
}
"""The paper's three experiments: goal (None = sampled) and obstacles."""


def sample_goals(
    config: NavConfig, n: int, seed: int, reachable_only: bool = False
) -> NDArray[np.float64]:
    """``n`` goals uniform over the config's sampling ranges, from ``seed``.

    With ``reachable_only``, uniform goals that fail :func:`goal_reachable` are skipped.
    """
    rng = np.random.default_rng(seed)
    if not reachable_only:
        x = rng.uniform(*config.goal_x_range, size=n)
        y = rng.uniform(*config.goal_y_range, size=n)
        return np.column_stack([x, y])
    goals: list[tuple[float, float]] = []
    while len(goals) < n:
        x = float(rng.uniform(*config.goal_x_range))
        y = float(rng.uniform(*config.goal_y_range))
        if goal_reachable(x, y, config):
            goals.append((x, y))
    return np.array(goals, dtype=float).reshape(-1, 2)


def run_episode(
    env: VineNavEnv,
    policy: Policy,
    goal: NDArray,
    seed: int,
    max_steps: int,
) -> dict[str, Any]:
    """One episode to ``goal``; returns steps, success, return, final distance, actions."""
    obs, info = env.reset(seed=seed, options={"goal": (float(goal[0]), float(goal[1]))})
    ret, steps, actions, distances = 0.0, 0, [], [info["distance"]]
    terminated = False
    while steps < max_steps and not terminated:
        a = int(policy(obs, env))
        obs, r, terminated, _, info = env.step(a)
        ret += float(r)
        steps += 1
        actions.append(a)
        distances.append(info["distance"])
    return {
        "goal": [float(goal[0]), float(goal[1])],
        "success": bool(info["is_success"]),
        "steps": steps,
        "return": ret,
        "final_distance_m": float(info["distance"]),
        "actions": actions,
        "distances": [float(d) for d in distances],
    }
