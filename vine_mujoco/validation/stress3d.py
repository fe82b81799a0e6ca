"""The spatial vine under random actions among random 3D obstacles: ``vine-mujoco stress --3d``.

Random-action episodes of ``vine_mujoco/VineNav3D-v0`` (:class:`~vine_mujoco.envs.nav3d.
VineNav3DEnv`, the MuJoCo backend, 18 discrete actions drawn uniformly) among ``K``
random spheres, vertical posts and turned boxes (each obstacle's kind drawn uniformly;
:func:`~vine_mujoco.core.scenes3d.sample_scene3d` with :data:`STRESS_SCENE3D`: radii
0.2-0.5 m, post axes 1-3 m, box half-sizes 0.1-0.5 m, centres x in [0.6, 4], y in
[-3, 3], z in [-1.5, 1.5], clear of the base and of the straight start vine, overlaps
allowed). After every control step the planar counters of
:mod:`vine_mujoco.validation.stress`, in 3D:

* ``worst_penetration_m``: the deepest a collision point (segment ends, and chord
  points of long segments) lies inside a safe zone (``r_r`` from a surface, Eq. 4);
* ``unconverged_settles``, ``nonfinite_steps``, ``mujoco_warnings``, ``blocked_steps``;
* ``jumps``, ``releases``, ``snaps``: a step whose tip moved beyond the free arc's bound
  (:func:`~vine_mujoco.validation.stress.allowed_tip_move` with ``|dk|``, the curvature
  vector's change) is a release when it ends on its free arc clear of every obstacle
  (:func:`released3d`), a snap when it survives a re-run in
  :data:`~vine_mujoco.validation.stress.SNAP_PIECES` sub-steps (:func:`fold_snap3d`),
  else a jump;
* ``pass_throughs``: a segment end's straight path between two steps through a safe zone
  beyond its sagitta (:func:`~vine_mujoco.validation.passes.passed_through3d`);
* ``chord_crossings``: steps after which a segment chord enters an obstacle's body;
* ``knife_edges``: :func:`~vine_mujoco.validation.agreement.knife_edge3d`;

and, new in 3D, ``steps_in_contact`` (steps ending with a contact). The report's
``beyond_bound`` lists every step beyond the bound (``episode``, ``step``, ``move_m``,
``bound_m``, ``verdict``). Keys that cannot exist yet are null: ``tip_disagreement_m``,
``episodes_parted`` and ``parted`` (no 3D analytic backend), ``walls`` (no walls in 3D:
boxes are among the obstacles).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from vine_mujoco.config.checks import check_int_at_least, check_int_in
from vine_mujoco.config.physical import SimConfig, VineConfig
from vine_mujoco.config.scene3d import RandomScene3D
from vine_mujoco.config.task3d import Nav3DConfig
from vine_mujoco.core.geometry3d import (
    pack_obstacles,
    path_clearances,
    signed_distances,
    swept_depth3d,
)
from vine_mujoco.core.growth import CONTACT_TOL
from vine_mujoco.core.scenes3d import sample_scene3d, start_line
from vine_mujoco.envs.episodes import run_episode
from vine_mujoco.envs.nav3d import VineNav3DEnv
from vine_mujoco.envs.spaces3d import ACTIONS3D, action_deltas3d, check_action3d
from vine_mujoco.physics.sim3d import VineState3D
from vine_mujoco.reference.kinematics3d import arc_points
from vine_mujoco.validation.agreement import knife_edge3d
from vine_mujoco.validation.passes import passed_through3d
from vine_mujoco.validation.stress import (
    EPISODE_STEPS,
    RADIUS,
    RELEASE_TOL,
    SNAP_PIECES,
    allowed_tip_move,
    empty_counters,
)

STRESS_SCENE3D = RandomScene3D(
    spheres=(0, 0),
    posts=(0, 0),
    boxes=(0, 0),
    radius=RADIUS,
    post_height=(1.0, 3.0),
    half_size=(0.1, 0.5),
    x_range=(0.6, 4.0),
    y_range=(-2.0, 2.0),
    z_range=(-1.0, 1.0),
    start_clearance=0.05,
    passage=0.0,
)
"""The 3D stress scenes' ranges (the counts are set per episode); obstacles may overlap."""
GOAL3D = (9.0, 9.0, 0.0)
"""A goal no episode reaches (m, world)."""


