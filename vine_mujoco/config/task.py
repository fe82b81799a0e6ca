"""The navigation task of the paper (Section 3): :class:`NavConfig` and its goal curriculum.

The paper gives s0, kappa0, dt, d_max and the reward; the rates, the limits, the reward
weights and the curriculum are ours (see :class:`vine_mujoco.envs.VineNavEnv`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Literal

from vine_mujoco.config.checks import (
    check_finite,
    check_int_at_least,
    check_int_in,
    check_positive,
    check_probability,
)
from vine_mujoco.config.obstacles import (
    PAPER_OBSTACLE,
    WORLD_BOUND,
    BasePose,
    Obstacle,
    SceneObstacle,
    as_base,
    check_obstacles,
    point_axis_distance,
)
from vine_mujoco.config.physical import (
    SimConfig,
    VineConfig,
    check_backend,
    check_self_contact,
    check_steered_tension,
)
from vine_mujoco.config.scene import RandomScene

DISTANCE_REWARDS = ("paper", "potential")
"""The distance term of the reward: the paper's log-distance or potential-based shaping."""
OBSERVATIONS = ("paper", "goal", "scene", "surfaces", "obstacles")
"""The env's observations: the paper's 9-D vector, a goal-conditioned mapping (HER), the
paper's vector with range readings of the scene around the tip, the paper's vector
with the obstacle surfaces nearest the tip, or the paper's vector with the tip's pose,
the goal in the tip's frame and the nearest obstacles listed in the tip's frame."""
ACTION_SPACES = ("discrete", "continuous")
"""The env's action spaces: the paper's six actions, or a box of the two rates."""
POLICIES = ("planner", "greedy", "random")
"""The built-in policies: the optimal planner, the one-step greedy rule, uniform random."""


def check_goal(goal: Any, name: str = "goal") -> tuple[float, float]:
    """Validate a goal ``(x, y)`` (finite, within the world bounds)."""
    try:
        x, y = goal
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be (x, y), got {goal!r}") from None
    x, y = check_finite(f"{name} x", x), check_finite(f"{name} y", y)
    if max(abs(x), abs(y)) > WORLD_BOUND:
        raise ValueError(f"{name} must lie within |x|, |y| <= {WORLD_BOUND} m, got ({x}, {y})")
    return (x, y)


def check_goal_clear(
    goal: tuple[float, float], obstacles: tuple[SceneObstacle, ...], robot_radius: float
) -> tuple[float, float]:
    """Raise if ``goal`` lies inside an obstacle's safe zone (no tip can get there)."""
    for k, o in enumerate(obstacles):
        reach = o.radius + robot_radius
        if point_axis_distance(goal[0], goal[1], o) <= reach:
            if isinstance(o, Obstacle):
                where = f"r_o + r_r = {reach:g} m around ({o.x:g}, {o.y:g})"
            else:
                where = f"half_thickness + r_r = {reach:g} m of the wall's centre line"
            raise ValueError(
                f"goal {goal} lies inside obstacles[{k}]'s safe zone (within {where}), "
                "where no tip can be; move the goal out of it"
            )
    return goal


def _check_range(name: str, value: Any) -> tuple[float, float]:
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be (lo, hi), got {value!r}") from None
    lo, hi = check_finite(name, lo), check_finite(name, hi)
    if not -WORLD_BOUND <= lo <= hi <= WORLD_BOUND:
        raise ValueError(
            f"{name} must be (lo, hi) with -{WORLD_BOUND} <= lo <= hi <= {WORLD_BOUND}, "
            f"got {value!r}"
        )
    return (lo, hi)


