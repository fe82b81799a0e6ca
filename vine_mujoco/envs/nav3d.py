"""``VineNav3DEnv``: the paper's navigation task (Section 3) in space, as a Gymnasium env."""

from __future__ import annotations

import os
from dataclasses import fields
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.obstacles3d import SceneObstacle3D, check_obstacles3d
from vine_mujoco.config.physical import VineConfig
from vine_mujoco.config.scene3d import Scene3D, load_scene3d
from vine_mujoco.config.task3d import Nav3DConfig, check_point3
from vine_mujoco.core.scenes3d import sample_scene3d
from vine_mujoco.envs.nav import check_reset_options
from vine_mujoco.envs.observations import DISTANCE_BOUND
from vine_mujoco.envs.rendering3d import Scene3DRenderer, check_frame_size
from vine_mujoco.envs.rewards import step_reward_terms
from vine_mujoco.envs.spaces3d import (
    action_deltas3d,
    action_space3d,
    check_action3d,
    observation_space3d,
    observe3d,
)
from vine_mujoco.physics.sim3d import VineSim3D
from vine_mujoco.reference.kinematics3d import arc_points
from vine_mujoco.reference.vine3d import AnalyticVine3D

GOAL_TRIES = 1000
"""Uniform draws of a goal before an episode is refused (every draw in a safe zone)."""


NO_HUMAN_MODE = (
    "render_mode 'human': VineNav3D has no human mode; use render_mode='rgb_array', or "
    "export-model --3d and python -m mujoco.viewer"
)
"""The one-line refusal of ``render_mode="human"``."""