def random_obstacles3d(rng: np.random.Generator, k: int, s0: float, robot_radius: float) -> list:
    """``k`` obstacles of uniformly drawn kinds, clear of the base and the start vine ``s0``."""
    n = [int(c) for c in np.bincount(rng.integers(3, size=k), minlength=3)]
    spec = replace(STRESS_SCENE3D, spheres=(n[0],) * 2, posts=(n[1],) * 2, boxes=(n[2],) * 2)
    return list(sample_scene3d(spec, rng, start_line(s0), robot_radius).obstacles)


class _Scene:
    """One episode's obstacles, packed, with the vine's radius and length scale."""

    def __init__(self, obstacles: list, vine: VineConfig) -> None:
        self.obstacles = tuple(obstacles)
        self.rows = pack_obstacles(self.obstacles)
        self.rr, self.scale, self.mu = vine.robot_radius, vine.length_scale, vine.tip_friction

    def gaps(self, points: np.ndarray) -> np.ndarray:
        """Clearances (K, M) of ``points`` from the safe zones (m)."""
        return signed_distances(np.ascontiguousarray(points), self.rows) - self.rr

    def touching(self, tip: np.ndarray) -> bool:
        """Whether ``tip`` lies within ``CONTACT_TOL`` (times the scale) of a safe zone."""
        return (
            bool(self.obstacles) and float(self.gaps(tip[None]).min()) <= CONTACT_TOL * self.scale
        )

    def beyond(self, p0: np.ndarray, p1: np.ndarray, grown: float, dk: float, length: float,
               blocked: bool) -> tuple[float, float]:  # fmt: skip
        """The tip's move from ``p0`` to ``p1`` and its bound (m; ``allowed_tip_move``)."""
        touched = blocked or self.touching(p0[-1]) or self.touching(p1[-1])
        bound = allowed_tip_move(grown, dk, length, touched, self.mu, self.scale)
        return float(np.linalg.norm(p1[-1] - p0[-1])), bound


def released3d(
    points: np.ndarray, length: float, k: tuple, env: VineNav3DEnv, scene: _Scene
) -> bool:
    """Whether the vine ``points`` rests on its free arc, clear of every obstacle.

    :func:`vine_mujoco.validation.stress.released` in 3D: every segment end farther than
    ``CONTACT_TOL`` from every safe zone and the tip within ``RELEASE_TOL`` of the free
    arc's (Eq. 2 from the base pose), both times the length scale.
    """
    if scene.obstacles and float(scene.gaps(points).min()) <= CONTACT_TOL * scene.scale:
        return False
    base = env.config.base
    free = base.position + base.rotation @ arc_points(length, k)
    return float(np.linalg.norm(points[-1] - free)) <= RELEASE_TOL * scene.scale


def _make_env(obstacles: list, vine: VineConfig, sim: SimConfig) -> VineNav3DEnv:
    return VineNav3DEnv(obstacles=tuple(obstacles), goal=GOAL3D, vine=vine, sim=sim)


FOLLOW_TOL = 2e-3
"""A step beyond the bound whose re-run in sub-steps ends within this of it (m, times the
length scale) followed its equilibrium path (a ``swing`` when no sub-step is beyond its own
bound)."""


@dataclass(frozen=True)
class Snapshot:
    """The env's state before a step: the sim's, its solver warm start, and the length grown."""

    state: VineState3D
    warmstart: np.ndarray
    s: float


def snapshot(env: VineNav3DEnv) -> Snapshot:
    """The state :func:`sub_stepped3d` restarts a step from."""
    return Snapshot(env.sim.get_state(), env.sim.data.qacc_warmstart.copy(), env._s)


