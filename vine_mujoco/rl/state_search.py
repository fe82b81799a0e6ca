"""The planner from any state: a breadth-first search that starts from a saved env state.

:func:`~vine_mujoco.rl.planning.search` searches from the reset and holds the whole tree;
:class:`StatePlanner` answers one query, a saved state (``env.save_state()``) and a goal:
the same breadth-first search over the same action lattice (the moves
:data:`~vine_mujoco.rl.planning.MOVES` in their order, a node per (s, kappa)
:func:`~vine_mujoco.rl.planning.lattice_key`, the first path to a node kept, a blocked
step not expanded), stepping the same simulator, that stops at the first node whose tip
lies within ``d_max`` of the goal. Nodes are reached in breadth-first order, so that node
is the shallowest and, from the reset state, the very node of ``search()``'s table:
the same plan, action for action.

When no node within the step budget reaches the goal, the answer is the *closest
approach*: the path to the reached node whose tip lies nearest the goal (the first in
breadth-first order among ties, so the shallowest), the fallback of
:meth:`~vine_mujoco.rl.planning.PlanTable.plan` too; its first action is the label, and
``HOLD`` when no node comes nearer than the start state itself. Growth is irreversible,
so a state grown past a goal's reach often has no plan: a learner that drives there still
gets an action that goes as near as the lattice allows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vine_mujoco.config.checks import check_finite, check_int_at_least
from vine_mujoco.config.task import NavConfig
from vine_mujoco.envs.make import make_env
from vine_mujoco.rl.planning import HOLD, expand_lattice, planner_config


@dataclass(frozen=True)
class StatePlan:
    """The answer to one query of :class:`StatePlanner`."""

    actions: tuple[int, ...]
    """The fewest-step plan to the goal, or the way to the closest approach."""
    reachable: bool
    """Whether the plan ends within ``d_max`` of the goal."""
    distance: float
    """Tip-goal distance at the plan's end (m)."""
    nodes: int
    """Lattice nodes reached by the search, the start included."""

    @property
    def action(self) -> int:
        """The label: the plan's first action (``HOLD`` for an empty plan)."""
        return self.actions[0] if self.actions else HOLD

    @property
    def steps(self) -> int:
        """The plan's length."""
        return len(self.actions)


class StatePlanner:
    """Breadth-first searches from saved states of ``config``'s task (module docstring).

    Args:
        config: The task: its dynamics and obstacles (as :func:`~vine_mujoco.rl.planning.
            search` reads them: goal, reward and goal changes ignored) and its success
            radius ``d_max``. The states it is given must come from an env of the same
            dynamics and obstacles.

    Raises:
        ValueError: As the env of ``config`` (e.g. a start vine through an obstacle).
    """

    def __init__(self, config: NavConfig) -> None:
        self.config = config
        self._env = make_env(planner_config(config))
        self._env.reset(seed=0)

    def plan(self, state: tuple, goal: tuple[float, float], max_steps: int) -> StatePlan:
        """The fewest-step plan from ``state`` to ``goal``, or the closest approach.

        Args:
            state: A ``save_state()`` of an env of this task (loaded, never changed).
            goal: The goal (x, y) in metres, in the world frame.
            max_steps: Depth limit (>= 0): the steps left in the episode.

        Raises:
            ValueError: For a goal that is not two finite numbers or a bad ``max_steps``.
        """
        g = _check_goal(goal)
        check_int_at_least("max_steps", max_steps, 0)
        env, d_max = self._env, self.config.d_max
        env.load_state(state)
        best_d = float(np.linalg.norm(env.tip - g))
        if best_d < d_max:
            return StatePlan((), True, best_d, 1)
        parent, action, best = [-1], [-1], 0
        for _, node, a, info in expand_lattice(env, state, max_steps):
            parent.append(node)
            action.append(a)
            d = float(np.linalg.norm(info["tip"] - g))
            if d < d_max:
                return StatePlan(_path(parent, action), True, d, len(parent))
            if d < best_d:
                best_d, best = d, len(parent) - 1
        return StatePlan(_path(parent, action, best), False, best_d, len(parent))

    def close(self) -> None:
        """Release the search's env."""
        self._env.close()


def plan_from_state(
    config: NavConfig, state: tuple, goal: tuple[float, float], max_steps: int
) -> StatePlan:
    """One query of a fresh :class:`StatePlanner` (build one planner for many queries)."""
    planner = StatePlanner(config)
    try:
        return planner.plan(state, goal, max_steps)
    finally:
        planner.close()


def _path(parent: list[int], action: list[int], node: int | None = None) -> tuple[int, ...]:
    """The actions from the start to ``node`` (default the last node)."""
    node = len(parent) - 1 if node is None else node
    out = []
    while parent[node] >= 0:
        out.append(action[node])
        node = parent[node]
    return tuple(out[::-1])


def _check_goal(goal: tuple[float, float]) -> np.ndarray:
    try:
        x, y = goal
    except (TypeError, ValueError):
        raise ValueError(f"goal must be two numbers (x, y) in m, got {goal!r}") from None
    return np.array([check_finite("goal[0]", x), check_finite("goal[1]", y)])


__all__ = ["StatePlan", "StatePlanner", "plan_from_state"]