class VineNav3DEnv(gym.Env):
    """Steer a growing vine robot's tip to a goal in space (the paper's task in 3D).

    The vine grows from its base (the origin, heading +x, by default; ``base`` or a scene
    file's ``base`` moves and turns it) and bends with the target curvature vector
    ``k = (k1, k2) = kappa (cos phi, sin phi)`` of paper Eq. 1-2: at the default base
    ``k1`` bends toward +y (the planar env's curvature) and ``k2`` toward +z. Each step
    lasts ``dt = 0.1 s``: the action changes the growth and the target, then the vine
    follows the planar tip-growth rule to its quasi-static equilibrium among spheres,
    cylinders and boxes: on ``backend="mujoco"`` (default) the MuJoCo vine
    (:class:`~vine_mujoco.physics.sim3d.VineSim3D`) settles, on ``backend="analytic"`` the
    paper's models (:class:`~vine_mujoco.reference.vine3d.AnalyticVine3D`: the closed-form
    arc when clear, else the interaction optimiser) are solved. ``render_mode="rgb_array"``
    draws frames offscreen (:class:`~vine_mujoco.envs.rendering3d.Scene3DRenderer`: a
    perspective camera framing the vine, obstacles and goal, a floor with shadows; both
    backends drawn from their backbone points); there is no ``"human"`` mode.

    ## Action space: ``Discrete(26)``

    Actions 0-17, ``a = 6 i + 2 j + g`` for ``i, j`` in 0, 1, 2 (steer +, 0, -) and ``g``
    in 0, 1:

    | part | quantity | value |
    |---|---|---|
    | ``i`` | dk1/dt (1/m/s) | +0.2, 0, -0.2 (``curvature_rate``) |
    | ``j`` | dk2/dt (1/m/s) | +0.2, 0, -0.2 |
    | ``g`` | ds/dt (m/s) | 0, 1.0 (``growth_rate``) |

    Actions 18-25, ``a = 18 + 2 m + g``, steer one component at half the rate (fine
    steering) and grow if ``g``:

    | ``m`` | dk1/dt (1/m/s) | dk2/dt (1/m/s) |
    |---|---|---|
    | 0 | +0.1 (``curvature_rate / 2``) | 0 |
    | 1 | -0.1 | 0 |
    | 2 | 0 | +0.1 |
    | 3 | 0 | -0.1 |

    So action 9 (``i = j = 1``, ``g = 1``) grows straight on, 8 does nothing, and the
    planar env's six actions are ``j = 1``: 2, 3, 8, 9, 14, 15 in its order.

    ## Action space with ``action_space="continuous"``: ``Box(-1, 1, (3,))`` float32

    | index | quantity | maps to |
    |---|---|---|
    | 0 | steering k1 | dk1/dt = ``a[0] * curvature_rate`` (1/m/s) |
    | 1 | steering k2 | dk2/dt = ``a[1] * curvature_rate`` (1/m/s) |
    | 2 | growth | ds/dt = ``(a[2] + 1) / 2 * growth_rate`` (m/s), in [0, 1.0] |

    The box's corners and the points with ``a[i]`` in {-1, 0, 1} give the discrete
    actions 0-17's rates exactly, the points with one steering component at +-0.5 and the
    other at 0 (``a[2]`` at -1 or 1) the fine actions 18-25's. Outside the box, or not
    finite: a ``ValueError``. Growth is irreversible, stops at ``s_max`` (5 m) and stalls
    where the tip cannot advance (it slides along an oblique contact); the target stays in
    the disk ``|k| <= kappa_max`` (2 1/m), a step that would leave it ending on the rim.
    These physical limits show in the observed rates.

    ## Observation space: ``Box(16 + 4 surfaces,)`` float32, in the base's frame

    Positions and directions are in the base's frame (its origin at the base, x along
    its heading; the world's at the default base).

    | index | quantity | unit | bounds |
    |---|---|---|---|
    | 0 | s, length actually grown | m | [0, s_max] |
    | 1, 2 | k1, k2, target curvature vector | 1/m | [-kappa_max, kappa_max] |
    | 3 | ds/dt achieved in the last step | m/s | [0, growth_rate] |
    | 4, 5 | dk1/dt, dk2/dt achieved in the last step | 1/m/s | +-sqrt(2) rate |
    | 6, 7, 8 | goal minus tip | m | [-40, 40] |
    | 9, 10, 11 | tip | m | [-s_max, s_max] |
    | 12, 13, 14 | tip tangent (the last segment's direction) | - | [-1, 1] |
    | 15 | d, tip-goal distance | m | [0, 30] |

    Then for each of the ``surfaces`` (4; 1..16) obstacles whose safe zone lies nearest
    the tip, nearest first:

    | entry | quantity | unit | bounds |
    |---|---|---|---|
    | 16 + 4i | gap from the tip to the safe zone (0 in contact) | m | [0, ``ray_range``] |
    | 17 + 4i .. 19 + 4i | unit direction from the tip to the nearest surface point | - | [-1, 1] |

    An obstacle beyond ``ray_range`` (2 m), or none, reads ``(ray_range, 0, 0, 0)``.
    (The +-sqrt(2) rate bound: a step ending on the disk's rim can move one component by
    more than ``rate dt``, never the vector by more than ``sqrt(2) rate dt``.)

    ## Reward

    The planar env's, with the 3D distance ``d = |tip - goal|``; both terms are in
    ``info`` and sum exactly to the reward (``goal_weight``, ``distance_weight``: 1 and 1):

    | term | value |
    |---|---|
    | ``reward_goal`` | ``goal_weight * success_reward`` (1000) when ``d < d_max`` (0.1 m), |
    |  | which terminates the episode; else 0 |
    | ``reward_distance`` | ``"paper"``: ``distance_weight * (1 - ln(1 + d) / ln(1 + d_max))``, |
    |  | 0 on the success step; ``"potential"``: ``distance_weight * (d_prev - |
    |  | potential_discount * d)`` |

    ``info`` also carries ``distance``, ``is_success``, ``contacts`` (3D records),
    ``tip`` and ``goal`` (world frame), ``substeps``, ``settled`` and ``blocked``.

    ## Episodes

    Start at ``s0 = 1 m``, ``k0 = (0.01, 0) 1/m``. The goal is ``goal`` (world frame), or
    drawn uniformly in the base's frame from ``goal_x_range`` [0, 4], ``goal_y_range``
    [-4, 4] and ``goal_z_range`` [-2, 2] m, redrawn while it lies in a safe zone (within
    r_r of an obstacle's surface). ``random_scene``
    (:class:`~vine_mujoco.config.scene3d.RandomScene3D`, world frame) draws the obstacles
    anew at every reset from the env's generator, clear of the start arc and of a fixed
    goal. ``reset(options={"goal": (x, y, z), "obstacles": [...]})`` sets them for one
    episode. Registered as ``vine_mujoco/VineNav3D-v0`` with 100 steps.

    Args:
        render_mode: None or ``"rgb_array"`` (offscreen ``mujoco.Renderer``; needs an
            OpenGL backend, e.g. ``MUJOCO_GL=egl`` without a display).
        width: Frame width in pixels (16..1280).
        height: Frame height in pixels (16..960).
        scene: A 3D scene: a :class:`~vine_mujoco.config.scene3d.Scene3D` or a 3D scene
            file's path; sets ``obstacles`` and ``base`` (give neither then).
        **config: Fields of :class:`~vine_mujoco.config.task3d.Nav3DConfig`.

    Raises:
        ValueError: One line, for an unknown or invalid option or scene.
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
        if render_mode == "human":
            raise ValueError(NO_HUMAN_MODE)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be one of {self.metadata['render_modes']} or None, "
                f"got {render_mode!r}"
            )
        check_frame_size(width, height)
        self.render_mode = render_mode
        self._size = (width, height)
        self._renderer: Scene3DRenderer | None = None
        self._trail: list[NDArray] = []
        known = {f.name for f in fields(Nav3DConfig)}
        unknown = set(config) - known
        if unknown:
            raise ValueError(
                f"unknown VineNav3DEnv options {sorted(unknown)}; known: {sorted(known)}"
            )
        if scene is not None:
            if config.get("obstacles") or "base" in config or config.get("random_scene"):
                raise ValueError("give scene, or obstacles, base and random_scene, not both")
            vine = config.get("vine")
            rr = vine.robot_radius if isinstance(vine, VineConfig) else VineConfig().robot_radius
            sc = scene if isinstance(scene, Scene3D) else load_scene3d(os.fspath(scene), rr)
            config["obstacles"], config["base"] = sc.obstacles, sc.base
        self.config = c = Nav3DConfig(**config)
        self._task = c.planar()
        self._continuous = c.action_space == "continuous"
        self.action_space = action_space3d(c)
        self.observation_space = observation_space3d(c)
        self._R, self._origin = c.base.rotation, c.base.position
        if c.goal is not None:
            self._check_goal(np.array(c.goal))
        self._obstacles: tuple[SceneObstacle3D, ...] = c.obstacles
        self.sim = self._make_sim(c.obstacles)
        self._goal: NDArray[np.float64] | None = None

    def _make_sim(self, obstacles: tuple[SceneObstacle3D, ...]) -> VineSim3D | AnalyticVine3D:
        c = self.config
        if c.backend == "analytic":
            return AnalyticVine3D(obstacles, vine=c.vine, base=c.base, length=c.s0, k=c.k0)
        return VineSim3D(
            obstacles,
            vine=c.vine,
            base=c.base,
            length=c.s0,
            k=c.k0,
            sim=c.sim,
            self_contact=c.self_contact,
        )

    def _check_goal(self, goal: NDArray) -> NDArray:
        """``goal`` (world), refused farther from the base than the distance bound allows."""
        reach = DISTANCE_BOUND - self.config.s_max
        if np.linalg.norm(goal - self._origin) > reach:
            raise ValueError(f"goal must lie within {reach:g} m of the base, got {goal.tolist()}")
        return goal

    # --- Gymnasium API -------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode; ``options`` may set ``goal`` and ``obstacles`` for it."""
        super().reset(seed=seed)
        options = check_reset_options(options)
        c = self.config
        obstacles = self._obstacles
        if "obstacles" in options:
            obstacles = check_obstacles3d(options["obstacles"], c.vine.robot_radius, c.base)
        elif c.random_scene is not None:
            start = self._origin + arc_points(np.linspace(0, c.s0, 21), c.k0) @ self._R.T
            clear = () if c.goal is None else (c.goal,)
            rr = c.vine.robot_radius
            drawn = sample_scene3d(c.random_scene, self.np_random, start, rr, c.base, clear)
            obstacles = drawn.obstacles
        if obstacles != self._obstacles:
            self._obstacles = obstacles
            self.sim = self._make_sim(obstacles)
            self._close_renderer()
        if "goal" in options:
            self._goal = self._check_goal(np.array(check_point3("goal", options["goal"])))
        elif c.goal is not None:
            self._goal = np.array(c.goal)
        else:
            self._goal = self._draw_goal()
        settle = self.sim.reset(c.s0, c.k0)
        self._s, self._rates = c.s0, (0.0, 0.0, 0.0)
        self._trail = [self.sim.tip()]
        if self._renderer is not None:
            self._renderer.restart()
        d = self._distance()
        self._last_d = d
        return self._observation(), self._info(d, 0.0, 0.0, settle.converged, False, 0)

    def step(self, action):
        """Apply ``action`` (discrete or continuous) for ``dt`` and settle."""
        if self._goal is None:
            raise gym.error.ResetNeeded("VineNav3DEnv: call reset() before step()")
        c = self.config
        a = check_action3d(action, self._continuous)
        ds, dk = action_deltas3d(c, a, self._s, self.sim.target_curvature)
        grown = self.sim.step(ds, dk)
        self._s += grown.grown
        self._rates = (grown.grown / c.dt, dk[0] / c.dt, dk[1] / c.dt)
        self._trail.append(self.sim.tip())
        d = self._distance()
        success = d < c.d_max
        r_goal, r_dist = step_reward_terms(self._task, d, self._last_d, success)
        self._last_d = d
        info = self._info(d, r_goal, r_dist, grown.converged, grown.blocked, grown.substeps)
        return self._observation(), r_goal + r_dist, success and c.success_terminates, False, info

    def peek_distance(self, action) -> float:
        """The tip-goal distance (m) one step of ``action`` would give; the state is kept.

        The simulator steps, is read and is put back (its ``get_state`` / ``set_state``),
        so the next :meth:`step` starts from the same state.
        """
        if self._goal is None:
            raise gym.error.ResetNeeded("VineNav3DEnv: call reset() before peek_distance()")
        a = check_action3d(action, self._continuous)
        ds, dk = action_deltas3d(self.config, a, self._s, self.sim.target_curvature)
        state = self.sim.get_state()
        try:
            self.sim.step(ds, dk)
            return self._distance()
        finally:
            self.sim.set_state(state)

    # --- planner hooks ---------------------------------------------------------------
    @property
    def length(self) -> float:
        """Current length s (m)."""
        return self._s

    @property
    def target_curvature(self) -> tuple[float, float]:
        """Current target curvature vector ``(k1, k2)`` (1/m)."""
        return self.sim.target_curvature

    @property
    def goal(self) -> NDArray[np.float64]:
        """The current goal (x, y, z) in metres, world frame (a copy).

        Raises:
            gymnasium.error.ResetNeeded: Before the first ``reset``.
        """
        if self._goal is None:
            raise gym.error.ResetNeeded("VineNav3DEnv: call reset() before goal")
        return self._goal.copy()

    def save_state(self) -> tuple:
        """A snapshot of the vine (shape, s, rates) for :meth:`load_state`.

        The goal, the tip trail and the random generator are not part of it: planners
        branch from a state without disturbing the episode's goal sequence.

        Raises:
            gymnasium.error.ResetNeeded: Before the first ``reset``.
        """
        if self._goal is None:
            raise gym.error.ResetNeeded("VineNav3DEnv: call reset() before save_state()")
        return (self.sim.get_state(), self._s, self._rates)

    def load_state(self, state: tuple) -> None:
        """Return the vine to a snapshot taken by :meth:`save_state` of this env."""
        snap, self._s, self._rates = state
        self.sim.set_state(snap)

    def place_free(self, s: float, k: tuple[float, float]) -> None:
        """Lay the vine on its free arc (length ``s`` m, target ``k`` 1/m), rates zero.

        The state a free path reaches (paper Eq. 1-2), up to the settle's tolerance; the
        arc must clear every obstacle (else a ``ValueError`` from the simulator's reset).

        Raises:
            gymnasium.error.ResetNeeded: Before the first ``reset``.
        """
        if self._goal is None:
            raise gym.error.ResetNeeded("VineNav3DEnv: call reset() before place_free()")
        self.sim.reset(s, k)
        self._s, self._rates = float(s), (0.0, 0.0, 0.0)

    def successor(self, state: tuple, action: int) -> tuple[float, tuple[float, float]]:
        """The ``(s, k)`` that ``action`` leads to from the :meth:`save_state` ``state``.

        Exactly what ``step`` gives unless its growth is blocked (then s is less);
        nothing is simulated.

        Raises:
            ValueError: For an action outside the action space.
        """
        snap, s, _ = state
        a = check_action3d(action, self._continuous)
        k = snap.k_target
        ds, dk = action_deltas3d(self.config, a, s, k)
        return s + ds, (k[0] + dk[0], k[1] + dk[1])

    def render(self) -> NDArray[np.uint8] | None:
        """An RGB frame (height, width, 3): vine, obstacles, goal, tip trail, floor, shadows."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        if self._goal is None:
            raise gym.error.ResetNeeded("VineNav3DEnv: call reset() before render()")
        if self._renderer is None:
            c = self.config
            self._renderer = Scene3DRenderer(
                self._obstacles, c.base, c.vine.robot_radius, c.d_max, *self._size
            )
        return self._renderer.render(self.sim.points(), self._goal, self._trail)

    def close(self) -> None:
        """Release the renderer."""
        self._close_renderer()

    # --- helpers -------------------------------------------------------------------------
    def _close_renderer(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def _draw_goal(self) -> NDArray[np.float64]:
        c, rr = self.config, self.config.vine.robot_radius
        ranges = (c.goal_x_range, c.goal_y_range, c.goal_z_range)
        for _ in range(GOAL_TRIES):
            local = np.array([self.np_random.uniform(*r) for r in ranges])
            goal = self._origin + self._R @ local
            if all(ob.surface_distance(goal) > rr for ob in self._obstacles):
                return goal
        raise ValueError(
            f"no goal outside the safe zones in {GOAL_TRIES} draws; widen the goal ranges"
        )

    def _distance(self) -> float:
        return float(np.linalg.norm(self.sim.tip() - self._goal))

    def _observation(self) -> NDArray[np.float32]:
        state = (self._s, self.sim.target_curvature, self._rates)
        pts = self.sim.points()
        return observe3d(
            self.config, state, pts, self._goal, self._obstacles, self._R, self._origin
        )

    def _info(
        self, d: float, r_goal: float, r_dist: float, settled: bool, blocked: bool, substeps: int
    ) -> dict:
        return {
            "distance": d,
            "is_success": bool(d < self.config.d_max),
            "reward_goal": r_goal,
            "reward_distance": r_dist,
            "contacts": self.sim.contacts(),
            "tip": self.sim.tip(),
            "goal": self._goal.copy(),
            "substeps": substeps,
            "settled": settled,
            "blocked": blocked,
        }


def make_vine_nav3d(**kwargs: Any) -> VineNav3DEnv:
    """``vine_mujoco/VineNav3D-v0``'s entry point: ``VineNav3DEnv(**kwargs)``.

    A function, not the class, so that ``gym.make(..., render_mode="human")`` reaches the
    env's own one-line error (:data:`NO_HUMAN_MODE`): given a class whose metadata lacks
    ``"human"``, Gymnasium wraps an ``rgb_array`` env in its ``HumanRendering``, which
    needs pygame.
    """
    return VineNav3DEnv(**kwargs)


__all__ = ["NO_HUMAN_MODE", "VineNav3DEnv", "make_vine_nav3d"]