@dataclass(frozen=True)
class GoalCurriculum:
    """Where training episodes' goals come from besides the task's own sampling.

    Each episode's goal is drawn in this order, the first that applies wins: a goal the
    agent failed on (``failed_goal_replay``), a hard goal (``hard_goals``), a goal near
    the base (``near_base_goals``), else the task's own (uniform, or reachable only).
    Each source has its own random generator, seeded from ``seed`` (the first seeded
    ``reset`` when None). Evaluation uses none of them.
    """

    near_base_goals: float = 0.0
    """Probability per episode of a goal uniform in x in [0, 1], y in [-1, 1] of the
    vine's frame (relative to the task's ``base``; such goals
    need long loops and are rare under uniform sampling); reachable only when the task
    samples reachable goals."""
    failed_goal_replay: float = 0.0
    """Probability per episode of replaying a goal whose episode ended without success,
    until an episode on it succeeds."""
    failed_goal_capacity: int = 500
    """Most failed goals kept (oldest dropped)."""
    hard_goals: float = 0.0
    """Probability per episode of a goal from ``hard_goal_pool``."""
    hard_goal_pool: tuple[tuple[float, float], ...] = ()
    """Goals the optimal planner needs many steps for, in the world frame (built by
    training from the preset's ``curriculum.hard_goal_steps``)."""
    seed: int | None = None
    """Seed of the curriculum's own draws (near-base: ``seed``, failed goals: ``seed + 1``,
    hard goals: ``seed + 2``); None: the env's first seeded reset."""

    def __post_init__(self) -> None:
        for name in ("near_base_goals", "failed_goal_replay", "hard_goals"):
            object.__setattr__(self, name, check_probability(name, getattr(self, name)))
        object.__setattr__(
            self,
            "failed_goal_capacity",
            check_int_at_least("failed_goal_capacity", self.failed_goal_capacity, 1),
        )
        pool = tuple(check_goal(g, "hard_goal_pool entry") for g in self.hard_goal_pool)
        object.__setattr__(self, "hard_goal_pool", pool)
        if self.hard_goals > 0.0 and not pool:
            raise ValueError("hard_goals > 0 needs a non-empty hard_goal_pool")
        if self.seed is not None:
            object.__setattr__(self, "seed", check_int_at_least("seed", self.seed, 0))

    @property
    def active(self) -> bool:
        """Whether any source besides the task's own sampling is on."""
        return self.near_base_goals > 0 or self.failed_goal_replay > 0 or self.hard_goals > 0


