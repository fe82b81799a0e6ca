"""``VineNavEnv``: the paper's navigation task (Section 3) as a Gymnasium environment.

The env holds the episode (goal, obstacles, trail), the reward's weighting and ``info``;
its parts are in :mod:`~vine_mujoco.envs.backends`, :mod:`~vine_mujoco.envs.observations`,
:mod:`~vine_mujoco.envs.actions`, :mod:`~vine_mujoco.envs.rewards`, the planner hooks
:mod:`~vine_mujoco.envs.hooks` and the frames :mod:`~vine_mujoco.envs.posed`.
"""

from __future__ import annotations

import math
import os
from dataclasses import fields
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.obstacles import SceneObstacle, as_base
from vine_mujoco.config.scene import as_scene
from vine_mujoco.config.task import NavConfig, check_goal, check_obstacles
from vine_mujoco.core.frames import obstacles_to_world, to_world
from vine_mujoco.core.scenes import sample_scene
from vine_mujoco.envs.actions import Action, action_deltas, action_rates, action_space, check_action
from vine_mujoco.envs.backends import AnalyticBackend, Backend, MujocoBackend, make_backend
from vine_mujoco.envs.goals import GoalSampler
from vine_mujoco.envs.hooks import PlannerHooks
from vine_mujoco.envs.observations import observation_kind, observation_space, observe
from vine_mujoco.envs.posed import PosedEpisode
from vine_mujoco.envs.rendering import SceneRenderer
from vine_mujoco.envs.rewards import step_reward_terms
from vine_mujoco.physics.sim import VineSim
from vine_mujoco.reference.arcs import free_arc_points

__all__ = [
    "VineNavEnv",
    "check_reset_options",
    "observation_kind",
]  # observation_kind: vine_mujoco.rl imports it here


def check_reset_options(options: dict | None) -> dict:
    """``reset``'s ``options`` as a new dict: ``goal`` and ``obstacles`` at most.

    Raises:
        ValueError: Naming an unknown option.
    """
    options = dict(options or {})
    unknown = set(options) - {"goal", "obstacles"}
    if unknown:
        raise ValueError(f"unknown reset options {sorted(unknown)}; known: ['goal', 'obstacles']")
    return options


