"""``VineNavEnv``: the paper's navigation task (Section 3) as a Gymnasium environment."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from vine_mujoco.config import (
    Obstacle,
    SimConfig,
    VineConfig,
    as_obstacles,
    check_finite,
    check_obstacles_clear_of_base,
    check_positive,
    segments_for_length,
)
from vine_mujoco.physics.sim import VineSim
from vine_mujoco.reference.interaction import InteractionModel
from vine_mujoco.reference.kinematics import planar_inverse, planar_tip

BACKENDS = ("mujoco", "analytic")
WORLD_BOUND = 10.0
"""Goals and obstacle centres must lie within |x|, |y| <= WORLD_BOUND (m)."""


@dataclass(frozen=True)
class NavConfig:
    """Parameters of the navigation task.

    The paper gives s0, kappa0, dt, d_max and the reward; the rates and limits are
    ours (see :class:`VineNavEnv`).
    """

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
    """Reward on reaching the goal."""
    goal: tuple[float, float] | None = None
    """Fixed goal (x, y) in metres, or None to sample one per episode."""
    goal_x_range: tuple[float, float] = (0.0, 4.0)
    """Uniform goal sampling range in x (m)."""
    goal_y_range: tuple[float, float] = (-4.0, 4.0)
    """Uniform goal sampling range in y (m)."""
    goal_change_prob: float = 0.0
    """Probability, each step, that the goal is relocated (the paper trains with 0.1)."""
    reachable_goals_only: bool = False
    """Sample only goals within d_max of the tip of some arc with s in [s0, s_max],
    |kappa| <= kappa_max (looping passes included), and outside every obstacle's safe
    circle (radius r_o + r_r, which no tip enters)."""
    obstacles: tuple[Obstacle, ...] = ()
    """Circular obstacles; the paper's is ``PAPER_OBSTACLE``."""
    backend: str = "mujoco"
    """``"mujoco"`` (VineSim) or ``"analytic"`` (closed form; the interaction optimiser
    while the vine touches an obstacle)."""
    vine: VineConfig = field(default_factory=VineConfig)
    """Physical parameters; ``vine.max_length`` is set to ``s_max``."""

    def __post_init__(self) -> None:
        for name in ("s_max", "kappa_max", "growth_rate", "curvature_rate", "dt", "d_max"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        s0 = check_positive("s0", self.s0)
        if s0 > self.s_max:
            raise ValueError(f"s0 must be <= s_max = {self.s_max} m, got {s0}")
        object.__setattr__(self, "s0", s0)
        k0 = check_finite("kappa0", self.kappa0)
        if abs(k0) > self.kappa_max:
            raise ValueError(f"kappa0 must be in [-{self.kappa_max}, {self.kappa_max}], got {k0}")
        object.__setattr__(self, "kappa0", k0)
        object.__setattr__(
            self, "success_reward", check_finite("success_reward", self.success_reward)
        )
        p = check_finite("goal_change_prob", self.goal_change_prob)
        if not 0.0 <= p <= 1.0:
            raise ValueError(f"goal_change_prob must be in [0, 1], got {p}")
        object.__setattr__(self, "goal_change_prob", p)
        for name in ("goal_x_range", "goal_y_range"):
            lo, hi = (check_finite(name, v) for v in getattr(self, name))
            if not -WORLD_BOUND <= lo <= hi <= WORLD_BOUND:
                raise ValueError(
                    f"{name} must be (lo, hi) with -{WORLD_BOUND} <= lo <= hi <= {WORLD_BOUND}"
                )
            object.__setattr__(self, name, (lo, hi))
        if self.goal is not None:
            object.__setattr__(self, "goal", check_goal(self.goal))
        obstacles = check_obstacles(self.obstacles, self.vine.robot_radius)
        object.__setattr__(self, "obstacles", obstacles)
        if self.backend not in BACKENDS:
            raise ValueError(f"backend must be one of {BACKENDS}, got {self.backend!r}")
        object.__setattr__(self, "vine", replace(self.vine, max_length=self.s_max))


def check_goal(goal: Any) -> tuple[float, float]:
    """Validate a goal ``(x, y)`` (finite, within the world bounds)."""
    try:
        x, y = goal
    except (TypeError, ValueError):
        raise ValueError(f"goal must be (x, y), got {goal!r}") from None
    x, y = check_finite("goal x", x), check_finite("goal y", y)
    if max(abs(x), abs(y)) > WORLD_BOUND:
        raise ValueError(f"goal must lie within |x|, |y| <= {WORLD_BOUND} m, got ({x}, {y})")
    return (x, y)


def check_obstacles(obstacles: Any, robot_radius: float) -> tuple[Obstacle, ...]:
    """Validate obstacles (finite, positive radii, within bounds, clear of the base)."""
    obs = as_obstacles(obstacles)
    for k, o in enumerate(obs):
        if max(abs(o.x), abs(o.y)) > WORLD_BOUND:
            raise ValueError(f"obstacles[{k}] centre must lie within |x|, |y| <= {WORLD_BOUND} m")
    check_obstacles_clear_of_base(obs, robot_radius)
    return obs


def reward_terms(d: float, config: NavConfig) -> tuple[float, float]:
    """The paper's reward at tip-goal distance ``d``: ``(r_goal, r_distance)``.

    ``r_goal = success_reward`` when ``d < d_max`` (the episode ends), else
    ``r_distance = 1 - ln(1 + d) / ln(1 + d_max)``; the reward is their sum.
    """
    if d < config.d_max:
        return config.success_reward, 0.0
    return 0.0, 1.0 - math.log1p(d) / math.log1p(config.d_max)


# Unit offsets probed around a goal by goal_reachable: the goal and rings
# of 0.5 and 0.95 (times d_max) in 16 directions.
_PROBE_OFFSETS = [(0.0, 0.0)] + [
    (r * math.cos(a), r * math.sin(a))
    for r in (0.5, 0.95)
    for a in np.linspace(0.0, 2.0 * math.pi, 16, endpoint=False)
]


def _arc_reaches(x: float, y: float, c: NavConfig) -> bool:
    """Whether the tip of an arc with s in [s0, s_max], |kappa| <= kappa_max is at (x, y).

    The circle through the base tangent to +x and through (x, y) fixes kappa (Eq. 1-2,
    inverted by :func:`planar_inverse`); its first pass has length s, and each further
    loop adds ``2 pi / |kappa|``.
    """
    try:
        s, k = planar_inverse(x, y)
    except ValueError:
        return False
    if abs(k) > c.kappa_max:
        return False
    if s >= c.s0 or k == 0.0:
        return c.s0 <= s <= c.s_max
    loop = 2.0 * math.pi / abs(k)
    s += math.ceil((c.s0 - s) / loop) * loop  # the first pass at least s0 long
    return s <= c.s_max


def goal_reachable(
    x: float, y: float, config: NavConfig, obstacles: tuple[Obstacle, ...] | None = None
) -> bool:
    """Whether an arc's tip gets within ``d_max`` of (x, y), outside every obstacle's safe circle.

    Arcs have s in [s0, s_max] and |kappa| <= kappa_max, looping passes included
    (goals near the base are reached by going once around a circle); "within d_max" is
    checked at the goal and on rings of 0.5 and 0.95 d_max around it. This is what
    ``reachable_goals_only`` samples; on the evaluation goal sets it agrees with the
    planner's "reachable" (tested).

    Args:
        x: Goal x (m).
        y: Goal y (m).
        config: The task (s0, s_max, kappa_max, d_max, robot radius).
        obstacles: Obstacles to keep clear of; default ``config.obstacles``.
    """
    obstacles = config.obstacles if obstacles is None else obstacles
    reach = config.vine.robot_radius  # no tip enters an obstacle's safe circle r_o + r_r
    if not all(math.hypot(x - o.x, y - o.y) > o.radius + reach for o in obstacles):
        return False
    d = config.d_max
    return any(_arc_reaches(x + d * u, y + d * v, config) for u, v in _PROBE_OFFSETS)


class _AnalyticBackend:
    """Closed-form constant-curvature vine; the interaction optimiser in contact."""

    def __init__(self, cfg: NavConfig, obstacles: tuple[Obstacle, ...]) -> None:
        self.cfg, self.obstacles = cfg, obstacles
        self.kappas: NDArray | None = None  # last constrained solution, None when free
        self.substeps = 0  # no physics substeps: closed form or one optimisation

    def reset(self, s: float, kappa: float) -> None:
        self.s, self.kappa, self.kappas = s, kappa, None
        self._solve()

    def step(self, ds: float, dkappa: float) -> None:
        self.s += ds
        self.kappa += dkappa
        self._solve()

    def _solve(self) -> None:
        self.contacts: list[dict] = []
        if not self.obstacles:
            self.tip = planar_tip(self.s, self.kappa)
            return
        n = segments_for_length(self.s, self.cfg.vine.segment_length)
        model = InteractionModel(self.s, n, self.obstacles, self.cfg.vine, constraint="ends")
        x0 = None
        if self.kappas is not None:  # warm start: previous shape resampled along the body
            old = np.linspace(0.0, 1.0, self.kappas.size)
            x0 = np.interp(np.linspace(0.0, 1.0, n), old, self.kappas)
        res = model.solve(self.kappa, x0=x0)
        self.kappas = None if not res.contacts and res.iterations == 0 else res.kappas
        self.tip = res.tip
        self.contacts = res.contacts

    def contact_list(self) -> list[dict]:
        return list(self.contacts)

    def snapshot(self) -> tuple:
        kappas = None if self.kappas is None else self.kappas.copy()
        return (self.s, self.kappa, kappas, self.tip.copy(), list(self.contacts))

    def restore(self, snap: tuple) -> None:
        self.s, self.kappa, kappas, tip, contacts = snap
        self.kappas = None if kappas is None else kappas.copy()
        self.tip, self.contacts = tip.copy(), list(contacts)


class _MujocoBackend:
    """The MuJoCo vine (:class:`VineSim`)."""

    def __init__(self, cfg: NavConfig, obstacles: tuple[Obstacle, ...]) -> None:
        self.sim = VineSim(cfg.vine, obstacles, length=cfg.s0, kappa=cfg.kappa0, sim=SimConfig())
        self.substeps = 0  # MuJoCo substeps of the last settle

    def reset(self, s: float, kappa: float) -> None:
        self.sim.reset(s, kappa)
        self.tip = self.sim.tip()

    def step(self, ds: float, dkappa: float) -> None:
        self.substeps = self.sim.step(ds=ds, dkappa=dkappa).substeps
        self.tip = self.sim.tip()

    def contact_list(self) -> list[dict]:
        return self.sim.contacts()

    def snapshot(self) -> tuple:
        return (self.sim.get_state(), self.tip.copy())

    def restore(self, snap: tuple) -> None:
        self.sim.set_state(snap[0])
        self.tip = snap[1].copy()


class VineNavEnv(gym.Env):
    """Steer a growing vine robot's tip to a goal (the paper's DQN task).

    The vine grows from the origin along +x in the x-y plane; a positive curvature
    bends toward +y. Each step lasts ``dt = 0.1 s``: the chosen action changes the
    growth and the target curvature, then the vine settles to its quasi-static
    equilibrium (MuJoCo backend) or is recomputed (analytic backend).

    ## Action space: ``Discrete(6)``, the paper's table in its order

    | action | dkappa/dt (1/m/s) | ds/dt (m/s) |
    |---|---|---|
    | 0 | kappa_l = +0.2 (left) | 0 |
    | 1 | kappa_l = +0.2 | s_m = 1.0 |
    | 2 | 0 | 0 |
    | 3 | 0 | s_m = 1.0 |
    | 4 | kappa_r = -0.2 (right) | 0 |
    | 5 | kappa_r = -0.2 | s_m = 1.0 |

    Rates are ``NavConfig.curvature_rate`` and ``NavConfig.growth_rate``. Growth is
    irreversible and stops at ``s_max`` (5 m: no material left); the curvature stays
    within ``+-kappa_max`` (2 1/m: the actuators' limit). These are physical limits
    reported in the observation's rates, not clamps of the configuration.

    ## Observation space: ``Box(9,)`` float32, the paper's state

    | index | quantity | unit | bounds |
    |---|---|---|---|
    | 0 | s, length | m | [0, s_max] |
    | 1 | kappa, target curvature | 1/m | [-kappa_max, kappa_max] |
    | 2 | ds/dt achieved in the last step | m/s | [0, s_m] |
    | 3 | dkappa/dt achieved in the last step | 1/m/s | [-rate, rate] |
    | 4, 5 | x_g, y_g, goal | m | [-10, 10] |
    | 6, 7 | x_o, y_o, centre of the obstacle nearest the tip (note 1) | m | [-10, 10] |
    | 8 | d, tip-goal distance | m | [0, 30] |

    Note 1: (0, 0) when there is no obstacle; no obstacle can sit on the base.

    ## Reward

    ``r = success_reward`` (1000) when ``d < d_max`` (0.1 m), which terminates the
    episode; otherwise ``r = 1 - ln(1 + d) / ln(1 + d_max)``. ``info`` carries
    ``distance``, ``is_success``, ``reward_goal`` and ``reward_distance`` (which sum
    exactly to the reward), ``contacts``, ``tip`` and ``goal_changed``.

    ## Episodes

    Start at ``s0 = 1 m``, ``kappa0 = 0.01 1/m``. The goal is ``goal`` or sampled
    uniformly in x in [0, 4], y in [-4, 4] (``reachable_goals_only`` keeps goals that an
    arc's tip gets within d_max of, clear of obstacles); each step it is relocated with probability
    ``goal_change_prob``. ``reset(options={"goal": (x, y), "obstacles": [(x, y, r)]})``
    sets them for one episode. Registered as ``vine_mujoco/VineNav-v0`` with 100 steps.

    Args:
        render_mode: ``None`` or ``"rgb_array"`` (offscreen ``mujoco.Renderer``; both
            backends draw the same MJCF from its ``top`` camera).
        width: Frame width in pixels (16..1280).
        height: Frame height in pixels (16..960).
        **config: Fields of :class:`NavConfig`.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        render_mode: str | None = None,
        width: int = 640,
        height: int = 480,
        **config: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None")
        # The base scene's offscreen buffer is 1280 x 960.
        for name, value, top in (("width", width, 1280), ("height", height, 960)):
            if isinstance(value, bool) or not isinstance(value, int) or not 16 <= value <= top:
                raise ValueError(f"{name} must be an integer in [16, {top}], got {value!r}")
        self.render_mode = render_mode
        self._size = (width, height)
        self._renderer = None
        self._trail: list[NDArray] = []
        known = {f.name for f in fields(NavConfig)}
        unknown = set(config) - known
        if unknown:
            raise ValueError(
                f"unknown VineNavEnv options {sorted(unknown)}; known: {sorted(known)}"
            )
        self.config = NavConfig(**config)
        c = self.config
        self.action_space = spaces.Discrete(6)
        low = np.array(
            [0, -c.kappa_max, 0, -c.curvature_rate] + [-WORLD_BOUND] * 4 + [0], dtype=np.float32
        )
        high = np.array(
            [c.s_max, c.kappa_max, c.growth_rate, c.curvature_rate] + [WORLD_BOUND] * 4 + [30],
            dtype=np.float32,
        )
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        rate = c.curvature_rate
        self._actions = [
            (rate, 0.0),
            (rate, 1.0),
            (0.0, 0.0),
            (0.0, 1.0),
            (-rate, 0.0),
            (-rate, 1.0),
        ]
        self._obstacles = c.obstacles
        self._backend = self._make_backend(self._obstacles)

    @classmethod
    def from_config(cls, config: NavConfig, **kwargs: Any) -> VineNavEnv:
        """An env for ``config``; ``kwargs`` are the rendering arguments."""
        return cls(**kwargs, **{f.name: getattr(config, f.name) for f in fields(NavConfig)})

    def _make_backend(self, obstacles: tuple[Obstacle, ...]) -> _MujocoBackend | _AnalyticBackend:
        if self.config.backend == "mujoco":
            return _MujocoBackend(self.config, obstacles)
        return _AnalyticBackend(self.config, obstacles)

    # --- Gymnasium API -------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode; ``options`` may set ``goal`` and ``obstacles`` for it."""
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"goal", "obstacles"}
        if unknown:
            raise ValueError(
                f"unknown reset options {sorted(unknown)}; known: ['goal', 'obstacles']"
            )
        c = self.config
        obstacles = c.obstacles
        if "obstacles" in options:
            obstacles = check_obstacles(options["obstacles"], c.vine.robot_radius)
        if obstacles != self._obstacles:
            self._obstacles = obstacles
            self._backend = self._make_backend(obstacles)
            self._close_renderer()
        goal = options.get("goal", c.goal)
        self._goal = np.array(
            check_goal(goal) if goal is not None else self._sample_goal(), dtype=float
        )
        self._s, self._kappa = c.s0, c.kappa0
        self._rates = (0.0, 0.0)
        self._backend.reset(self._s, self._kappa)
        self._trail = [self._backend.tip.copy()]
        d = self._distance()
        return self._observation(d), self._info(d, 0.0, 0.0, False)

    def step(self, action):
        """Apply one of the six actions for ``dt`` and settle."""
        c = self.config
        ds, dk = self._action_deltas(self._check_action(action))
        self._backend.step(ds, dk)
        self._s += ds
        self._kappa += dk
        self._rates = (ds / c.dt, dk / c.dt)
        self._trail.append(self._backend.tip.copy())
        changed = False
        if c.goal_change_prob > 0.0 and self.np_random.random() < c.goal_change_prob:
            self._goal = np.array(self._sample_goal(), dtype=float)
            changed = True
        d = self._distance()
        r_goal, r_dist = reward_terms(d, c)
        obs = self._observation(d)
        return obs, r_goal + r_dist, d < c.d_max, False, self._info(d, r_goal, r_dist, changed)

    def render(self) -> NDArray[np.uint8] | None:
        """An RGB frame from the ``top`` camera: vine, obstacles, goal, tip trail."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        from vine_mujoco.envs.rendering import SceneRenderer

        if self._renderer is None:
            if isinstance(self._backend, _MujocoBackend):
                sim = self._backend.sim
            else:
                sim = VineSim(self.config.vine, self._obstacles, length=self.config.s0)
            self._renderer = SceneRenderer(sim, *self._size)
        if isinstance(self._backend, _AnalyticBackend):
            self._renderer.pose_analytic(self._s, self._kappa, self._backend.kappas)
        return self._renderer.render(self._goal, self._trail)

    def close(self) -> None:
        """Release the renderer."""
        self._close_renderer()

    def peek_distance(self, action: int) -> float:
        """Tip-goal distance after ``action`` from the current state; the state is kept.

        A one-step look-ahead for baselines and planners (goal changes not sampled).
        """
        ds, dk = self._action_deltas(self._check_action(action))
        snap = self._backend.snapshot()
        self._backend.step(ds, dk)
        d = self._distance()
        self._backend.restore(snap)
        return d

    @property
    def length(self) -> float:
        """Current length s (m)."""
        return self._s

    @property
    def target_curvature(self) -> float:
        """Current target curvature kappa (1/m)."""
        return self._kappa

    @property
    def goal(self) -> NDArray[np.float64]:
        """The current goal (x, y) in metres (a copy)."""
        return self._goal.copy()

    def save_state(self) -> tuple:
        """A snapshot of the vine (shape, s, kappa, rates) for :meth:`load_state`.

        The goal, the tip trail and the random generator are not part of it: planners
        branch from a state without disturbing the episode's goal sequence.
        """
        return (self._backend.snapshot(), self._s, self._kappa, self._rates)

    def load_state(self, state: tuple) -> None:
        """Return the vine to a snapshot taken by :meth:`save_state` of this env."""
        snap, self._s, self._kappa, self._rates = state
        self._backend.restore(snap)

    # --- helpers -------------------------------------------------------------------------
    def _close_renderer(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def _action_deltas(self, a: int) -> tuple[float, float]:
        """(ds, dkappa) of action ``a`` over one step, within the physical limits."""
        c = self.config
        dk_rate, grow = self._actions[a]
        ds = min(grow * c.growth_rate * c.dt, c.s_max - self._s)
        new_kappa = min(max(self._kappa + dk_rate * c.dt, -c.kappa_max), c.kappa_max)
        return ds, new_kappa - self._kappa

    def _check_action(self, action: Any) -> int:
        if type(action) is int or type(action) is np.int64:  # the common case, checked fast
            if 0 <= action <= 5:
                return int(action)
            raise ValueError(f"action must be an integer in 0..5, got {action}")
        arr = np.asarray(action)
        if arr.shape not in ((), (1,)) or not np.issubdtype(arr.dtype, np.integer):
            raise ValueError(f"action must be an integer in 0..5, got {action!r}")
        a = int(arr.reshape(()))
        if not 0 <= a <= 5:
            raise ValueError(f"action must be an integer in 0..5, got {a}")
        return a

    def _sample_goal(self) -> tuple[float, float]:
        c = self.config
        for _ in range(10_000):
            x = float(self.np_random.uniform(*c.goal_x_range))
            y = float(self.np_random.uniform(*c.goal_y_range))
            if not c.reachable_goals_only or self._goal_reachable(x, y):
                return (x, y)
        raise ValueError("reachable_goals_only: no reachable goal found in the sampling ranges")

    def _goal_reachable(self, x: float, y: float) -> bool:
        return goal_reachable(x, y, self.config, self._obstacles)

    def _distance(self) -> float:
        tip, goal = self._backend.tip, self._goal
        return math.hypot(tip[0] - goal[0], tip[1] - goal[1])

    def _nearest_obstacle(self) -> tuple[float, float]:
        if not self._obstacles:
            return (0.0, 0.0)
        if len(self._obstacles) == 1:
            return (self._obstacles[0].x, self._obstacles[0].y)
        tip = self._backend.tip
        o = min(self._obstacles, key=lambda o: math.hypot(tip[0] - o.x, tip[1] - o.y) - o.radius)
        return (o.x, o.y)

    def _observation(self, d: float) -> NDArray[np.float32]:
        xo, yo = self._nearest_obstacle()
        (ds, dk), (xg, yg) = self._rates, self._goal.tolist()
        return np.array((self._s, self._kappa, ds, dk, xg, yg, xo, yo, d), dtype=np.float32)

    def _info(self, d: float, r_goal: float, r_dist: float, changed: bool) -> dict:
        return {
            "distance": d,
            "is_success": bool(d < self.config.d_max),
            "reward_goal": r_goal,
            "reward_distance": r_dist,
            "contacts": self._backend.contact_list(),
            "tip": self._backend.tip.copy(),
            "goal": self._goal.copy(),
            "goal_changed": changed,
            "substeps": self._backend.substeps,
        }
