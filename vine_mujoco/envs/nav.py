"""``VineNavEnv``: the paper's navigation task (Section 3) as a Gymnasium environment."""

from __future__ import annotations

import math
from dataclasses import fields
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numba import njit
from numpy.typing import NDArray

from vine_mujoco.config.physical import SceneObstacle
from vine_mujoco.config.scene import as_scene
from vine_mujoco.config.task import (
    WORLD_BOUND,
    NavConfig,
    check_goal,
    check_obstacles,
)
from vine_mujoco.core.compiled import EntryPoints
from vine_mujoco.core.geometry import nearest_foot
from vine_mujoco.core.scenes import sample_scene
from vine_mujoco.core.zones import nearest_surfaces, ray_ranges, safe_zones
from vine_mujoco.envs.goals import GoalSampler
from vine_mujoco.physics.sim import VineSim
from vine_mujoco.reference.arcs import free_arc_points
from vine_mujoco.reference.vine import AnalyticVine

GOAL_FREE = np.array([0, 1, 2, 3, 6, 7])
"""Entries of the paper's observation that do not depend on the goal (``observation="goal"``:
s, kappa, ds/dt, dkappa/dt, x_o, y_o)."""


def reward_terms(d: float, config: NavConfig) -> tuple[float, float]:
    """The paper's reward at tip-goal distance ``d``: ``(r_goal, r_distance)``, unweighted.

    ``r_goal = success_reward`` when ``d < d_max`` (the episode ends), else
    ``r_distance = 1 - ln(1 + d) / ln(1 + d_max)``; the paper's reward is their sum.
    """
    if d < config.d_max:
        return config.success_reward, 0.0
    return 0.0, 1.0 - math.log1p(d) / math.log1p(config.d_max)


def observation_kind(space: spaces.Space) -> str:
    """Which ``NavConfig.observation`` the env's observation space ``space`` is.

    A mapping is ``"goal"``; a vector of the paper's 9 ``"paper"``; longer, ``"surfaces"``
    when the entries after the 9 are triples whose second (a bearing's cosine) has the
    lower bound -1, else ``"scene"`` (range readings, bounded below by 0).
    """
    if isinstance(space, spaces.Dict):
        return "goal"
    if space.shape[0] <= 9:
        return "paper"
    return "surfaces" if space.shape[0] > 10 and space.low[10] < 0.0 else "scene"


@njit(cache=True)
def _paper_observation(
    s: float,
    kappa: float,
    ds_rate: float,
    dk_rate: float,
    xg: float,
    yg: float,
    x: float,
    y: float,
    axes: NDArray,
    reach: NDArray,
    d: float,
) -> NDArray[np.float32]:
    """The paper's observation (float32): the obstacle is the zone nearest the tip ``(x, y)``.

    Its centre, a wall's nearest centre-line point (:func:`nearest_foot`); (0, 0)
    without obstacles. One compiled call for what the env would do in several.
    """
    xo = yo = 0.0
    if reach.size:
        xo, yo = nearest_foot(x, y, axes, reach)
    obs = np.empty(9, np.float32)
    obs[0], obs[1], obs[2], obs[3], obs[4] = s, kappa, ds_rate, dk_rate, xg
    obs[5], obs[6], obs[7], obs[8] = yg, xo, yo, d
    return obs


_PAPER_OBSERVATION = EntryPoints(_paper_observation)
"""Its entry point: floats and the safe zones (the same types on every call)."""


class _AnalyticBackend:
    """The paper's models (:class:`AnalyticVine`): closed form, the optimiser in contact.

    ``tip``, on both backends: the tip after the last reset, step or restore, a new
    array each time and never written to (the env keeps them as its trail).
    """

    def __init__(self, cfg: NavConfig, obstacles: tuple[SceneObstacle, ...]) -> None:
        self.vine = AnalyticVine(
            cfg.vine, obstacles, length=cfg.s0, kappa=cfg.kappa0, self_contact=cfg.self_contact
        )
        self.substeps = 0  # no physics substeps: closed form or optimisations
        self.settled = True  # whether the last step's solves converged
        self.blocked = False  # whether the last step's growth was cut short

    @property
    def kappas(self) -> NDArray | None:
        return self.vine.kappas

    def reset(self, s: float, kappa: float) -> None:
        self.settled = self.vine.reset(s, kappa).converged
        self.blocked = False
        self.tip = self.vine.tip()

    def step(self, ds: float, dkappa: float) -> float:
        info = self.vine.step(ds, dkappa)
        self.settled, self.blocked = info.converged, info.blocked
        self.tip = self.vine.tip()
        return info.grown

    def backbone(self) -> NDArray:
        return self.vine.points()

    def heading(self) -> float:
        return self.vine.push_heading()

    def contact_list(self) -> list[dict]:
        return list(self.vine.contacts)

    def snapshot(self) -> tuple:
        return (self.vine.get_state(), self.tip.copy())

    def restore(self, snap: tuple) -> None:
        self.vine.set_state(snap[0])
        self.tip = snap[1].copy()