class VineNavEnv(PlannerHooks, PosedEpisode, gym.Env):
    """Steer a growing vine robot's tip to a goal (the paper's DQN task).

    The vine grows from its base (the origin by default) along its heading (+x) in the
    x-y plane; a positive curvature bends toward its left (+y). Each step lasts ``dt =
    0.1 s``: the chosen action changes the growth and the target curvature, then the
    vine settles to its quasi-static equilibrium (MuJoCo backend) or is recomputed
    (analytic backend).

    ## Base pose: the world frame and the vine's

    ``base = (x, y, heading)`` (:class:`~vine_mujoco.config.obstacles.BasePose`; a scene
    file's ``base`` sets it) places the vine's frame (base at the origin, heading +x)
    in the world: a vine-frame point ``v`` is the world point ``R(heading) v + (x, y)``.

    | frame | what is given or reported in it |
    |---|---|
    | world | ``obstacles``, a fixed ``goal``, ``reset(options=...)``'s goal and |
    |  | obstacles, the curriculum's hard goals, ``info["tip"]``, ``info["goal"]``, |
    |  | the contacts' ``point``, :meth:`backbone`, :attr:`goal`, the rendered frame |
    | vine's | the observation (every entry), ``goal_x_range``, ``goal_y_range``, |
    |  | ``random_scene``'s draws, the near-base goals |

    So an env at any pose, with its obstacles and goal moved by the pose, observes,
    steps and rewards as the default env does (to float rounding: tested), and the
    shipped agents act the same there. Both models compute in the vine's frame. The
    default pose transforms nothing (every trajectory as before). The world bounds
    (``|x|, |y| <= 10 m``) hold for given positions in the world, and in the vine's
    frame too (the observation's bounds): a goal or obstacle beyond them there is a
    ``ValueError``. A frame at a pose is drawn with the world's axes (x right, y up),
    centred on the vine's workspace (:mod:`~vine_mujoco.envs.rendering`).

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

    ## Observation with ``observation="obstacles"``: ``Box(15 + 7 surfaces,)`` float32

    The paper's state above; 9, 10: the goal in the tip's frame (x along the heading);
    11, 12: cos and sin of the heading; 13, 14: the tip (x, y); then for each of the
    ``surfaces`` (4; 1..16) safe zones nearest the tip, nearest first, whatever their
    distance: ``(gap, ax, ay, bx, by, reach, present)``, the gap to the zone's surface (0
    in contact), its centre line's ends in the tip's frame (a circle's centre twice), its
    safe radius (m) and 1; rows beyond the scene's zones read zeros.

    ## Observation with ``observation="goal"``: ``Dict``, goal-conditioned

    ``observation``: indices 0-3, 6, 7 of the table above (float32, 6-D);
    ``achieved_goal``: the tip (x, y) in m; ``desired_goal``: the goal (x, y) in m.
    Only :class:`~vine_mujoco.envs.GoalVineNavEnv` (``vine_mujoco/VineNavGoal-v2``) takes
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
    ``reset`` raises Gymnasium's ``ResetNeeded``. Registered as ``vine_mujoco/VineNav-v2``
    with 100 steps.

    ## Versions

    An id names one set of dynamics. From v1 on, a change that alters any trajectory (of
    either backend, with any options, in any scene) registers the next version, and the
    old id stays registered only to refuse with a one-line ``gymnasium.error.DeprecatedEnv``
    naming its successor; an option added whose default keeps every trajectory keeps the
    id. ``vine_mujoco/VineNavGoal-vN`` follows ``vine_mujoco/VineNav-vN``.

    | id | vine_mujoco | what changed in the dynamics |
    |---|---|---|
    | v0 | 0.1 | the paper's task, on both backends |
    | v0 | 0.2 | nothing (added the reward weights, the potential-based distance term and the |
    |  |  | goal curriculum, whose defaults keep 0.1's trajectories and rewards) |
    | v0 | 0.3 | growth can be blocked: the tip stalls or slides at an obstacle (the friction |
    |  |  | cone), ``s`` and ``ds/dt`` are what grew, ``info["blocked"]``; the analytic |
    |  |  | backend is a continuation without jumps; a MuJoCo settle that cycles about a |
    |  |  | contact ends (released as 0.4.0: no package version read 0.3) |
    | v0 | 0.4 | nothing (added ``action_space="continuous"`` and ``observation="goal"`` with |
    |  |  | ``vine_mujoco/VineNavGoal-v0``) |
    | v0 | 0.5 | MuJoCo judges the friction cone by the tangent at the tip, as the analytic |
    |  |  | model does; the analytic backend may snap off an obstacle onto its free arc |
    |  |  | (added ``self_contact``, off by default, and ``success_terminates``) |
    | v0 | 0.6 | the optimiser's iteration limit 500 -> 3000 (analytic steps that stopped |
    |  |  | short); added walls and ``scene`` (circles-only scenes step as before) |
    | v0 | 0.7-0.9 | nothing (added ``random_scene``, ``observation="scene"`` and |
    |  |  | ``observation="surfaces"``) |
    | v0 | 0.10 | analytic: a snap at a fold of the equilibrium path is accepted (was |
    |  |  | unconverged), only without growth; the optimiser restarts once where SLSQP |
    |  |  | stops short |
    | v0 | 0.11 | analytic: the arcs are laid as MuJoCo's segments (trajectories in contact |
    |  |  | move by up to millimetres, toward MuJoCo's; MuJoCo unchanged) |
    | v0 | 0.12 | analytic: no swing across a thin obstacle in one step (the strict swept |
    |  |  | check); with ``self_contact`` the base is a point of the chain |
    | v0 | 0.13 | no growth past a jam (a tip wedged between two obstacles, both backends); |
    |  |  | with ``self_contact`` a cut-back lands the point that went too deep |
    | v1 | 0.13-0.14 | none: 0.13's dynamics under a new id; the v0 ids refuse, naming v1 |
    | v2 | 0.15 on | MuJoCo: a point starting on a safe zone's surface (to 1e-9 m) is |
    |  |  | checked for tunnelling (a tip grown exactly to its first touch while steering |
    |  |  | went 2.4 mm in); analytic: a warm start within 1e-6 m of a bound is in |
    |  |  | contact (a steered resting tip stays on its obstacle, as on MuJoCo); added the |
    |  |  | base pose, the declared length scale, body tension and wrinkling, whose |
    |  |  | defaults keep every trajectory; v0 and v1 refuse, naming v2 |

    Args:
        render_mode: ``None`` or ``"rgb_array"`` (offscreen ``mujoco.Renderer``; both
            backends draw the same MJCF from its ``top`` camera).
        width: Frame width in pixels (16..1280).
        height: Frame height in pixels (16..960).
        scene: The obstacles as a scene: a YAML file's path, a shipped scene's name
            (``"paper"``, ``"clutter"``), a :class:`~vine_mujoco.config.scene.Scene` or the file's
            mapping (:func:`~vine_mujoco.config.scene.as_scene`); sets ``obstacles``
            (give one of the two) and, where the scene has one, ``base`` (then give no
            other ``base``).
        **config: Fields of :class:`NavConfig`.

    Raises:
        ValueError: One line, for an unknown or invalid option or scene; for a start vine
            through an obstacle of a scene given by path or name it begins
            ``scene 'NAME': obstacles[k]: ...``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    goal_conditioned: ClassVar[bool] = False
    """Whether the class takes ``observation="goal"`` (``GoalVineNavEnv``)."""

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
        self._renderer: SceneRenderer | None = None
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
            sc = as_scene(scene)
            config["obstacles"] = sc.obstacles
            if not sc.base.identity:
                if as_base(config.get("base")) not in (sc.base, as_base(None)):
                    raise ValueError("give base or a scene with a base, not both")
                config["base"] = sc.base
        self.config = NavConfig(**config)
        c = self.config
        self._base = c.base
        if c.observation == "goal" and not self.goal_conditioned:
            raise ValueError(
                "observation 'goal': use vine_mujoco.envs.GoalVineNavEnv (registered as "
                "vine_mujoco/VineNavGoal-v2), which adds compute_reward"
            )
        self._continuous = c.action_space == "continuous"
        self._action_rates = None if self._continuous else action_rates(c)
        self.action_space = action_space(c)
        self.observation_space = observation_space(c)
        self._set_obstacles(c.obstacles)
        self._scene_resets = 0
        self._goal_v: NDArray[np.float64] | None = None  # the goal in the vine's frame
        if c.goal is not None:
            self._goal_in_vine(np.array(c.goal, dtype=float), "goal")
        try:
            self._backend: Backend = make_backend(c, self._vine_obstacles)
        except ValueError as exc:  # e.g. the start vine crosses an obstacle: name the file
            if not isinstance(scene, (str, os.PathLike)):
                raise
            raise ValueError(f"scene {os.fspath(scene)!r}: {exc}") from None
        self._goals = GoalSampler(c)
        self._goal: NDArray[np.float64] | None = None  # None until the first reset
        self._episode_steps = 0
        self._success = False
        self._last_d = 0.0

    def _random_obstacles(self) -> tuple[SceneObstacle, ...]:
        """A scene of :attr:`NavConfig.random_scene`, drawn from the env's generator.

        Drawn in the vine's frame, clear of the start vine (the free arc of ``s0``,
        ``kappa0``) and of a fixed goal; returned in the world frame.
        """
        c = self.config
        start = free_arc_points(c.s0, c.kappa0, max(2, math.ceil(c.s0 / 0.05)))
        clear = () if c.goal is None else (tuple(self._goal_in_vine(np.array(c.goal))),)
        scene = sample_scene(
            c.random_scene, self.np_random, start, c.vine.robot_radius, keep_clear=clear
        )
        vine = check_obstacles(scene.obstacles, c.vine.robot_radius)
        return obstacles_to_world(vine, self._base)

    # --- Gymnasium API -------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode; ``options`` may set ``goal`` and ``obstacles`` for it."""
        super().reset(seed=seed)
        options = check_reset_options(options)
        c = self.config
        if self._goal is not None and self._episode_steps > 0:  # the sampler's frame: the vine's
            gv = self._goal_v
            self._goals.episode_end((float(gv[0]), float(gv[1])), self._success)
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
            self._backend = make_backend(c, self._vine_obstacles)
            self._close_renderer()
        if "goal" in options:
            self._set_goal(np.array(check_goal(options["goal"]), dtype=float))
        elif c.goal is not None:
            self._set_goal(np.array(c.goal, dtype=float))
        else:
            self._set_goal(vine=self._goals.episode_goal(self.np_random, self._vine_obstacles))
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
            self._set_goal(vine=self._goals.relocated_goal(self.np_random, self._vine_obstacles))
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
        terms = step_reward_terms(self.config, d, self._last_d, terminated)
        self._last_d = d
        return terms

    def render(self) -> NDArray[np.uint8] | None:
        """An RGB frame from the ``top`` camera: vine, obstacles, goal, tip trail."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        self._require_reset("render")
        if self._renderer is None:
            if isinstance(self._backend, MujocoBackend):
                sim = self._backend.sim
            else:
                sim = VineSim(self.config.vine, self._vine_obstacles, length=self.config.s0)
            self._renderer = SceneRenderer(sim, *self._size, base=self._base)
        if isinstance(self._backend, AnalyticBackend):
            self._renderer.pose_analytic(self._s, self._kappa, self._backend.kappas)
        return self._renderer.render(self._goal_v, self._trail)

    def close(self) -> None:
        """Release the renderer."""
        self._close_renderer()

    # --- helpers -------------------------------------------------------------------------
    def _require_reset(self, what: str) -> None:
        if self._goal is None:
            raise gym.error.ResetNeeded(f"VineNavEnv: call reset() before {what}()")

    def _close_renderer(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def _check_action(self, action: Any) -> Action:
        """``action`` checked against the action space (``ValueError`` if outside it)."""
        return check_action(action, self._continuous)

    def _action_deltas(
        self, a: Action, s: float | None = None, kappa: float | None = None
    ) -> tuple[float, float]:
        """(ds, dkappa) of the checked action ``a`` over one step, within the physical limits.

        ``s`` and ``kappa``: the state it acts from (default the current one).
        """
        s = self._s if s is None else s
        kappa = self._kappa if kappa is None else kappa
        return action_deltas(self.config, self._action_rates, a, s, kappa)

    def _distance(self) -> float:
        (x, y), (gx, gy) = self._backend.tip.tolist(), self._goal_v.tolist()
        return math.hypot(x - gx, y - gy)

    def _observation(self, d: float) -> NDArray[np.float32] | dict[str, NDArray[np.float32]]:
        c, b = self.config, self._backend
        return observe(c, b, self._zones, self._s, self._kappa, self._rates, self._goal_v, d)

    def _info(self, d: float, r_goal: float, r_dist: float, changed: bool) -> dict:
        return {
            "distance": d,
            "is_success": bool(d < self.config.d_max),
            "reward_goal": r_goal,
            "reward_distance": r_dist,
            "contacts": self._world_contacts(),
            "tip": to_world(self._backend.tip.copy(), self._base),
            "goal": self._goal.copy(),
            "goal_changed": changed,
            "substeps": self._backend.substeps,
            "settled": self._backend.settled,
            "blocked": self._backend.blocked,
        }