def _restore(env: VineNav3DEnv, before: Snapshot, action: int) -> tuple[float, tuple]:
    """Put the sim back to ``before``; the ``(ds, dk)`` that ``action`` asks of it there."""
    sim = env.sim
    sim.set_state(before.state)
    sim.data.qacc_warmstart[:] = before.warmstart
    a = check_action3d(action, False)
    return action_deltas3d(env.config, a, before.s, sim.target_curvature)


def _logged_step(env: VineNav3DEnv, ds: float, dk: tuple, scene: _Scene) -> tuple[object, bool]:
    """``sim.step(ds, dk)``, and whether its settles passed a collision point through an obstacle.

    The step runs with the sim's ``substep_log`` on; each MuJoCo substep's straight paths
    of the collision points (consecutive logged states of the same points) are checked as
    ``pass_throughs`` checks a step's (:func:`~vine_mujoco.core.geometry3d.swept_depth3d`
    over 1 mm times the length scale). These are the paths the vine took: the straight
    path of a segment end over a whole step can cut a corner that the settle went round.
    """
    sim = env.sim
    sim.substep_log = []
    try:
        step = sim.step(ds, dk)
        log = sim.substep_log
    finally:
        sim.substep_log = None
    tol = 1e-3 * scene.scale
    through = any(
        a.shape == b.shape and swept_depth3d(a, b, scene.obstacles, scene.rr) > tol
        for a, b in zip(log[:-1], log[1:], strict=True)
    )
    return step, through


def settled_through(env: VineNav3DEnv, before: Snapshot, action: int, scene: _Scene) -> bool:
    """Whether a step (``action`` from ``before``) passed through an obstacle in its settles.

    The step is redone with its substeps logged (:func:`_logged_step`).
    """
    ds, dk = _restore(env, before, action)
    return _logged_step(env, ds, dk, scene)[1]


def sub_stepped3d(
    env: VineNav3DEnv, before: Snapshot, action: int, scene: _Scene
) -> tuple[bool, bool, np.ndarray, np.ndarray]:
    """A step (``action`` from the state ``before``) re-run in ``SNAP_PIECES`` equal sub-steps.

    The sim is set to ``before`` (the state, the warm start) and the step's growth and
    steering (:func:`~vine_mujoco.envs.spaces3d.action_deltas3d`) are applied to it in
    equal sub-steps; the sim is left where they end.

    Returns:
        ``(jumped, passed, start, end)``: whether a sub-step moved the tip beyond its own
        bound, whether one's settles passed through an obstacle (:func:`_logged_step`; the
        run stops there), and the tip before the step and after the sub-steps.
    """
    ds, dk = _restore(env, before, action)
    ds, dk = ds / SNAP_PIECES, (dk[0] / SNAP_PIECES, dk[1] / SNAP_PIECES)
    sim = env.sim
    dk_norm = math.hypot(*dk)
    start, p1, jumped = sim.tip(), sim.points(), False
    for _ in range(SNAP_PIECES):
        p0 = p1
        step, through = _logged_step(env, ds, dk, scene)
        p1 = sim.points()
        if through:
            return jumped, True, start, p1[-1]
        move, bound = scene.beyond(p0, p1, step.grown, dk_norm, sim.length, step.blocked)
        jumped |= move > bound
    return jumped, False, start, p1[-1]


