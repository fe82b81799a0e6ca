"""The physics under random actions among random obstacles: ``vine-mujoco stress``.

Random-action episodes among ``K`` random circles (and ``W`` random walls), the same
action sequence on both
backends; after every control step the checks of the physics' invariants are recorded:

* ``worst_penetration_m``: the deepest any segment end lies inside an obstacle's safe
  circle (radius ``r_o + r_r``, the paper's Eq. 4), over every step (0 when none does);
* ``unconverged_settles``: steps whose settle did not converge (``info["settled"]``);
* ``nonfinite_steps``: steps with a NaN or infinite observation or segment end;
* ``mujoco_warnings``: MuJoCo warnings raised (MuJoCo backend);
* ``jumps``: steps whose tip moved more than the step allows (:func:`allowed_tip_move`):
  the growth ``ds`` (``ds / sin(atan(mu))`` when the tip slid on an obstacle) plus the
  swing of a curvature change over the body, ``|dkappa| s^2 / 2``, plus 1 cm; unless
  the step ends on the vine's free arc, clear of every obstacle (:func:`released`), or
  is a snap at a fold of the equilibrium path (:func:`fold_snap`);
* ``releases``: the steps beyond that bound that end on the free arc (a snap off an
  obstacle at a fold of the equilibrium path, the stored bending let go);
* ``snaps``: the other steps beyond that bound whose move survives being re-run in
  :data:`SNAP_PIECES` sub-steps (:func:`fold_snap`): the vine snaps from one contact
  configuration to another at a fold, the same move in one sub-step as in the whole
  step, through no obstacle;
* ``pass_throughs``: steps in which a segment end's straight path from the previous
  step passed through an obstacle (:func:`vine_mujoco.core.zones.swept_depth` over
  1 mm; ends compared at the same arc positions of the shorter vine);
* ``chord_crossings``: steps after which a segment chord (from one segment end to the
  next, the base first) enters an obstacle's body: comes nearer its centre line than its
  radius or half-thickness (:func:`vine_mujoco.core.zones.chord_crossings`; the ends
  form of Eq. 4 keeps the segment ends out of the safe zones, which holds every chord
  out of the bodies when segments are no longer than ``2 r_r``, as by default, and adds
  points inside longer chords, :func:`vine_mujoco.core.zones.chord_points`);
* ``blocked_steps``: steps whose growth was cut short (``info["blocked"]``);
* ``knife_edges``: steps after which the tip sits on a knife edge of the growth rule's
  next decision (:func:`~vine_mujoco.validation.agreement.knife_edge`): ``contact``, its
  gap within 0.2 mm of ``CONTACT_TOL``; ``stall``, its push within 0.5 degrees of the
  friction cone's boundary;

and across the backends ``tip_disagreement_m`` (``p50``, ``p99``, ``max`` over the steps
both ran) and ``episodes_parted``: the share of episodes whose tips are more than
5 cm apart at any step both ran, with ``parted`` listing them
(``episode``, the first such ``step``, the largest ``gap_m``). Obstacles are drawn
with radii in [0.2, 0.5] m, centres in x in [0.6, 4], y in [-3.5, 3.5], clear of the
base and of the start vine (the straight first metre plus the robot radius); walls
with lengths in [0.5, 2] m, half-thicknesses in [0.03, 0.1] m, centres in the same
region and any direction, clear of the same. The targets are in ``docs/physics.md``.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from vine_mujoco.config.checks import check_int_at_least, check_int_in
from vine_mujoco.config.physical import (
    BACKENDS,
    SimConfig,
    VineConfig,
    check_backend,
)
from vine_mujoco.config.scene import RandomScene
from vine_mujoco.config.task import NavConfig
from vine_mujoco.core.geometry import axis_distance, deepest
from vine_mujoco.core.growth import CONTACT_TOL
from vine_mujoco.core.growth3d import tip_move_bound
from vine_mujoco.core.scenes import sample_scene
from vine_mujoco.core.zones import SELF_SKIP, chord_crossings, safe_zones, self_depth
from vine_mujoco.envs.episodes import run_episode
from vine_mujoco.envs.make import make_env
from vine_mujoco.envs.nav import VineNavEnv
from vine_mujoco.reference.kinematics import planar_tip
from vine_mujoco.validation.agreement import knife_edge, parting
from vine_mujoco.validation.passes import passed_through
from vine_mujoco.validation.passes import self_crossed as self_crossed  # its old home

RADIUS = (0.2, 0.5)
"""Obstacle radii (m)."""
CENTRE_X = (0.6, 4.0)
"""Obstacle centres, x (m)."""
CENTRE_Y = (-3.5, 3.5)
"""Obstacle centres, y (m)."""
WALL_LENGTH = (0.5, 2.0)
"""Wall lengths (m); centres as the circles', directions uniform."""
WALL_HALF_THICKNESS = (0.03, 0.1)
"""Wall half-thicknesses (m)."""
EPISODE_STEPS = 100
"""Steps per episode (the registered env's limit)."""
SNAP_PIECES = 64
"""Sub-steps a step beyond the jump bound is re-run in (:func:`fold_snap`)."""
RELEASE_TOL = 2e-3
"""A vine whose tip lies within this of its free arc's tip (m) rests on its free arc
(MuJoCo's free tip is within about 1 mm of Eq. 2, ``vine-mujoco fidelity``)."""


