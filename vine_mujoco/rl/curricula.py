"""Training-only wrappers: goal curricula (near-base, hard, failed goals) and reward scaling."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from vine_mujoco.envs.nav import NavConfig, goal_reachable
from vine_mujoco.envs.scenarios import sample_goals
from vine_mujoco.rl.planning import cached_search


class NearBaseGoals(gym.Wrapper):
    """Training only: sometimes a goal near the base.

    With probability ``p`` per episode the goal is uniform in x in [0, 1], y in [-1, 1]
    (such goals need long loops and are rare under the uniform sampling; when the
    environment samples only reachable goals, so does this wrapper); otherwise it is the
    environment's own.
    """

    def __init__(self, env: gym.Env, p: float, seed: int) -> None:
        super().__init__(env)
        self.p = float(p)
        self.rng = np.random.default_rng(seed)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Reset, sometimes with a near-base goal."""
        options = dict(options or {})
        if "goal" not in options and self.rng.random() < self.p:
            config = self.env.unwrapped.config
            while True:
                goal = (float(self.rng.uniform(0, 1)), float(self.rng.uniform(-1, 1)))
                if not config.reachable_goals_only or goal_reachable(*goal, config):
                    break
            options["goal"] = goal
        return self.env.reset(seed=seed, options=options)


def hard_goal_pool(
    config: NavConfig,
    min_steps: int,
    max_steps: int = 200,
    n_candidates: int = 20_000,
    seed: int = 0,
    cache_dir: str | Path = "runs/cache",
) -> NDArray[np.float64]:
    """Goals of the config's distribution that the optimal planner needs >= ``min_steps`` for.

    ``n_candidates`` goals are drawn as the environment draws them (reachable only when it
    samples reachable goals) and kept when the planner (:mod:`vine_mujoco.rl.planning`,
    searched once and cached) reaches them within ``max_steps`` but in no fewer than
    ``min_steps``: the long loops near the base and the goals behind an obstacle.

    Raises:
        ValueError: If no candidate is that hard.
    """
    table = cached_search(replace(config, goal=None), max_steps, cache_dir, progress=True)
    goals = sample_goals(config, n_candidates, seed, reachable_only=config.reachable_goals_only)
    nodes = table.goal_nodes(goals, max_steps)
    steps = np.where(nodes >= 0, table.depth[np.maximum(nodes, 0)], -1)
    pool = goals[steps >= min_steps]
    if not len(pool):
        raise ValueError(f"hard_goal_steps: no goal needs {min_steps} or more planner steps")
    return pool


class HardGoals(gym.Wrapper):
    """Training only: sometimes a goal from a pool of hard goals (:func:`hard_goal_pool`).

    With probability ``p`` per episode the goal is drawn uniformly from ``pool``;
    otherwise it is the environment's own. Uniform sampling rarely gives the goals that
    need long manoeuvres, which the agents miss most.
    """

    def __init__(self, env: gym.Env, p: float, pool: NDArray, seed: int) -> None:
        super().__init__(env)
        self.p = float(p)
        self.pool = np.asarray(pool, dtype=float)
        self.rng = np.random.default_rng(seed)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Reset, sometimes with a hard goal."""
        options = dict(options or {})
        if "goal" not in options and self.rng.random() < self.p:
            x, y = self.pool[self.rng.integers(len(self.pool))]
            options["goal"] = (float(x), float(y))
        return self.env.reset(seed=seed, options=options)


class FailedGoalReplay(gym.Wrapper):
    """Training only: sometimes replay a goal the agent failed on (wraps the time limit).

    A goal whose episode ends without success (truncated) joins a list of at most
    ``capacity`` goals (oldest dropped); it leaves the list once an episode on it
    succeeds. With probability ``p`` per episode (and a non-empty list) the goal is
    drawn from the list. Training then dwells on the goals the agent misses (near-base
    loops, goals behind the obstacle) without a hand-made curriculum.
    """

    def __init__(self, env: gym.Env, p: float, seed: int, capacity: int = 500) -> None:
        super().__init__(env)
        self.p = float(p)
        self.capacity = int(capacity)
        self.rng = np.random.default_rng(seed)
        self.failed: list[tuple[float, float]] = []

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Reset, sometimes with a goal failed before."""
        options = dict(options or {})
        if "goal" not in options and self.failed and self.rng.random() < self.p:
            options["goal"] = self.failed[int(self.rng.integers(len(self.failed)))]
        return self.env.reset(seed=seed, options=options)

    def step(self, action):
        """Step; at an episode's end, update the list of failed goals."""
        obs, reward, terminated, truncated, info = self.env.step(action)
        if terminated or truncated:
            goal = (float(info["goal"][0]), float(info["goal"][1]))
            if info["is_success"]:
                if goal in self.failed:
                    self.failed.remove(goal)
            elif goal not in self.failed:
                self.failed.append(goal)
                if len(self.failed) > self.capacity:
                    self.failed.pop(0)
        return obs, reward, terminated, truncated, info


class ScaleReward(gym.Wrapper):
    """Training only: the reward as ``scale * r_goal + distance_scale * r_distance``.

    The terms are the env's ``info["reward_goal"]`` and ``info["reward_distance"]``
    (they sum to the paper's reward); with equal scales this is the paper's reward times
    ``scale``. With ``potential=True`` the distance term is replaced by potential-based
    shaping on the tip-goal distance d (Ng, Harada and Russell 1999): ``distance_scale *
    (d - gamma * d')`` per step, with ``d' = 0`` once the goal is reached. It sums along
    any path to the difference of the potentials, so it does not change which policy is
    optimal for the success reward, which is then the fewest steps (the planner's); the
    paper's term instead charges every step by its distance, so a loop that swings away
    from the goal before it comes back costs more than stalling near it. Evaluation
    always uses the paper's reward.
    """

    def __init__(
        self,
        env: gym.Env,
        scale: float,
        distance_scale: float | None = None,
        potential: bool = False,
        gamma: float = 0.99,
    ) -> None:
        super().__init__(env)
        self.scale = float(scale)
        self.distance_scale = self.scale if distance_scale is None else float(distance_scale)
        self.potential = bool(potential)
        self.gamma = float(gamma)
        self._d = 0.0

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Reset; remember the starting distance for the potential."""
        obs, info = self.env.reset(seed=seed, options=options)
        self._d = float(info["distance"])
        return obs, info

    def step(self, action):
        """Step, rescaling the reward terms."""
        obs, _, terminated, truncated, info = self.env.step(action)
        if self.potential:
            d = 0.0 if terminated else float(info["distance"])
            shaping = self._d - self.gamma * d
            self._d = float(info["distance"])
        else:
            shaping = info["reward_distance"]
        reward = self.scale * info["reward_goal"] + self.distance_scale * shaping
        return obs, reward, terminated, truncated, info