def verdict3d(
    sub: tuple[bool, bool, np.ndarray, np.ndarray], tip: np.ndarray, scale: float = 1.0
) -> str:
    """A step beyond the jump bound judged by its re-run in sub-steps (:func:`sub_stepped3d`).

    ``tip``: where the step itself ended. ``"jump"`` when a sub-step passes through an
    obstacle; ``"snap"`` (the planar :func:`~vine_mujoco.validation.stress.fold_snap`) when
    a sub-step moves beyond its own bound and the sub-steps end nearer ``tip`` than the
    start; ``"swing"`` when none does and they end within :data:`FOLLOW_TOL` of ``tip``
    (the equilibrium path is continuous but swings the tip farther than the free arc's
    bound: a frictionless contact's soft direction, e.g. the body rolling round a sphere
    near its axis); else ``"jump"``.
    """
    jumped, passed, start, end = sub
    if passed:
        return "jump"
    gap = float(np.linalg.norm(end - tip))
    if jumped:
        return "snap" if gap < float(np.linalg.norm(end - start)) else "jump"
    return "swing" if gap <= FOLLOW_TOL * scale else "jump"


def _episode(
    env: VineNav3DEnv, actions: list[int], seed: int, scene: _Scene, rec: dict
) -> tuple[list, list, list]:
    """Run ``actions`` through the episode loop, counting into ``rec``.

    Returns ``(snapshots, beyond, crossed)``: the state before each step, ``(step, move,
    bound, tip, released)`` of every step beyond the jump bound, and ``(step, tip)`` of
    every step whose straight paths pass through an obstacle.
    """
    queue = iter(actions)
    last: list = []  # (segment ends, length, target curvature) after the previous step
    snaps: list[Snapshot] = []
    beyond: list = []
    crossed: list = []
    broken = [False]

    def check(env: VineNav3DEnv, info: dict) -> None:
        sim = env.sim
        pts = sim.points()
        now = (pts, sim.length, sim.target_curvature)
        if last:
            t = len(snaps) - 1
            _count(env, info, now, last[0], t, scene, rec, beyond, crossed, broken)
            last[0] = now
        else:  # the reset
            last.append(now)
        snaps.append(snapshot(env))

    run_episode(
        env,
        lambda obs, env: next(queue),
        None,
        seed,
        len(actions),
        on_step=check,
        stop=lambda env, info: broken[0] or env.sim.length >= env.config.s_max,
    )
    rec["mujoco_warnings"] += sum(int(w.number) for w in env.sim.data.warning)
    return snaps, beyond, crossed


def _count(env, info, now, before, t, scene, rec, beyond, crossed, broken) -> None:  # noqa: PLR0913
    """Count step ``t`` (ending in ``now``, from ``before``) into ``rec``."""
    sim, (pts, length, k) = env.sim, now
    rec["steps"] += 1
    if not (np.all(np.isfinite(pts)) and np.isfinite(info["distance"])):
        rec["nonfinite_steps"] += 1
        broken[0] = True
        return
    rec["worst_penetration_m"] = max(rec["worst_penetration_m"], sim.penetration())
    rec["unconverged_settles"] += not info["settled"]
    rec["blocked_steps"] += bool(info["blocked"])
    rec["steps_in_contact"] += bool(info["contacts"])
    touch, stall = knife_edge3d(pts[-1], sim.push_heading(), scene.obstacles, scene.rr, scene.mu)
    rec["knife_edges"]["contact"] += touch
    rec["knife_edges"]["stall"] += stall
    p0, s0, k0 = before
    dk = math.hypot(k[0] - k0[0], k[1] - k0[1])
    move, bound = scene.beyond(p0, pts, length - s0, dk, length, info["blocked"])
    if move > bound:
        beyond.append((t, move, bound, pts[-1].copy(), released3d(pts, length, k, env, scene)))
    if passed_through3d(p0, s0, pts, length, scene.obstacles, scene.rr, scene.scale):
        crossed.append((t, pts[-1].copy()))
    if scene.obstacles:
        chords = path_clearances(pts[:-1], pts[1:], scene.obstacles)
        rec["chord_crossings"] += bool(chords.min() < 0.0)