STRESS_SCENE = RandomScene(
    radius=RADIUS,
    wall_length=WALL_LENGTH,
    half_thickness=WALL_HALF_THICKNESS,
    x_range=CENTRE_X,
    y_range=CENTRE_Y,
    start_clearance=0.05,
    passage=0.0,
)
"""The stress test's scenes: obstacles may overlap and leave gaps narrower than the vine."""


def random_obstacles(rng: np.random.Generator, k: int, s0: float, robot_radius: float) -> list:
    """``k`` circles clear of the base and of the straight start vine of length ``s0``."""
    start = np.array([[0.0, 0.0], [s0, 0.0]])
    return list(sample_scene(STRESS_SCENE, rng, start, robot_radius, circles=k, walls=0).obstacles)


def random_walls(rng: np.random.Generator, k: int, s0: float, robot_radius: float) -> list:
    """``k`` walls clear of the base and of the straight start vine of length ``s0``."""
    start = np.array([[0.0, 0.0], [s0, 0.0]])
    return list(sample_scene(STRESS_SCENE, rng, start, robot_radius, circles=0, walls=k).obstacles)


def allowed_tip_move(
    ds: float, dkappa: float, length: float, touched: bool, mu: float, scale: float = 1.0
) -> float:
    """The most a control step may move the tip (m) before it counts as a jump.

    The free arc's bound, the growth ``ds`` plus the swing of a curvature change over
    the body ``|dkappa| s^2 / 2``, plus 1 cm times ``scale`` (the vine's
    ``VineConfig.length_scale``). A tip sliding on an obstacle it meets at
    theta from the normal moves about ``ds / sin(theta)`` along the surface, and the
    growth rule stalls it at ``sin(theta) <= sin(atan(mu))``
    (:func:`vine_mujoco.core.sliding.stalled`): on a step whose tip touched an obstacle
    (before or after it, or blocked) the growth term is ``ds / sin(atan(mu))``
    (``mu`` = ``VineConfig.tip_friction``).
    """
    return tip_move_bound(ds, dkappa, length, touched, mu, scale)


def released(points: np.ndarray, length: float, kappa: float, circles: tuple) -> bool:
    """Whether the vine ``points`` rests on its free arc, clear of every obstacle.

    A step that ends so after a large tip move is a release (a snap off a fold of the
    equilibrium path: the stored bending lets go), not a jump: the free arc is the
    global minimum of the strain energy, and the swept check (``pass_throughs``) judges
    the way there. Free: every segment end farther than ``CONTACT_TOL`` from every safe
    circle, the tip within :data:`RELEASE_TOL` of the free arc's (Eq. 2); both times the
    vine's declared length scale (``circles``: ``(axes, reach, robot radius, length
    scale)``).
    """
    axes, reach, _, scale = circles
    if axes.shape[0] and -deepest(points, axes, reach) <= CONTACT_TOL * scale:
        return False
    return float(np.hypot(*(points[-1] - planar_tip(length, kappa)))) <= RELEASE_TOL * scale


