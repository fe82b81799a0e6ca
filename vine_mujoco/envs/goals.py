"""Goal sampling: the task owns it (dm_control's ``initialize_episode`` way).

One component, :class:`GoalSampler`, draws every episode's goal: from the training
curriculum (:class:`~vine_mujoco.config.task.GoalCurriculum`: a failed goal replayed, a
hard goal, a goal near the base) when one of its sources fires, else the task's own
(uniform over the sampling ranges, or reachable goals only). The evaluation goal sets
(:func:`sample_goals`) draw from the same uniform distribution; :func:`clear_goals` draws
a scene's goals outside its safe zones (``evaluate --scenes``, ``distill``).

Frames: the sampling ranges, the near-base region and the arcs of the reachability check
are the vine's (relative to ``NavConfig.base``): :class:`GoalSampler`, :func:`draw_goal`
and :func:`goal_reachable` take and give vine-frame positions and obstacles. The goals a
caller hands to the env (:func:`sample_goals`, the curriculum's ``hard_goal_pool``) are in
the world frame, as the env's ``goal`` and ``info["goal"]`` are.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.obstacles import SceneObstacle, point_axis_distance
from vine_mujoco.config.task import NavConfig
from vine_mujoco.core.frames import obstacles_to_vine, to_vine, to_world
from vine_mujoco.core.zones import self_depth
from vine_mujoco.reference.kinematics import planar_inverse, planar_tip

NEAR_BASE_X = (0.0, 1.0)
"""x range of near-base goals (m)."""
NEAR_BASE_Y = (-1.0, 1.0)
"""y range of near-base goals (m)."""
_MAX_TRIES = 10_000

# Unit offsets probed around a goal by goal_reachable: the goal and rings
# of 0.5 and 0.95 (times d_max) in 16 directions.
_PROBE_OFFSETS = [(0.0, 0.0)] + [
    (r * math.cos(a), r * math.sin(a))
    for r in (0.5, 0.95)
    for a in np.linspace(0.0, 2.0 * math.pi, 16, endpoint=False)
]


def _arc_clear_of_itself(s: float, kappa: float, c: NavConfig) -> bool:
    """Whether the free arc (s, kappa) keeps its segment ends ``2 r_r`` apart (Eq. 2)."""
    e = c.vine.segment_length
    arcs = np.append(np.arange(1, math.ceil(s / e - 1e-9)) * e, s)
    ends = np.vstack([np.zeros((1, 2)), planar_tip(arcs, kappa)])
    return self_depth(ends, c.vine.robot_radius) <= 1e-9


def _arc_reaches(x: float, y: float, c: NavConfig) -> bool:
    """Whether the tip of an arc with s in [s0, s_max], |kappa| <= kappa_max is at (x, y).

    The circle through the base tangent to +x and through (x, y) fixes kappa (Eq. 1-2,
    inverted by :func:`planar_inverse`); its first pass has length s, and each further
    loop adds ``2 pi / |kappa|``. With ``self_contact`` a loop closes on the vine's own
    body: only first passes whose segment ends keep ``2 r_r`` apart count (coiled
    shapes, which steering a grown vine into its own body makes, are not arcs: the
    planner's "reachable" finds them, this sampler does not).
    """
    try:
        s, k = planar_inverse(x, y)
    except ValueError:
        return False
    if abs(k) > c.kappa_max:
        return False
    if c.self_contact:
        return c.s0 <= s <= c.s_max and _arc_clear_of_itself(s, k, c)
    if s >= c.s0 or k == 0.0:
        return c.s0 <= s <= c.s_max
    loop = 2.0 * math.pi / abs(k)
    s += math.ceil((c.s0 - s) / loop) * loop  # the first pass at least s0 long
    return s <= c.s_max


def goal_reachable(
    x: float, y: float, config: NavConfig, obstacles: tuple[SceneObstacle, ...] | None = None
) -> bool:
    """Whether an arc's tip gets within ``d_max`` of (x, y), outside every obstacle's safe circle.

    Arcs have s in [s0, s_max] and |kappa| <= kappa_max, looping passes included
    (goals near the base are reached by going once around a circle); "within d_max" is
    checked at the goal and on rings of 0.5 and 0.95 d_max around it. This is what
    ``reachable_goals_only`` samples; on the evaluation goal sets it agrees with the
    planner's "reachable" (tested).

    Args:
        x: Goal x (m), in the vine's frame.
        y: Goal y (m), in the vine's frame.
        config: The task (s0, s_max, kappa_max, d_max, robot radius).
        obstacles: Obstacles to keep clear of, in the vine's frame; default
            ``config.obstacles`` mapped into it (``config.base``).
    """
    if obstacles is None:
        obstacles = obstacles_to_vine(config.obstacles, config.base)
    reach = config.vine.robot_radius  # no tip enters an obstacle's safe circle r_o + r_r
    if not all(point_axis_distance(x, y, o) > o.radius + reach for o in obstacles):
        return False
    d = config.d_max
    return any(_arc_reaches(x + d * u, y + d * v, config) for u, v in _PROBE_OFFSETS)


def draw_goal(
    rng: np.random.Generator,
    config: NavConfig,
    obstacles: tuple[SceneObstacle, ...],
    x_range: tuple[float, float] | None = None,
    y_range: tuple[float, float] | None = None,
    reachable_only: bool | None = None,
) -> tuple[float, float]:
    """One goal uniform over the ranges (x drawn before y), reachable only if asked.

    In the vine's frame, as the ranges are.

    Args:
        rng: The generator drawn from.
        config: The task (ranges, reachability).
        obstacles: The episode's obstacles, in the vine's frame.
        x_range: Default ``config.goal_x_range``.
        y_range: Default ``config.goal_y_range``.
        reachable_only: Default ``config.reachable_goals_only``.

    Raises:
        ValueError: If no reachable goal turns up in 10,000 draws.
    """
    xr = config.goal_x_range if x_range is None else x_range
    yr = config.goal_y_range if y_range is None else y_range
    only = config.reachable_goals_only if reachable_only is None else reachable_only
    for _ in range(_MAX_TRIES):
        x = float(rng.uniform(*xr))
        y = float(rng.uniform(*yr))
        if not only or goal_reachable(x, y, config, obstacles):
            return (x, y)
    raise ValueError(
        f"reachable_goals_only: no reachable goal found in {_MAX_TRIES} draws over "
        f"x in {xr}, y in {yr}"
    )


def sample_goals(
    config: NavConfig, n: int, seed: int, reachable_only: bool = False
) -> NDArray[np.float64]:
    """``n`` goals uniform over the config's sampling ranges, from ``seed``: shape (n, 2).

    Without ``reachable_only`` all x are drawn, then all y (the evaluation goal sets of
    the README); with it, goals one by one (x, then y) as the env draws them, skipping
    those that fail :func:`goal_reachable`. Drawn in the vine's frame (the ranges are
    relative to ``config.base``), returned in the world frame (the env's ``goal``).
    """
    rng = np.random.default_rng(seed)
    if not reachable_only:
        x = rng.uniform(*config.goal_x_range, size=n)
        y = rng.uniform(*config.goal_y_range, size=n)
        return to_world(np.column_stack([x, y]), config.base)
    obstacles = obstacles_to_vine(config.obstacles, config.base)
    goals = [draw_goal(rng, config, obstacles, reachable_only=True) for _ in range(n)]
    return to_world(np.array(goals, dtype=float).reshape(-1, 2), config.base)


class GoalSampler:
    """Draws each episode's goal for :class:`~vine_mujoco.envs.VineNavEnv`.

    Sources, in order (the first that fires wins; see
    :class:`~vine_mujoco.config.task.GoalCurriculum`): a replayed failed goal, a hard goal,
    a near-base goal, the task's own goal (uniform, or reachable only, from the env's
    ``np_random``). A source with probability 0 draws nothing from its generator. Goals
    and obstacles are in the vine's frame (the hard goal pool, given in the world, is
    mapped into it).

    Args:
        config: The task; its ``curriculum`` configures the sources.
    """

    def __init__(self, config: NavConfig) -> None:
        self.config = config
        self.curriculum = config.curriculum
        self.failed: list[tuple[float, float]] = []
        """Goals of episodes that ended without success, oldest first."""
        pool = np.asarray(self.curriculum.hard_goal_pool, dtype=float).reshape(-1, 2)
        self._pool = to_vine(pool, config.base)
        self._near_rng: np.random.Generator | None = None
        self._failed_rng: np.random.Generator | None = None
        self._hard_rng: np.random.Generator | None = None
        if self.curriculum.seed is not None:
            self.seed(self.curriculum.seed)

    @property
    def seeded(self) -> bool:
        """Whether the curriculum's generators exist."""
        return self._near_rng is not None

    def seed(self, seed: int) -> None:
        """Seed the curriculum's generators (near-base ``seed``, failed ``+1``, hard ``+2``)."""
        self._near_rng = np.random.default_rng(seed)
        self._failed_rng = np.random.default_rng(seed + 1)
        self._hard_rng = np.random.default_rng(seed + 2)

    def episode_goal(
        self, np_random: np.random.Generator, obstacles: tuple[SceneObstacle, ...]
    ) -> tuple[float, float]:
        """The goal of a new episode among ``obstacles`` (the env's own draws use ``np_random``)."""
        cur, c = self.curriculum, self.config
        if cur.active and not self.seeded:
            self.seed(int(np_random.integers(2**31)))
        if cur.failed_goal_replay > 0 and self.failed:
            if self._failed_rng.random() < cur.failed_goal_replay:
                return self.failed[int(self._failed_rng.integers(len(self.failed)))]
        if cur.hard_goals > 0 and self._hard_rng.random() < cur.hard_goals:
            x, y = self._pool[self._hard_rng.integers(len(self._pool))]
            return (float(x), float(y))
        if cur.near_base_goals > 0 and self._near_rng.random() < cur.near_base_goals:
            while True:
                goal = (
                    float(self._near_rng.uniform(*NEAR_BASE_X)),
                    float(self._near_rng.uniform(*NEAR_BASE_Y)),
                )
                if not c.reachable_goals_only or goal_reachable(*goal, c, obstacles):
                    return goal
        return draw_goal(np_random, c, obstacles)

    def relocated_goal(
        self, np_random: np.random.Generator, obstacles: tuple[SceneObstacle, ...]
    ) -> tuple[float, float]:
        """A goal relocated mid-episode (``goal_change_prob``): the task's own draw."""
        return draw_goal(np_random, self.config, obstacles)

    def episode_end(self, goal: tuple[float, float], success: bool) -> None:
        """Record how an episode on ``goal`` ended (for failed-goal replay)."""
        if self.curriculum.failed_goal_replay <= 0:
            return
        if success:
            if goal in self.failed:
                self.failed.remove(goal)
        elif goal not in self.failed:
            self.failed.append(goal)
            if len(self.failed) > self.curriculum.failed_goal_capacity:
                self.failed.pop(0)


def clear_goals(obstacles: tuple[SceneObstacle, ...], n: int, seed: int) -> NDArray[np.float64]:
    """``n`` goals uniform over the task's ranges (x, then y), outside every safe zone.

    A candidate inside an obstacle's safe zone (``radius + r_r`` of its axis) is drawn
    again; the same obstacles and seed give the same goals.
    """
    task = NavConfig(obstacles=obstacles)
    rng, out = np.random.default_rng(seed), []
    rr = task.vine.robot_radius
    while len(out) < n:
        x, y = rng.uniform(*task.goal_x_range), rng.uniform(*task.goal_y_range)
        if all(point_axis_distance(x, y, o) > o.radius + rr for o in obstacles):
            out.append((x, y))
    return np.array(out)
