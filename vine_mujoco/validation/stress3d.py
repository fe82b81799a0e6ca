"""The spatial vine under random actions among random 3D obstacles: ``vine-mujoco stress --3d``.

Random-action episodes of ``vine_mujoco/VineNav3D-v0`` (:class:`~vine_mujoco.envs.nav3d.
VineNav3DEnv`, its 18 unit-rate actions 0-17 drawn uniformly) among ``K`` random spheres, vertical
posts and turned boxes (each obstacle's kind drawn uniformly;
:func:`~vine_mujoco.core.scenes3d.sample_scene3d` with :data:`STRESS_SCENE3D`: radii
0.2-0.5 m, post axes 1-3 m, box half-sizes 0.1-0.5 m, centres x in [0.6, 4], y in
[-2, 2], z in [-1, 1], clear of the base and of the straight start vine, overlaps
allowed), the same episodes (obstacles, actions, reset seeds) on each backend asked for,
as the planar stress runs them. After every control step the planar counters of
:mod:`vine_mujoco.validation.stress`, in 3D:

* ``worst_penetration_m``: the deepest a collision point (segment ends, and chord
  points of long segments) lies inside a safe zone (``r_r`` from a surface, Eq. 4); with
  self-contact, or how deep two segments of the body 3 or more apart overlap;
* ``unconverged_settles``, ``nonfinite_steps``, ``mujoco_warnings``, ``blocked_steps``;
* ``releases``, ``snaps``, ``swings``, ``jumps``: a step whose tip moved beyond the free
  arc's bound (:func:`~vine_mujoco.validation.stress.allowed_tip_move` with ``|dk|``, the
  curvature vector's change) is a release when it ends on its free arc clear of every
  obstacle (:func:`~vine_mujoco.validation.substeps3d.released3d`); else it is re-run in
  :data:`~vine_mujoco.validation.stress.SNAP_PIECES` sub-steps and judged by
  :func:`~vine_mujoco.validation.substeps3d.verdict3d` (a snap at a fold, a swing along
  a steep but continuous equilibrium path, or a jump);
* ``pass_throughs``: steps whose settles passed a collision point through an obstacle
  (:func:`~vine_mujoco.validation.substeps3d.settled_through`, on the MuJoCo substeps;
  with self-contact also two segments through each other), among the
  ``straight_pass_throughs``: steps whose segment ends' straight paths from the previous
  step pass through a safe zone beyond their sagitta
  (:func:`~vine_mujoco.validation.passes.passed_through3d`, the planar check; with
  self-contact also :func:`~vine_mujoco.validation.passes.self_passed3d`);
* ``chord_crossings``: steps after which a segment chord enters an obstacle's body;
* ``knife_edges``: :func:`~vine_mujoco.validation.agreement.knife_edge3d`;

and, new in 3D, ``steps_in_contact`` (steps ending with a contact; with self-contact
also ``steps_in_self_contact``, those ending with one of the body's). The sub-step and
substep re-runs need the MuJoCo settle's log, so on the analytic backend ``jumps``,
``snaps``, ``swings``, ``pass_throughs`` and ``mujoco_warnings`` are null and its moves
beyond the bound that are not releases are counted in ``beyond_bound_unjudged``. With
both backends, ``tip_disagreement_m`` (``p50``, ``p99``, ``max`` of the tips' distance
over the steps both ran), ``episodes_parted`` (the share of episodes whose tips part by
more than :data:`~vine_mujoco.validation.agreement.PARTED_GAP` at some step) and
``parted`` (those episodes: ``episode``, the first such ``step``, the largest ``gap_m``),
as the planar stress defines them; null with one backend. The report's ``beyond_bound``
lists every judged step (``episode``, ``step``, for moves ``move_m`` and ``bound_m``,
and ``verdict``: ``release``, ``snap``, ``swing``, ``jump``, ``unjudged`` (analytic);
``round`` or ``pass_through`` for the straight-path crossings; ``backend`` on the
analytic backend's). ``walls`` is null (no walls in 3D: boxes are among the obstacles).
``unconverged`` lists the steps whose settle did not converge (``episode``, ``step``, and
``backend`` on the analytic backend's).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np

from vine_mujoco.config.checks import check_int_at_least, check_int_in
from vine_mujoco.config.physical import SimConfig, VineConfig, check_backend
from vine_mujoco.config.scene3d import RandomScene3D
from vine_mujoco.config.task3d import NO_ANALYTIC_SELF_CONTACT, Nav3DConfig
from vine_mujoco.core.geometry3d import (
    path_clearances,
)
from vine_mujoco.core.scenes3d import sample_scene3d, start_line
from vine_mujoco.envs.episodes import run_episode
from vine_mujoco.envs.nav3d import VineNav3DEnv
from vine_mujoco.envs.spaces3d import N_COARSE3D
from vine_mujoco.validation.agreement import knife_edge3d, parting
from vine_mujoco.validation.passes import passed_through3d, self_passed3d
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


def _make_env(
    obstacles: list, vine: VineConfig, sim: SimConfig, backend: str, self_contact: bool
) -> VineNav3DEnv:
    return VineNav3DEnv(
        obstacles=tuple(obstacles),
        goal=GOAL3D,
        vine=vine,
        sim=sim,
        backend=backend,
        self_contact=self_contact,
    )


def _episode(
    env: VineNav3DEnv, actions: list[int], seed: int, scene: StressScene3D, rec: dict
) -> tuple[list, list, list]:
    """Run ``actions`` through the episode loop, counting into ``rec``.

    Returns ``(snapshots, beyond, crossed, tips)``: the state before each step (MuJoCo
    only; empty on the analytic backend), ``(step, move, bound, tip, released)`` of every
    step beyond the jump bound, ``(step, tip)`` of every step whose straight paths pass
    through an obstacle (or, with self-contact, the body through itself), and the tip
    after each step.
    """
    queue = iter(actions)
    mujoco = env.config.backend == "mujoco"
    last: list = []  # (segment ends, length, target curvature) after the previous step
    snaps: list[Snapshot] = []
    tips: list = []
    beyond: list = []
    crossed: list = []
    broken = [False]

    def check(env: VineNav3DEnv, info: dict) -> None:
        sim = env.sim
        pts = sim.points()
        now = (pts, sim.length, sim.target_curvature)
        if last:
            t = len(tips)
            _count(env, info, now, last[0], t, scene, rec, beyond, crossed, broken)
            last[0] = now
            tips.append(pts[-1].copy())
        else:  # the reset
            last.append(now)
        if mujoco:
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
    if mujoco:
        rec["mujoco_warnings"] += sum(env.sim.warnings().values())  # every stage used
    return snaps, beyond, crossed, tips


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
    if scene.self_contact:
        rec["steps_in_self_contact"] += any(c["obstacle"] is None for c in info["contacts"])
    touch, stall = knife_edge3d(pts[-1], sim.push_heading(), scene.obstacles, scene.rr, scene.mu)
    rec["knife_edges"]["contact"] += touch
    rec["knife_edges"]["stall"] += stall
    p0, s0, k0 = before
    dk = math.hypot(k[0] - k0[0], k[1] - k0[1])
    move, bound = scene.beyond(p0, pts, length - s0, dk, length, info["blocked"])
    if move > bound:
        beyond.append((t, move, bound, pts[-1].copy(), released3d(pts, length, k, env, scene)))
    if passed_through3d(p0, s0, pts, length, scene.obstacles, scene.rr, scene.scale) or (
        scene.self_contact and self_passed3d(p0, s0, pts, length, scene.rr, scene.scale)
    ):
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


def _analytic_counts(rec: dict, beyond: list, crossed: list, listed: list, ep: int) -> None:
    """The analytic backend's steps beyond the bound and its straight crossings, unjudged.

    Its releases count as on MuJoCo; the other moves beyond the bound are counted in
    ``beyond_bound_unjudged`` (the sub-step and substep re-runs that judge them need the
    MuJoCo settle's log), its straight-path crossings in ``straight_pass_throughs``.
    """
    for t, move, bound, _, free in beyond:
        if free:
            rec["releases"] += 1
        else:
            rec["beyond_bound_unjudged"] += 1
        verdict = "release" if free else "unjudged"
        listed.append(
            {
                "episode": ep,
                "step": t,
                "move_m": move,
                "bound_m": bound,
                "verdict": verdict,
                "backend": "analytic",
            }
        )
    rec["straight_pass_throughs"] += len(crossed)


def _counters(backend: str, self_contact: bool) -> dict[str, Any]:
    rec: dict[str, Any] = {**empty_counters(), "swings": 0, "straight_pass_throughs": 0}
    rec["steps_in_contact"] = 0
    if self_contact:
        rec["steps_in_self_contact"] = 0
    if backend == "analytic":
        rec["beyond_bound_unjudged"] = 0
    return rec


def _finish_analytic(rec: dict) -> None:
    """The analytic block's judged counters: null (:func:`_analytic_counts`)."""
    for key in ("jumps", "snaps", "swings", "pass_throughs", "mujoco_warnings"):
        rec[key] = None


def check_backends3d(backends: object, self_contact: bool) -> tuple[str, ...]:
    """The backends ``stress --3d`` runs: a non-empty subset of ``("mujoco", "analytic")``.

    Raises:
        ValueError: One line, for anything else, or the analytic backend with
            ``self_contact`` (it has none in 3D).
    """
    if isinstance(backends, str) or not backends:
        raise ValueError(f"backends must be a non-empty tuple of backends, got {backends!r}")
    out = tuple(dict.fromkeys(check_backend(b) for b in backends))
    out = tuple(b for b in ("mujoco", "analytic") if b in out)
    if self_contact and "analytic" in out:
        raise ValueError(NO_ANALYTIC_SELF_CONTACT)
    return out


def run_stress3d(  # noqa: PLR0913
    episodes: int = 10,
    obstacles: int | tuple[int, int] = 3,
    seed: int = 0,
    progress: bool = True,
    sim: SimConfig | None = None,
    vine: VineConfig | None = None,
    backends: tuple[str, ...] = ("mujoco", "analytic"),
    self_contact: bool = False,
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
        backends: ``"mujoco"`` and/or ``"analytic"`` (:func:`check_backends3d`); with both,
            the same episodes (obstacles, actions, seeds) run on each, and the tips are
            compared after every step both ran (``tip_disagreement_m``, ``episodes_parted``,
            ``parted``, as the planar stress defines them).
        self_contact: The vine collides with itself (``Nav3DConfig.self_contact``; MuJoCo
            only): its own overlap counts in ``worst_penetration_m`` and its crossings in
            the pass-through checks.

    Returns:
        ``{backend: {...counters}, "tip_disagreement_m": {"p50", "p99", "max"} or None,
        "episodes_parted": share in [0, 1] or None, "parted": [...] or None,
        "beyond_bound": [...], "unconverged": [...], "episodes", "seed", "obstacles",
        "walls": None, "self_contact", "dimension": 3}`` (and ``segment_length``,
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
    if not isinstance(self_contact, bool):
        raise ValueError(f"self_contact must be true or false, got {self_contact!r}")
    backends = check_backends3d(backends, self_contact)
    sim = sim if sim is not None else SimConfig()
    the_vine = vine if vine is not None else VineConfig()
    s0 = Nav3DConfig().s0
    rng = np.random.default_rng(seed)
    recs = {b: _counters(b, self_contact) for b in backends}
    unsettled: list[dict[str, Any]] = []
    listed: list[dict[str, Any]] = []
    gaps: list[float] = []
    parted: list[dict[str, Any]] = []
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=episodes, desc="stress --3d", unit="episode", leave=False)
    for ep in range(episodes):
        k = lo if lo == hi else int(rng.integers(lo, hi + 1))
        obs = random_obstacles3d(rng, k, s0, the_vine.robot_radius)
        actions = [int(a) for a in rng.integers(N_COARSE3D, size=EPISODE_STEPS)]
        tips: dict[str, list] = {}
        for b in backends:
            rec = recs[b]
            env = _make_env(obs, the_vine, sim, b, self_contact)
            scene = StressScene3D(
                obs,
                the_vine,
                self_contact,
                env.config.base.position,
                env.sim._colliders.shape[1] if b == "mujoco" else 1,  # noqa: SLF001
            )
            snaps, beyond, crossed, tips[b] = _episode(env, actions, seed + ep, scene, rec)
            if b == "mujoco":
                listed += _judge(env, actions, snaps, beyond, crossed, scene, rec, ep)
            else:
                _analytic_counts(rec, beyond, crossed, listed, ep)
            unsettled += [
                {"episode": ep, "step": t, **({"backend": b} if b != "mujoco" else {})}
                for t in rec.pop("_unsettled", [])
            ]
            env.close()
        if len(backends) == 2:
            ep_gaps = [
                float(np.linalg.norm(p - q))
                for p, q in zip(tips["mujoco"], tips["analytic"], strict=False)
            ]
            gaps += ep_gaps
            apart = parting(ep_gaps)
            if apart is not None:
                parted.append({"episode": ep, "step": apart[0], "gap_m": apart[1]})
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    if "analytic" in recs:
        _finish_analytic(recs["analytic"])
    both = len(backends) == 2
    report: dict[str, Any] = {
        **recs,
        "tip_disagreement_m": (
            {
                "p50": float(np.percentile(gaps, 50)),
                "p99": float(np.percentile(gaps, 99)),
                "max": float(np.max(gaps)),
            }
            if gaps
            else None
        ),
        "episodes_parted": len(parted) / episodes if both else None,
        "parted": parted if both else None,
        "beyond_bound": listed,
        "unconverged": unsettled,
        "episodes": episodes,
        "seed": seed,
        "obstacles": lo if lo == hi else [lo, hi],
        "walls": None,
        "self_contact": self_contact,
        "dimension": 3,
    }
    if vine is not None:
        report["segment_length"] = vine.segment_length
        report["robot_radius"] = vine.robot_radius
    return report