def sub_stepped(
    config: NavConfig, actions: list[int], seed: int, t: int, circles: tuple
) -> tuple[bool, bool, np.ndarray, np.ndarray]:
    """Step ``t`` of an episode re-run in :data:`SNAP_PIECES` equal sub-steps.

    The episode is replayed (the same config, reset seed and actions) to just before the
    step; its growth and steering are then applied in equal sub-steps.

    Returns:
        ``(jumped, passed, start, end)``: whether a sub-step moved the tip beyond its
        own bound (:func:`allowed_tip_move`), whether one passed through an obstacle
        (the swept check of ``pass_throughs``; the run stops there), and the tip before
        the step and after the sub-steps.
    """
    env = make_env(config)
    try:
        env.reset(seed=seed)
        for a in actions[:t]:
            env.step(a)
        ds, dk = env._action_deltas(env._check_action(actions[t]))
        ds, dk = ds / SNAP_PIECES, dk / SNAP_PIECES
        backend, length, start = env._backend, env.length, env.backbone()[-1]
        selfc = config.self_contact
        jumped, p1 = False, env.backbone()
        for _ in range(SNAP_PIECES):
            p0, s0 = p1, length
            length += backend.step(ds, dk)
            p1 = env.backbone()
            if passed_through(p0, s0, p1, length, circles, selfc):
                return jumped, True, start, p1[-1]
            jumped |= _beyond_bound(
                p0, p1, length - s0, dk, length, backend.blocked, config, circles
            )
        return jumped, False, start, p1[-1]
    finally:
        env.close()


def fold_snap(
    config: NavConfig, actions: list[int], seed: int, t: int, tip: np.ndarray, circles: tuple
) -> bool:
    """Whether step ``t`` of an episode, beyond the jump bound, is a snap at a fold.

    Where the equilibrium path is continuous, the step's move spreads over the
    :data:`SNAP_PIECES` sub-steps of :func:`sub_stepped` (a numerical jump to another
    local minimum, across an obstacle or not, does not survive steps 64 times shorter).
    At a fold it does not: the vine snaps from one contact configuration to another
    within one sub-step. A snap: a sub-step beyond its own bound, none through an
    obstacle, and the end nearer ``tip``, where the step itself ended, than where it
    started (the same snap). (The two ends are not the same: past a fold the
    equilibrium depends on the path, and the sub-steps follow the quasi-static one; 2.5
    and 5 cm apart, on both backends alike, for the 0.38 and 0.29 m snaps of ``vine-mujoco
    stress --episodes 1000 --obstacles 1-6 --seed 11``.)
    """
    jumped, passed, start, end = sub_stepped(config, actions, seed, t, circles)
    gap = float(np.hypot(*(end - tip)))
    return jumped and not passed and gap < float(np.hypot(*(end - start)))


def _beyond_bound(
    p0: np.ndarray,
    p1: np.ndarray,
    grown: float,
    dkappa: float,
    length: float,
    blocked: bool,
    config: NavConfig,
    circles: tuple,
) -> bool:
    """Whether the tip's move from ``p0`` to ``p1`` exceeds :func:`allowed_tip_move`.

    The slide's allowance applies when the growth was ``blocked`` or the tip touched an
    obstacle (or, with self-contact, its own body) before or after the step.
    """
    selfc, vine = config.self_contact, config.vine
    touched = blocked or _touching(p0, circles, selfc) or _touching(p1, circles, selfc)
    bound = allowed_tip_move(
        grown, abs(dkappa), length, touched, vine.tip_friction, vine.length_scale
    )
    return float(np.hypot(*(p1[-1] - p0[-1]))) > bound


def _touching(points: np.ndarray, circles: tuple, self_contact: bool = False) -> bool:
    """Whether the tip (``points[-1]``) lies within ``CONTACT_TOL`` of a safe circle.

    With ``self_contact``, or of its own body's (the base and the ends ``SELF_SKIP`` or
    more back, ``2 r_r``). ``CONTACT_TOL`` times the vine's declared length scale.
    """
    axes, reach, rr, scale = circles
    tol = CONTACT_TOL * scale
    tip = points[-1]
    if self_contact and points.shape[0] > SELF_SKIP:
        body = points[: points.shape[0] - SELF_SKIP]
        if float(np.min(np.hypot(*(body - tip).T))) - 2.0 * rr <= tol:
            return True
    if axes.shape[0] == 0:
        return False
    gap = axis_distance(tip[None, :], axes)[0] - reach
    return bool(gap.min() <= tol)


def _penetration(
    points: np.ndarray, obstacles: list, robot_radius: float, self_contact: bool = False
) -> float:
    worst = max(0.0, self_depth(points, robot_radius)) if self_contact else 0.0
    if obstacles:
        worst = max(worst, deepest(points, *safe_zones(obstacles, robot_radius)))
    return worst


