"""The spatial vine under random actions among random 3D obstacles: ``vine-mujoco stress --3d``.

Random-action episodes of ``vine_mujoco/VineNav3D-v0`` (:class:`~vine_mujoco.envs.nav3d.
VineNav3DEnv`, the MuJoCo backend, 18 discrete actions drawn uniformly) among ``K``
random spheres, vertical posts and turned boxes (each obstacle's kind drawn uniformly;
:func:`~vine_mujoco.core.scenes3d.sample_scene3d` with :data:`STRESS_SCENE3D`: radii
0.2-0.5 m, post axes 1-3 m, box half-sizes 0.1-0.5 m, centres x in [0.6, 4], y in
[-2, 2], z in [-1, 1], clear of the base and of the straight start vine, overlaps
allowed). After every control step the planar counters of
:mod:`vine_mujoco.validation.stress`, in 3D:

* ``worst_penetration_m``: the deepest a collision point (segment ends, and chord
  points of long segments) lies inside a safe zone (``r_r`` from a surface, Eq. 4);
* ``unconverged_settles``, ``nonfinite_steps``, ``mujoco_warnings``, ``blocked_steps``;
* ``releases``, ``snaps``, ``swings``, ``jumps``: a step whose tip moved beyond the free
  arc's bound (:func:`~vine_mujoco.validation.stress.allowed_tip_move` with ``|dk|``, the
  curvature vector's change) is a release when it ends on its free arc clear of every
  obstacle (:func:`~vine_mujoco.validation.substeps3d.released3d`); else it is re-run in
  :data:`~vine_mujoco.validation.stress.SNAP_PIECES` sub-steps and judged by
  :func:`~vine_mujoco.validation.substeps3d.verdict3d` (a snap at a fold, a swing along
  a steep but continuous equilibrium path, or a jump);
* ``pass_throughs``: steps whose settles passed a collision point through an obstacle
  (:func:`~vine_mujoco.validation.substeps3d.settled_through`, on the MuJoCo substeps),
  among the ``straight_pass_throughs``: steps whose segment ends' straight paths from
  the previous step pass through a safe zone beyond their sagitta
  (:func:`~vine_mujoco.validation.passes.passed_through3d`, the planar check);
* ``chord_crossings``: steps after which a segment chord enters an obstacle's body;
* ``knife_edges``: :func:`~vine_mujoco.validation.agreement.knife_edge3d`;

and, new in 3D, ``steps_in_contact`` (steps ending with a contact). The report's
``beyond_bound`` lists every judged step (``episode``, ``step``, for moves ``move_m`` and
``bound_m``, and ``verdict``: ``release``, ``snap``, ``swing``, ``jump``; ``round`` or
``pass_through`` for the straight-path crossings). Keys that cannot exist yet are null:
``tip_disagreement_m``, ``episodes_parted`` and ``parted`` (the MuJoCo vine only),
``walls`` (no walls in 3D: boxes are among the obstacles). ``unconverged`` lists the
steps whose settle did not converge (``episode``, ``step``).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np

from vine_mujoco.config.checks import check_int_at_least, check_int_in
from vine_mujoco.config.physical import SimConfig, VineConfig
from vine_mujoco.config.scene3d import RandomScene3D
from vine_mujoco.config.task3d import Nav3DConfig
from vine_mujoco.core.geometry3d import (
    path_clearances,
)
from vine_mujoco.core.scenes3d import sample_scene3d, start_line
from vine_mujoco.envs.episodes import run_episode
from vine_mujoco.envs.nav3d import VineNav3DEnv
from vine_mujoco.envs.spaces3d import ACTIONS3D
from vine_mujoco.validation.agreement import knife_edge3d
from vine_mujoco.validation.passes import passed_through3d
from vine_mujoco.validation.stress import (
    EPISODE_STEPS,
    RADIUS,
    empty_counters,
)
from vine_mujoco.validation.substeps3d import (
    Snapshot,
    StressScene3D,
    released3d,
    settled_through,
    snapshot,
    sub_stepped3d,
    verdict3d,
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


def _make_env(obstacles: list, vine: VineConfig, sim: SimConfig) -> VineNav3DEnv:
    return VineNav3DEnv(obstacles=tuple(obstacles), goal=GOAL3D, vine=vine, sim=sim)


def _episode(
    env: VineNav3DEnv, actions: list[int], seed: int, scene: StressScene3D, rec: dict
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
    rec["mujoco_warnings"] += sum(env.sim.warnings().values())  # every stage used
    return snaps, beyond, crossed


def _count(  # noqa: PLR0913
    env: VineNav3DEnv,
    info: dict,
    now: tuple,
    before: tuple,
    t: int,
    scene: StressScene3D,
    rec: dict,
    beyond: list,
    crossed: list,
    broken: list,
) -> None:
    """Count step ``t`` (ending in ``now``, from ``before``) into ``rec``."""
    sim, (pts, length, k) = env.sim, now
    rec["steps"] += 1
    if not (np.all(np.isfinite(pts)) and np.isfinite(info["distance"])):
        rec["nonfinite_steps"] += 1
        broken[0] = True
        return
    rec["worst_penetration_m"] = max(rec["worst_penetration_m"], sim.penetration())
    if not info["settled"]:
        rec["unconverged_settles"] += 1
        rec.setdefault("_unsettled", []).append(t)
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


def _judge(  # noqa: PLR0913
    env: VineNav3DEnv,
    actions: list[int],
    snaps: list[Snapshot],
    beyond: list,
    crossed: list,
    scene: StressScene3D,
    rec: dict,
    ep: int,
) -> list[dict]:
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
        "parted": None, "beyond_bound": [...], "unconverged": [...], "episodes", "seed",
        "obstacles", "walls": None, "self_contact": False, "dimension": 3}`` (and
        ``segment_length``, ``robot_radius`` with ``vine``).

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
    unsettled: list[dict[str, int]] = []
    listed: list[dict[str, Any]] = []
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=episodes, desc="stress --3d", unit="episode", leave=False)
    for ep in range(episodes):
        k = lo if lo == hi else int(rng.integers(lo, hi + 1))
        obs = random_obstacles3d(rng, k, s0, the_vine.robot_radius)
        actions = [int(a) for a in rng.integers(len(ACTIONS3D), size=EPISODE_STEPS)]
        scene = StressScene3D(obs, the_vine)
        env = _make_env(obs, the_vine, sim)
        snaps, beyond, crossed = _episode(env, actions, seed + ep, scene, rec)
        listed += _judge(env, actions, snaps, beyond, crossed, scene, rec, ep)
        unsettled += [{"episode": ep, "step": t} for t in rec.pop("_unsettled", [])]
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
        "unconverged": unsettled,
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