def _judge(env, actions, snaps, beyond, crossed, scene, rec, ep) -> list[dict]:  # noqa: PLR0913
    """Re-run the steps beyond the bound and those through obstacles in sub-steps; count."""
    subs: dict[int, tuple] = {}

    def sub(t: int) -> tuple:
        if t not in subs:
            subs[t] = sub_stepped3d(env, snaps[t], actions[t], scene)
        return subs[t]

    listed = []
    for t, move, bound, tip, free in beyond:
        verdict = "release" if free else verdict3d(sub(t), tip, scene.scale)
        rec[verdict + "s"] += 1
        listed.append(
            {"episode": ep, "step": t, "move_m": move, "bound_m": bound, "verdict": verdict}
        )
    for t, _ in crossed:
        rec["straight_pass_throughs"] += 1
        through = settled_through(env, snaps[t], actions[t], scene)
        rec["pass_throughs"] += through
        verdict = "pass_through" if through else "round"
        listed.append({"episode": ep, "step": t, "verdict": verdict})
    return listed


def run_stress3d(
    episodes: int = 10,
    obstacles: int | tuple[int, int] = 3,
    seed: int = 0,
    progress: bool = True,
    sim: SimConfig | None = None,
    vine: VineConfig | None = None,
) -> dict[str, Any]:
    """The ``vine-mujoco stress --3d`` report (see the module docstring).

    Args:
        episodes: Random-action episodes (>= 1), of at most 100 steps each (an episode
            ends early at ``s_max``).
        obstacles: Random 3D obstacles per episode, in [0, 12], or ``(lo, hi)``: each
            episode draws its count uniformly in [lo, hi] first, then each one's kind.
        seed: Seeds the obstacles and the actions; episode ``i`` resets with ``seed + i``.
        progress: Show a progress bar.
        sim: The MuJoCo numerical settings (default ``SimConfig()``).
        vine: The vine (default ``VineConfig()``).

    Returns:
        ``{"mujoco": {...counters}, "tip_disagreement_m": None, "episodes_parted": None,
        "parted": None, "beyond_bound": [...], "episodes", "seed", "obstacles",
        "walls": None, "self_contact": False, "dimension": 3}`` (and ``segment_length``,
        ``robot_radius`` with ``vine``).

    Raises:
        ValueError: One line, for a bad argument (before any episode runs).
    """
    check_int_at_least("episodes", episodes, 1)
    if isinstance(obstacles, tuple):
        lo = check_int_in("obstacles (low)", obstacles[0], 0, 12)
        hi = check_int_in("obstacles (high)", obstacles[1], lo, 12)
    else:
        lo = hi = check_int_in("obstacles", obstacles, 0, 12)
    check_int_at_least("seed", seed, 0)
    sim = sim if sim is not None else SimConfig()
    the_vine = vine if vine is not None else VineConfig()
    s0 = Nav3DConfig().s0
    rng = np.random.default_rng(seed)
    rec: dict[str, Any] = {**empty_counters(), "swings": 0, "straight_pass_throughs": 0}
    rec["steps_in_contact"] = 0
    listed: list[dict[str, Any]] = []
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=episodes, desc="stress --3d", unit="episode", leave=False)
    for ep in range(episodes):
        k = lo if lo == hi else int(rng.integers(lo, hi + 1))
        obs = random_obstacles3d(rng, k, s0, the_vine.robot_radius)
        actions = [int(a) for a in rng.integers(len(ACTIONS3D), size=EPISODE_STEPS)]
        scene = _Scene(obs, the_vine)
        env = _make_env(obs, the_vine, sim)
        snaps, beyond, crossed = _episode(env, actions, seed + ep, scene, rec)
        listed += _judge(env, actions, snaps, beyond, crossed, scene, rec, ep)
        env.close()
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    report: dict[str, Any] = {
        "mujoco": rec,
        "tip_disagreement_m": None,
        "episodes_parted": None,
        "parted": None,
        "beyond_bound": listed,
        "episodes": episodes,
        "seed": seed,
        "obstacles": lo if lo == hi else [lo, hi],
        "walls": None,
        "self_contact": False,
        "dimension": 3,
    }
    if vine is not None:
        report["segment_length"] = vine.segment_length
        report["robot_radius"] = vine.robot_radius
    return report