def _episode(
    env: VineNavEnv, actions: list[int], seed: int, obstacles: list, rr: float, rec: dict
) -> list:
    """Run ``actions`` through the episode loop, counting into ``rec``; the tips, per step."""
    queue = iter(actions)
    circles = (*safe_zones(obstacles, rr), rr, env.config.vine.length_scale)
    bodies = np.array([o.radius for o in obstacles], dtype=float)  # the bodies' radii
    tips: list = []
    last: list = []  # (segment ends, length, target curvature) after the previous step
    beyond: list = []  # (step index, tip) of the steps beyond the jump bound, not releases
    broken = [False]

    def check(env: VineNavEnv, info: dict) -> None:
        pts = env.backbone()
        now = (pts, env.length, env.target_curvature)
        if not last:  # the reset
            last.append(now)
            return
        rec["steps"] += 1
        if not (np.all(np.isfinite(pts)) and np.isfinite(info["distance"])):
            rec["nonfinite_steps"] += 1
            broken[0] = True
            return
        selfc = env.config.self_contact
        rec["worst_penetration_m"] = max(
            rec["worst_penetration_m"], _penetration(pts, obstacles, rr, selfc)
        )
        rec["unconverged_settles"] += not info["settled"]
        rec["blocked_steps"] += bool(info["blocked"])
        touch, stall = knife_edge(
            pts[-1], env._backend.heading(), circles, env.config.vine.tip_friction
        )
        rec["knife_edges"]["contact"] += touch
        rec["knife_edges"]["stall"] += stall
        prev_pts, prev_s, prev_k = last[0]
        dk = env.target_curvature - prev_k
        if _beyond_bound(
            prev_pts, pts, env.length - prev_s, dk, env.length, info["blocked"], env.config, circles
        ):
            if released(pts, env.length, env.target_curvature, circles):
                rec["releases"] += 1
            else:
                beyond.append((len(tips), pts[-1].copy()))  # this step's index
        rec["pass_throughs"] += passed_through(prev_pts, prev_s, pts, env.length, circles, selfc)
        rec["chord_crossings"] += chord_crossings(pts, circles[0], bodies) > 0
        last[0] = now
        tips.append(pts[-1].copy())

    run_episode(
        env,
        lambda obs, env: next(queue),
        None,
        seed,
        len(actions),
        on_step=check,
        stop=lambda env, info: broken[0] or env.length >= env.config.s_max,
    )
    for t, tip in beyond:
        rec["snaps" if fold_snap(env.config, actions, seed, t, tip, circles) else "jumps"] += 1
    if env.config.backend == "mujoco":
        rec["mujoco_warnings"] += sum(env._backend.sim.warnings().values())
    return tips


def episode_draws(
    rng: np.random.Generator,
    episodes: int,
    obstacles: tuple[int, int],
    walls: tuple[int, int],
    s0: float,
    robot_radius: float,
):
    """The stress episodes' scenes and actions, in :func:`run_stress`'s order of draws.

    Yields ``(obstacles, actions)`` per episode: ``obstacles[0]..obstacles[1]`` random
    circles (a count drawn first unless the two are equal), :data:`EPISODE_STEPS` random
    actions, then ``walls[0]..walls[1]`` random walls (drawn last, so that no walls leave
    every other draw as it was).
    """
    (lo, hi), (w_lo, w_hi) = obstacles, walls
    for _ in range(episodes):
        k = lo if lo == hi else int(rng.integers(lo, hi + 1))
        scene = random_obstacles(rng, k, s0, robot_radius)
        actions = [int(a) for a in rng.integers(6, size=EPISODE_STEPS)]
        if w_hi > 0:
            w = w_lo if w_lo == w_hi else int(rng.integers(w_lo, w_hi + 1))
            scene += random_walls(rng, w, s0, robot_radius)
        yield scene, actions


def empty_counters() -> dict[str, Any]:
    """One backend's counters of the stress report, all zero."""
    return {
        "steps": 0,
        "worst_penetration_m": 0.0,
        "unconverged_settles": 0,
        "nonfinite_steps": 0,
        "mujoco_warnings": 0,
        "jumps": 0,
        "releases": 0,
        "snaps": 0,
        "pass_throughs": 0,
        "chord_crossings": 0,
        "blocked_steps": 0,
        "knife_edges": {"contact": 0, "stall": 0},
    }