@dataclass(frozen=True)
class NavConfig:
    """Parameters of the navigation task (the env's keyword arguments)."""

    s0: float = 1.0
    """Initial length (m)."""
    kappa0: float = 0.01
    """Initial curvature (1/m)."""
    s_max: float = 5.0
    """Longest length (m): the vine's material runs out there."""
    kappa_max: float = 2.0
    """Largest |curvature| the actuators reach (1/m)."""
    growth_rate: float = 1.0
    """s_m: growth speed of the growing actions (m/s)."""
    curvature_rate: float = 0.2
    """kappa_l = +rate (bend left, toward +y) and kappa_r = -rate (1/m/s)."""
    dt: float = 0.1
    """Control step (s)."""
    d_max: float = 0.1
    """Success radius (m)."""
    success_reward: float = 1000.0
    """Reward on reaching the goal (the paper's)."""
    success_terminates: bool = True
    """End the episode when the tip comes within d_max (the paper's); False goes on to
    the step limit, paying the success term on every step within d_max (the
    goal-conditioned setting hindsight relabelling assumes). Evaluation always ends."""
    goal_weight: float = 1.0
    """Weight of the success term in the reward (``info["reward_goal"]``), > 0."""
    distance_weight: float = 1.0
    """Weight of the distance term in the reward (``info["reward_distance"]``), > 0."""
    distance_reward: Literal["paper", "potential"] = "paper"
    """``"paper"``: ``1 - ln(1 + d) / ln(1 + d_max)`` per step; ``"potential"``:
    potential-based shaping ``d - potential_discount * d'`` (``d' = 0`` at the goal)."""
    potential_discount: float = 0.99
    """The discount of the potential-based shaping, in (0, 1] (use the agent's gamma)."""
    action_space: Literal["discrete", "continuous"] = "discrete"
    """``"discrete"``: the paper's six actions (``Discrete(6)``); ``"continuous"``: the two
    rates as a ``Box(-1, 1, (2,))`` (curvature rate ``a[0] * curvature_rate``, growth
    rate ``(a[1] + 1) / 2 * growth_rate``)."""
    observation: Literal["paper", "goal", "scene", "surfaces", "obstacles"] = "paper"
    """``"paper"``: the paper's 9-D vector; ``"goal"``: Gymnasium's goal-conditioned
    mapping (``observation``, ``achieved_goal`` = the tip, ``desired_goal``) with a
    vectorised ``compute_reward``, for SB3's ``HerReplayBuffer``; ``"scene"``: the
    paper's vector followed by ``rays`` range readings from the tip (any number of
    circles and walls; :func:`vine_mujoco.core.zones.ray_ranges`); ``"surfaces"``: the
    paper's vector followed by the ``surfaces`` obstacle surfaces nearest the tip, three
    numbers each (:func:`vine_mujoco.core.zones.nearest_surfaces`); ``"obstacles"``:
    the paper's vector, the goal in the tip's frame, the tip's heading and position, then
    the ``surfaces`` safe zones nearest the tip in the tip's frame, seven numbers each
    (:func:`vine_mujoco.core.zones.nearest_zones`)."""
    rays: int = 16
    """Rays of ``observation="scene"``, evenly spread round the tip (4..64; set with
    another observation it is refused)."""
    ray_range: float = 2.0
    """Longest range reading of ``observation="scene"`` (m, > 0): a ray that meets
    nothing reads this; with ``observation="surfaces"`` the farthest surface seen."""
    surfaces: int = 4
    """Obstacle surfaces of ``observation="surfaces"``, or obstacles listed by
    ``observation="obstacles"``, nearest the tip first (1..16)."""
    goal: tuple[float, float] | None = None
    """Fixed goal (x, y) in metres, in the world frame, or None to sample one per episode."""
    goal_x_range: tuple[float, float] = (0.0, 4.0)
    """Uniform goal sampling range in x (m), in the vine's frame (relative to ``base``)."""
    goal_y_range: tuple[float, float] = (-4.0, 4.0)
    """Uniform goal sampling range in y (m), in the vine's frame (relative to ``base``)."""
    goal_change_prob: float = 0.0
    """Probability, each step, that the goal is relocated (the paper trains with 0.1)."""
    reachable_goals_only: bool = False
    """Sample only goals within d_max of the tip of some arc with s in [s0, s_max],
    |kappa| <= kappa_max (looping passes included), and outside every obstacle's safe
    circle (radius r_o + r_r, which no tip enters)."""
    curriculum: GoalCurriculum = field(default_factory=GoalCurriculum)
    """Training goal sources besides the task's own sampling (off by default)."""
    obstacles: tuple[SceneObstacle, ...] = ()
    """Obstacles, in the world frame: circles (:class:`Obstacle`, the paper's is
    ``PAPER_OBSTACLE``) and walls (:class:`~vine_mujoco.config.obstacles.Wall`), in any of
    :func:`~vine_mujoco.config.obstacles.as_obstacles`'s forms."""
    random_scene: RandomScene | None = None
    """Draw the obstacles at random every ``random_scene.every`` episodes (from the env's
    seeded generator, in the vine's frame; ``obstacles`` must then be empty). A fixed
    ``goal`` is kept clear of every drawn obstacle; None: the obstacles are ``obstacles``."""
    base: BasePose = BasePose()
    """Where the vine's base stands in the world and where its body heads: a
    :class:`~vine_mujoco.config.obstacles.BasePose` or ``(x, y, heading)`` (m, m, rad);
    default the origin, heading +x, under which the world is the vine's frame."""
    backend: Literal["mujoco", "analytic", "reference"] = "mujoco"
    """``"mujoco"`` (VineSim) or ``"analytic"`` (closed form; the interaction optimiser
    while the vine touches an obstacle); ``"reference"`` is read as ``"analytic"``."""
    vine: VineConfig = field(default_factory=VineConfig)
    """Physical parameters; ``vine.max_length`` is set to ``s_max``."""
    sim: SimConfig = field(default_factory=SimConfig)
    """Numerical settings of the MuJoCo backend's quasi-static solver."""
    self_contact: bool = False
    """The vine's own laid body is an obstacle for the rest of it (both backends; see
    :mod:`vine_mujoco.core.growth`). Off, as in the paper's model: the vine then passes
    through itself (a loop at kappa = 2 1/m closes at s = pi m)."""

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "self_contact", check_self_contact(self.self_contact, "ends", self.vine)
        )
        for name in ("s_max", "kappa_max", "growth_rate", "curvature_rate", "dt", "d_max"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        for name in ("goal_weight", "distance_weight"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        check_steered_tension(self.vine, "the env")
        s0 = check_positive("s0", self.s0)
        if s0 > self.s_max:
            raise ValueError(f"s0 must be <= s_max = {self.s_max} m, got {s0}")
        object.__setattr__(self, "s0", s0)
        k0 = check_finite("kappa0", self.kappa0)
        if abs(k0) > self.kappa_max:
            raise ValueError(f"kappa0 must be in [-{self.kappa_max}, {self.kappa_max}], got {k0}")
        object.__setattr__(self, "kappa0", k0)
        object.__setattr__(
            self, "success_reward", check_positive("success_reward", self.success_reward)
        )
        if self.distance_reward not in DISTANCE_REWARDS:
            raise ValueError(
                f"distance_reward must be one of {DISTANCE_REWARDS}, got {self.distance_reward!r}"
            )
        g = check_finite("potential_discount", self.potential_discount)
        if not 0.0 < g <= 1.0:
            raise ValueError(f"potential_discount must be in (0, 1], got {g}")
        object.__setattr__(self, "potential_discount", g)
        p = check_probability("goal_change_prob", self.goal_change_prob)
        object.__setattr__(self, "goal_change_prob", p)
        if self.action_space not in ACTION_SPACES:
            raise ValueError(
                f"action_space must be one of {ACTION_SPACES}, got {self.action_space!r}"
            )
        if self.observation not in OBSERVATIONS:
            raise ValueError(f"observation must be one of {OBSERVATIONS}, got {self.observation!r}")
        object.__setattr__(self, "rays", check_int_in("rays", self.rays, 4, 64))
        object.__setattr__(self, "ray_range", check_positive("ray_range", self.ray_range))
        object.__setattr__(self, "surfaces", check_int_in("surfaces", self.surfaces, 1, 16))
        # a scene observation's parameter set for another observation does nothing: refused
        for name, uses in (
            ("rays", ("scene",)),
            ("surfaces", ("surfaces", "obstacles")),
            ("ray_range", ("scene", "surfaces")),
        ):
            if getattr(self, name) != getattr(NavConfig, name) and self.observation not in uses:
                raise ValueError(
                    f"{name} is a parameter of observation {' or '.join(map(repr, uses))}, "
                    f"not of observation {self.observation!r} (got {name}={getattr(self, name)!r})"
                )
        if self.observation == "goal" and self.distance_reward != "paper":
            raise ValueError(
                "observation 'goal' needs distance_reward 'paper' (a relabelled goal's "
                "reward must follow from the tip and the goal alone)"
            )
        if not isinstance(self.success_terminates, bool):
            raise ValueError(
                f"success_terminates must be true or false, got {self.success_terminates!r}"
            )
        if not isinstance(self.reachable_goals_only, bool):
            raise ValueError(
                f"reachable_goals_only must be true or false, got {self.reachable_goals_only!r}"
            )
        for name in ("goal_x_range", "goal_y_range"):
            object.__setattr__(self, name, _check_range(name, getattr(self, name)))
        if not isinstance(self.curriculum, GoalCurriculum):
            raise ValueError(f"curriculum must be a GoalCurriculum, got {self.curriculum!r}")
        if not isinstance(self.vine, VineConfig):
            raise ValueError(f"vine must be a VineConfig, got {self.vine!r}")
        if not isinstance(self.sim, SimConfig):
            raise ValueError(f"sim must be a SimConfig, got {self.sim!r}")
        base = as_base(self.base)
        object.__setattr__(self, "base", base)
        obstacles = check_obstacles(self.obstacles, self.vine.robot_radius, base)
        object.__setattr__(self, "obstacles", obstacles)
        if self.random_scene is not None:
            if not isinstance(self.random_scene, RandomScene):
                raise ValueError(f"random_scene must be a RandomScene, got {self.random_scene!r}")
            if obstacles:
                raise ValueError(
                    "random_scene: give random_scene or obstacles (or a scene), not both"
                )
            cur = self.curriculum
            if cur.hard_goals > 0 or cur.failed_goal_replay > 0:
                raise ValueError(
                    "random_scene: the curriculum's hard_goals and failed_goal_replay hold "
                    "goals of one scene; set them to 0"
                )
        if self.goal is not None:
            goal = check_goal_clear(check_goal(self.goal), obstacles, self.vine.robot_radius)
            object.__setattr__(self, "goal", goal)
        object.__setattr__(self, "backend", check_backend(self.backend))
        object.__setattr__(self, "vine", replace(self.vine, max_length=self.s_max))
        if self.kappa_max > self.vine.max_curvature:
            raise ValueError(
                f"kappa_max must be <= {self.vine.max_curvature:.4g} 1/m (a segment of "
                f"{self.vine.segment_length:g} m turns by at most pi), got {self.kappa_max}"
            )


@dataclass(frozen=True)
class Scenario:
    """One of the paper's experiments: its goal and obstacles."""

    goal: tuple[float, float] | None
    """The fixed goal (x, y) in metres, or None: sampled per episode."""
    obstacles: tuple[SceneObstacle, ...]
    """The circular obstacles."""


SCENARIOS: dict[str, Scenario] = {
    "fixed-goal": Scenario((1.0, 3.0), ()),
    "varying-goal": Scenario(None, ()),
    "obstacle": Scenario(None, (PAPER_OBSTACLE,)),
}
"""The paper's three experiments (Section 4.1-4.3)."""


def scenario(name: str) -> Scenario:
    """The scenario ``name``, or a ``ValueError`` naming the known ones."""
    if name not in SCENARIOS:
        raise ValueError(f"scenario must be one of {sorted(SCENARIOS)}, got {name!r}")
    return SCENARIOS[name]