class _MujocoBackend:
    """The MuJoCo vine (:class:`VineSim`); ``tip`` as in :class:`_AnalyticBackend`."""

    def __init__(self, cfg: NavConfig, obstacles: tuple[SceneObstacle, ...]) -> None:
        self.sim = VineSim(
            cfg.vine,
            obstacles,
            length=cfg.s0,
            kappa=cfg.kappa0,
            sim=cfg.sim,
            self_contact=cfg.self_contact,
        )
        self.substeps = 0  # MuJoCo substeps of the last step's settles
        self.settled = True  # whether they converged within SimConfig.max_substeps
        self.blocked = False  # whether the last step's growth was cut short

    def reset(self, s: float, kappa: float) -> None:
        self.settled = self.sim.reset(s, kappa).converged
        self.blocked = False
        self.tip = self.sim.tip()

    def step(self, ds: float, dkappa: float) -> float:
        info = self.sim.step(ds=ds, dkappa=dkappa)
        self.substeps, self.settled = info.substeps, info.converged
        self.blocked = info.blocked
        self.tip = self.sim.tip()
        return info.grown

    def backbone(self) -> NDArray:
        return self.sim.points()

    def heading(self) -> float:
        return self.sim.push_heading()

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

    Rates are ``NavConfig.curvature_rate`` and ``NavConfig.growth_rate``.

    ## Action space with ``action_space="continuous"``: ``Box(-1, 1, (2,))`` float32

    | index | quantity | maps to |
    |---|---|---|
    | 0 | steering | dkappa/dt = ``a[0] * curvature_rate`` (1/m/s), in [-0.2, 0.2] |
    | 1 | growth | ds/dt = ``(a[1] + 1) / 2 * growth_rate`` (m/s), in [0, 1.0] |

    The same limits as the discrete actions: the box's corners (+-1, +-1) and the
    points (0, -1), (0, 1) give the six discrete actions' rates exactly (action 0 is
    (1, -1), 1 is (1, 1), 2 is (0, -1), 3 is (0, 1), 4 is (-1, -1), 5 is (-1, 1)). An
    action outside the box or not finite is a ``ValueError`` (SB3's algorithms clip
    theirs to the box). Growth is
    irreversible, stops at ``s_max`` (5 m: no material left) and stalls where the tip
    cannot advance without entering an obstacle (head-on, or a gap narrower than the
    vine; it slides along an oblique contact); the curvature stays
    within ``+-kappa_max`` (2 1/m: the actuators' limit). These are physical limits
    reported in the observation's rates, not clamps of the configuration.

    ## Observation space: ``Box(9,)`` float32, the paper's state

    | index | quantity | unit | bounds |
    |---|---|---|---|
    | 0 | s, length actually grown | m | [0, s_max] |
    | 1 | kappa, target curvature | 1/m | [-kappa_max, kappa_max] |
    | 2 | ds/dt achieved in the last step | m/s | [0, s_m] |
    | 3 | dkappa/dt achieved in the last step | 1/m/s | [-rate, rate] |
    | 4, 5 | x_g, y_g, goal | m | [-10, 10] |
    | 6, 7 | x_o, y_o, centre of the obstacle nearest the tip (notes 1, 2) | m | [-10, 10] |
    | 8 | d, tip-goal distance | m | [0, 30] |

    Note 1: (0, 0) when there is no obstacle; no obstacle can sit on the base.
    Note 2: "nearest" by the distance from the tip to its surface; for a wall, the
    nearest point of its centre line.

    ## Observation with ``observation="scene"``: ``Box(9 + rays,)`` float32

    The paper's state above, then ``rays`` (16; 4..64) range readings from the tip (m, in
    [0, ``ray_range``] = [0, 2]): ray ``j`` leaves the tip at ``heading - pi + 2 pi (j +
    1/2) / rays`` (the heading is the tangent at the tip; the rays go counterclockwise
    from behind the tip), and reads the distance to the first obstacle's safe zone it
    enters (where the tip would touch, circles and walls alike), ``ray_range`` when it
    meets none. The same on both backends (closed-form ray casts).

    ## Observation with ``observation="surfaces"``: ``Box(9 + 3 surfaces,)`` float32

    The paper's state above, then for each of the ``surfaces`` (4; 1..16) obstacles whose
    safe zone lies nearest the tip, nearest first:

    | entry | quantity | unit | bounds |
    |---|---|---|---|
    | 9 + 3i | gap from the tip to the safe zone (0 in contact) | m | [0, ``ray_range``] |
    | 10 + 3i, 11 + 3i | cos b, sin b: bearing of its nearest centre-line point | - | [-1, 1] |

    ``b`` is measured from the tip's heading, counterclockwise; an obstacle beyond
    ``ray_range``, or none, reads ``(ray_range, 0, 0)``.

    ## Observation with ``observation="goal"``: ``Dict``, goal-conditioned

    ``observation``: indices 0-3, 6, 7 of the table above (float32, 6-D);
    ``achieved_goal``: the tip (x, y) in m; ``desired_goal``: the goal (x, y) in m.
    Only :class:`~vine_mujoco.envs.GoalVineNavEnv` (``vine_mujoco/VineNavGoal-v0``) takes
    it: its ``compute_reward`` recomputes the reward for any tip and goal, vectorised, as
    SB3's ``HerReplayBuffer`` needs (the paper's distance term only).

    ## Reward

    Two terms, both in ``info`` (they sum exactly to the reward), weighted by the env
    parameters ``goal_weight`` and ``distance_weight`` (1 and 1: the paper's reward):

    | term | value |
    |---|---|
    | ``reward_goal`` | ``goal_weight * success_reward`` (1000) when ``d < d_max`` |
    |  | (0.1 m), which terminates the episode; else 0 |
    | ``reward_distance`` | ``distance_reward="paper"``: ``distance_weight * (1 - ln(1 + d) |
    |  | / ln(1 + d_max))``, 0 on the success step; ``"potential"`` (potential-based |
    |  | shaping): ``distance_weight * (d_prev - potential_discount * d)``, ``d = 0`` |
    |  | at the goal |

    With ``success_terminates=False`` an episode goes on past a success to its step limit,
    the success term paid on every step within ``d_max`` (for hindsight relabelling).

    ``info`` also carries ``distance``, ``is_success``, ``contacts``, ``tip``, ``goal``,
    ``goal_changed``, ``substeps`` (MuJoCo substeps of the step's settles), ``settled``
    (whether they converged within ``SimConfig.max_substeps``, or the optimiser's solves
    converged without a jump) and ``blocked`` (whether the step's growth was cut short:
    the tip stalled against an obstacle, see :mod:`vine_mujoco.core.growth`).
    :meth:`backbone` gives the segment ends on both backends.

    ## Episodes

    Start at ``s0 = 1 m``, ``kappa0 = 0.01 1/m``. The goal is ``goal`` or drawn by the
    task's :class:`~vine_mujoco.envs.goals.GoalSampler`: uniform in x in [0, 4], y in
    [-4, 4] (``reachable_goals_only`` keeps goals that an arc's tip gets within d_max of,
    clear of obstacles), or from the training ``curriculum`` (off by default); each step
    it is relocated with probability ``goal_change_prob``. ``reset(options={"goal": (x,
    y), "obstacles": [(x, y, r)]})`` sets them for one episode (a goal inside an
    obstacle's safe circle is accepted there and simply unreachable, as in the uniform
    evaluation sets; a fixed ``goal`` there is refused). ``step`` before the first
    ``reset`` raises Gymnasium's ``ResetNeeded``. Registered as ``vine_mujoco/VineNav-v0``
    with 100 steps.

    ## Version history

    * v0 (vine_mujoco 0.1): the paper's task; 0.2 added the reward weights, the
      potential-based distance term and the goal curriculum as env parameters (the
      defaults give the same trajectories and rewards as 0.1); 0.3 made growth
      blockable (``info["blocked"]``; ``s`` and ``ds/dt`` are what grew) and the analytic
      backend a continuation without jumps; the paper's scenes and the shipped agents'
      episodes are unchanged (tested); 0.4 added ``action_space="continuous"`` (the
      discrete default unchanged), ``observation="goal"`` (a goal-conditioned
      mapping with ``compute_reward``, for HER) and ``success_terminates``; 0.5 added
      ``self_contact`` (off by default), judged the friction cone by the tip's tangent
      on MuJoCo as on the analytic model, and let the analytic backend snap off an
      obstacle onto its free arc; 0.6 added walls among the obstacles and ``scene``
      (circles-only scenes step exactly as before), ``random_scene`` (a random scene
      every k episodes) and ``observation="scene"``; 0.7 added ``observation="surfaces"``;
      0.11 lays the analytic backend's arcs as MuJoCo's segments (its trajectories in
      contact move by up to millimetres, toward MuJoCo's; the MuJoCo backend is unchanged);
      0.12 makes the base a point of the chain with ``self_contact`` (a coil rests on it
      instead of passing through it; without self-contact nothing changed).

    Args:
        render_mode: ``None`` or ``"rgb_array"`` (offscreen ``mujoco.Renderer``; both
            backends draw the same MJCF from its ``top`` camera).
        width: Frame width in pixels (16..1280).
        height: Frame height in pixels (16..960).
        scene: The obstacles as a scene: a YAML file's path, a shipped scene's name
            (``"paper"``, ``"clutter"``), a :class:`~vine_mujoco.config.scene.Scene` or the file's
            mapping (:func:`~vine_mujoco.config.scene.as_scene`); sets ``obstacles``
            (give one of the two).
        **config: Fields of :class:`NavConfig`.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        render_mode: str | None = None,
        width: int = 640,
        height: int = 480,
        scene: Any = None,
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
        if scene is not None:
            if config.get("obstacles") or config.get("random_scene") is not None:
                raise ValueError("give scene, obstacles or random_scene, not two of them")
            config["obstacles"] = as_scene(scene).obstacles
        self.config = NavConfig(**config)
        c = self.config
        if c.observation == "goal" and not getattr(self, "goal_conditioned", False):
            raise ValueError(
                "observation 'goal': use vine_mujoco.envs.GoalVineNavEnv (registered as "
                "vine_mujoco/VineNavGoal-v0), which adds compute_reward"
            )
        self._continuous = c.action_space == "continuous"
        if self._continuous:
            self.action_space = spaces.Box(-1.0, 1.0, (2,), dtype=np.float32)
        else:
            self.action_space = spaces.Discrete(6)
        low = np.array(
            [0, -c.kappa_max, 0, -c.curvature_rate] + [-WORLD_BOUND] * 4 + [0], dtype=np.float32
        )
        high = np.array(
            [c.s_max, c.kappa_max, c.growth_rate, c.curvature_rate] + [WORLD_BOUND] * 4 + [30],
            dtype=np.float32,
        )
        if c.observation == "scene":
            low = np.concatenate([low, np.zeros(c.rays, dtype=np.float32)])
            high = np.concatenate([high, np.full(c.rays, c.ray_range, dtype=np.float32)])
        if c.observation == "surfaces":
            low = np.concatenate([low, np.tile(np.float32([0, -1, -1]), c.surfaces)])
            high = np.concatenate([high, np.tile(np.float32([c.ray_range, 1, 1]), c.surfaces)])
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        if c.observation == "goal":
            world = np.full(2, WORLD_BOUND, dtype=np.float32)
            self.observation_space = spaces.Dict(
                {
                    "observation": spaces.Box(low[GOAL_FREE], high[GOAL_FREE], dtype=np.float32),
                    "achieved_goal": spaces.Box(-world, world, dtype=np.float32),
                    "desired_goal": spaces.Box(-world, world, dtype=np.float32),
                }
            )
        rate = c.curvature_rate
        self._actions = [
            (rate, 0.0),
            (rate, 1.0),
            (0.0, 0.0),
            (0.0, 1.0),
            (-rate, 0.0),
            (-rate, 1.0),
        ]
        self._set_obstacles(c.obstacles)
        self._scene_resets = 0
        self._backend = self._make_backend(self._obstacles)
        self._goals = GoalSampler(c)
        self._goal: NDArray[np.float64] | None = None  # None until the first reset
        self._episode_steps = 0
        self._success = False
        self._last_d = 0.0

    @classmethod
    def from_config(cls, config: NavConfig, **kwargs: Any) -> VineNavEnv:
        """An env for ``config``; ``kwargs`` are the rendering arguments.

        ``observation="goal"`` gives a :class:`~vine_mujoco.envs.GoalVineNavEnv`.
        """
        if config.observation == "goal" and not getattr(cls, "goal_conditioned", False):
            from vine_mujoco.envs.goal_env import GoalVineNavEnv

            cls = GoalVineNavEnv
        return cls(**kwargs, **{f.name: getattr(config, f.name) for f in fields(NavConfig)})

    def _random_obstacles(self) -> tuple[SceneObstacle, ...]:
        """A scene of :attr:`NavConfig.random_scene`, drawn from the env's generator.

        Clear of the start vine (the free arc of ``s0``, ``kappa0``) and of a fixed goal.
        """
        c = self.config
        start = free_arc_points(c.s0, c.kappa0, max(2, math.ceil(c.s0 / 0.05)))
        clear = () if c.goal is None else (c.goal,)
        scene = sample_scene(
            c.random_scene, self.np_random, start, c.vine.robot_radius, keep_clear=clear
        )
        return check_obstacles(scene.obstacles, c.vine.robot_radius)

    def _set_obstacles(self, obstacles: tuple[SceneObstacle, ...]) -> None:
        """The episode's obstacles, and their safe zones for the observation."""
        self._obstacles = obstacles
        self._zones = safe_zones(obstacles, self.config.vine.robot_radius)

    def _make_backend(
        self, obstacles: tuple[SceneObstacle, ...]
    ) -> _MujocoBackend | _AnalyticBackend:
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
        if self._goal is not None and self._episode_steps > 0:
            self._goals.episode_end((float(self._goal[0]), float(self._goal[1])), self._success)
        if seed is not None and c.curriculum.active and c.curriculum.seed is None:
            if not self._goals.seeded:  # the first seeded reset seeds the curriculum
                self._goals.seed(seed)
        obstacles = c.obstacles
        if "obstacles" in options:
            obstacles = check_obstacles(options["obstacles"], c.vine.robot_radius)
        elif c.random_scene is not None:
            if seed is not None:
                self._scene_resets = 0
            if self._scene_resets % c.random_scene.every == 0:
                obstacles = self._random_obstacles()
            else:
                obstacles = self._obstacles
            self._scene_resets += 1
        if obstacles != self._obstacles:
            self._set_obstacles(obstacles)
            self._backend = self._make_backend(obstacles)
            self._close_renderer()
        if "goal" in options:
            goal = check_goal(options["goal"])
        elif c.goal is not None:
            goal = c.goal
        else:
            goal = self._goals.episode_goal(self.np_random, self._obstacles)
        self._goal = np.array(goal, dtype=float)
        self._s, self._kappa = c.s0, c.kappa0
        self._rates = (0.0, 0.0)
        self._episode_steps, self._success = 0, False
        self._backend.reset(self._s, self._kappa)
        self._trail = [self._backend.tip.copy()]
        d = self._distance()
        self._last_d = d
        return self._observation(d), self._info(d, 0.0, 0.0, False)

    def step(self, action):
        """Apply ``action`` (discrete or continuous) for ``dt`` and settle."""
        self._require_reset("step")
        c = self.config
        ds, dk = self._action_deltas(self._check_action(action))
        ds = self._backend.step(ds, dk)  # the length actually grown
        self._s += ds
        self._kappa += dk
        self._rates = (ds / c.dt, dk / c.dt)
        self._trail.append(self._backend.tip)  # a new array each step, never written
        changed = False
        if c.goal_change_prob > 0.0 and self.np_random.random() < c.goal_change_prob:
            self._goal = np.array(self._goals.relocated_goal(self.np_random, self._obstacles))
            changed = True
        d = self._distance()
        success = d < c.d_max
        terminated = success and c.success_terminates
        r_goal, r_dist = self._reward_terms(d, success)
        obs = self._observation(d)
        self._episode_steps += 1
        self._success = success
        info = self._info(d, r_goal, r_dist, changed)
        return obs, r_goal + r_dist, terminated, False, info

    def _reward_terms(self, d: float, terminated: bool) -> tuple[float, float]:
        """The weighted terms ``(reward_goal, reward_distance)`` of a step ending at ``d``."""
        c = self.config
        r_goal, r_dist = reward_terms(d, c)
        if c.distance_reward == "potential":
            r_dist = self._last_d - c.potential_discount * (0.0 if terminated else d)
        self._last_d = d
        if c.goal_weight != 1.0:
            r_goal = c.goal_weight * r_goal
        if c.distance_weight != 1.0:
            r_dist = c.distance_weight * r_dist
        return r_goal, r_dist

    def render(self) -> NDArray[np.uint8] | None:
        """An RGB frame from the ``top`` camera: vine, obstacles, goal, tip trail."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        self._require_reset("render")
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

    def peek_distance(self, action: Any) -> float:
        """Tip-goal distance after ``action`` from the current state; the state is kept.

        A one-step look-ahead for baselines and planners (goal changes not sampled).
        """
        self._require_reset("peek_distance")
        ds, dk = self._action_deltas(self._check_action(action))
        b = self._backend
        snap, last = b.snapshot(), (b.substeps, b.settled, b.blocked)
        b.step(ds, dk)
        d = self._distance()
        b.substeps, b.settled, b.blocked = last
        self._backend.restore(snap)
        return d

    def backbone(self) -> NDArray[np.float64]:
        """The segment ends, base first, tip last: shape (N + 1, 2), on both backends (m)."""
        self._require_reset("backbone")
        return self._backend.backbone()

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
        self._require_reset("goal")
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
    def _require_reset(self, what: str) -> None:
        if self._goal is None:
            raise gym.error.ResetNeeded(f"VineNavEnv: call reset() before {what}()")

    def _close_renderer(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def _action_deltas(
        self, a: int | tuple[float, float], s: float | None = None, kappa: float | None = None
    ) -> tuple[float, float]:
        """(ds, dkappa) of action ``a`` over one step, within the physical limits.

        ``a`` is a discrete action's index, or a continuous action's (steer, grow);
        ``s`` and ``kappa``: the state it acts from (default the current one).
        """
        c = self.config
        s = self._s if s is None else s
        kappa = self._kappa if kappa is None else kappa
        if self._continuous:
            dk_rate, grow = a[0] * c.curvature_rate, 0.5 * (a[1] + 1.0)
        else:
            dk_rate, grow = self._actions[a]
        ds = min(grow * c.growth_rate * c.dt, c.s_max - s)
        new_kappa = min(max(kappa + dk_rate * c.dt, -c.kappa_max), c.kappa_max)
        return ds, new_kappa - kappa

    def successor(self, state: tuple, action: int) -> tuple[float, float]:
        """The (s, kappa) that ``action`` leads to from the :meth:`save_state` ``state``.

        Exactly what :meth:`step` gives unless its growth is blocked (then s is less);
        nothing is simulated.
        """
        _, s, kappa, _ = state
        ds, dk = self._action_deltas(self._check_action(action), s, kappa)
        return s + ds, kappa + dk

    def _check_action(self, action: Any) -> int | tuple[float, float]:
        if self._continuous:
            return self._check_box_action(action)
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

    def _check_box_action(self, action: Any) -> tuple[float, float]:
        try:
            arr = np.asarray(action, dtype=float)
        except (TypeError, ValueError):
            arr = None
        if arr is None or arr.shape != (2,):
            raise ValueError(f"action must be 2 numbers (steer, grow) in [-1, 1], got {action!r}")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"action must be finite, got {arr.tolist()}")
        if np.any(np.abs(arr) > 1.0):
            raise ValueError(f"action must lie in [-1, 1] x [-1, 1], got {arr.tolist()}")
        return (float(arr[0]), float(arr[1]))

    def _distance(self) -> float:
        (x, y), (gx, gy) = self._backend.tip.tolist(), self._goal.tolist()
        return math.hypot(x - gx, y - gy)

    def _observation(self, d: float) -> NDArray[np.float32] | dict[str, NDArray[np.float32]]:
        (ds, dk), (xg, yg), (x, y) = self._rates, self._goal.tolist(), self._backend.tip.tolist()
        args = (float(self._s), float(self._kappa), float(ds), float(dk), xg, yg, x, y)
        args += (*self._zones, float(d))
        obs = _PAPER_OBSERVATION.entry(None, args)(*args)
        c = self.config
        if c.observation == "paper":
            return obs
        if c.observation == "scene":
            rays = ray_ranges(
                self._backend.tip, self._backend.heading(), c.rays, c.ray_range, *self._zones
            )
            return np.concatenate([obs, rays.astype(np.float32)])
        if c.observation == "surfaces":
            near = nearest_surfaces(
                self._backend.tip, self._backend.heading(), c.surfaces, c.ray_range, *self._zones
            )
            return np.concatenate([obs, near.ravel().astype(np.float32)])
        return {
            "observation": obs[GOAL_FREE],
            "achieved_goal": self._backend.tip.astype(np.float32),
            "desired_goal": obs[4:6].copy(),
        }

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
            "settled": self._backend.settled,
            "blocked": self._backend.blocked,
        }