def run_stress(
    episodes: int = 10,
    obstacles: int | tuple[int, int] = 3,
    seed: int = 0,
    backends: tuple[str, ...] = BACKENDS,
    progress: bool = True,
    sim: SimConfig | None = None,
    self_contact: bool = False,
    walls: int | tuple[int, int] = 0,
    vine: VineConfig | None = None,
) -> dict[str, Any]:
    """The ``vine-mujoco stress`` report (see the module docstring).

    Args:
        episodes: Random-action episodes (>= 1), of at most 100 steps each (an episode
            ends early at ``s_max`` or at the goal).
        obstacles: Random circles per episode, in [0, 12], or ``(lo, hi)``: each episode
            draws its count uniformly in [lo, hi] first.
        seed: Seeds the obstacles, the goals and the actions.
        backends: Which backends run (both for ``tip_disagreement_m``).
        progress: Show a progress bar.
        sim: The MuJoCo backend's numerical settings (default ``SimConfig()``; a tiny
            ``max_substeps`` makes settles fail, to see the counters count).
        self_contact: The vine collides with itself (``NavConfig.self_contact``); its
            ends' overlap (``2 r_r`` less their distance, ends ``SELF_SKIP`` or more
            segments apart) counts in ``worst_penetration_m`` and its paths through
            itself in ``pass_throughs``.
        walls: Random walls per episode, in [0, 12], or ``(lo, hi)`` (drawn after the
            episode's actions, so that ``walls=0`` leaves every other draw as it was).
        vine: The vine (default ``VineConfig()``; its ``max_length`` is the task's
            ``s_max``): longer segments than ``2 r_r``, for example, let chords of the
            ``ends`` form reach past thin walls' ends but for its chord points.

    Returns:
        ``{backend: {...counters}, "tip_disagreement_m": {"p50", "p99", "max"} or None,
        "episodes_parted": share in [0, 1] or None, "parted": [{"episode", "step",
        "gap_m"}] or None, ...}`` (None: one backend ran). ``episode`` counts from 0
        (its reset seed is ``seed + episode``), ``step`` from 0 (the first control step).
    """
    check_int_at_least("episodes", episodes, 1)
    if isinstance(obstacles, tuple):
        lo = check_int_in("obstacles (low)", obstacles[0], 0, 12)
        hi = check_int_in("obstacles (high)", obstacles[1], lo, 12)
    else:
        lo = hi = check_int_in("obstacles", obstacles, 0, 12)
    if isinstance(walls, tuple):
        w_lo = check_int_in("walls (low)", walls[0], 0, 12)
        w_hi = check_int_in("walls (high)", walls[1], w_lo, 12)
    else:
        w_lo = w_hi = check_int_in("walls", walls, 0, 12)
    check_int_at_least("seed", seed, 0)
    backends = tuple(dict.fromkeys(check_backend(b) for b in backends))
    rng = np.random.default_rng(seed)
    report: dict[str, Any] = {b: empty_counters() for b in backends}
    gaps: list[float] = []
    parted: list[dict[str, Any]] = []
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=episodes, desc="stress", unit="episode", leave=False)
    # a goal no episode reaches
    task = NavConfig(
        goal=(9.0, 9.0),
        sim=sim or SimConfig(),
        self_contact=self_contact,
        vine=vine if vine is not None else VineConfig(),
    )
    rr = task.vine.robot_radius
    draws = episode_draws(rng, episodes, (lo, hi), (w_lo, w_hi), task.s0, rr)
    for ep, (obs_list, actions) in enumerate(draws):
        tips: dict[str, list] = {}
        for b in backends:
            env = make_env(replace(task, backend=b, obstacles=tuple(obs_list)))
            tips[b] = _episode(env, actions, seed + ep, obs_list, rr, report[b])
            env.close()
        if len(backends) == 2:
            a_tips, b_tips = tips[backends[0]], tips[backends[1]]
            ep_gaps = [float(np.hypot(*(p - q))) for p, q in zip(a_tips, b_tips, strict=False)]
            gaps += ep_gaps
            apart = parting(ep_gaps)
            if apart is not None:
                parted.append({"episode": ep, "step": apart[0], "gap_m": apart[1]})
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    report["tip_disagreement_m"] = (
        {
            "p50": float(np.percentile(gaps, 50)),
            "p99": float(np.percentile(gaps, 99)),
            "max": float(np.max(gaps)),
        }
        if gaps
        else None
    )
    both = len(backends) == 2
    report["episodes_parted"] = len(parted) / episodes if both else None
    report["parted"] = parted if both else None
    report["episodes"], report["seed"] = episodes, seed
    report["obstacles"] = lo if lo == hi else [lo, hi]
    report["walls"] = w_lo if w_lo == w_hi else [w_lo, w_hi]
    report["self_contact"] = self_contact
    if vine is not None:
        report["segment_length"] = task.vine.segment_length
        report["robot_radius"] = task.vine.robot_radius
    return report
