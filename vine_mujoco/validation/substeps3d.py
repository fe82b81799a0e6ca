"""Steps of ``stress --3d`` redone: in sub-steps, with their substeps logged, and judged.

The pieces of :mod:`vine_mujoco.validation.stress3d` that go back to a step's start
(:class:`Snapshot`): its re-run in :data:`~vine_mujoco.validation.stress.SNAP_PIECES`
sub-steps (:func:`sub_stepped3d`) and the verdict on a step beyond the free arc's bound
(:func:`verdict3d`), the check of the paths its settles took (:func:`settled_through`),
and whether a vine rests on its free arc (:func:`released3d`). Lengths in m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vine_mujoco.config.physical import VineConfig
from vine_mujoco.core.geometry3d import pack_obstacles, signed_distances, swept_depth3d
from vine_mujoco.core.growth import CONTACT_TOL, GrowthStep
from vine_mujoco.core.growth3d import FOLLOW_TOL
from vine_mujoco.core.self3d import self_swept_depth3d
from vine_mujoco.envs.nav3d import VineNav3DEnv
from vine_mujoco.envs.spaces3d import action_deltas3d, check_action3d
from vine_mujoco.physics.sim3d import VineState3D
from vine_mujoco.reference.kinematics3d import arc_points
from vine_mujoco.validation.stress import RELEASE_TOL, SNAP_PIECES, allowed_tip_move


class StressScene3D:
    """One episode's obstacles, packed, with the vine's radius and length scale."""

    def __init__(
        self,
        obstacles: list,
        vine: VineConfig,
        self_contact: bool = False,
        base: np.ndarray | None = None,
        stride: int = 1,
    ) -> None:
        self.obstacles = tuple(obstacles)
        self.rows = pack_obstacles(self.obstacles)
        self.rr, self.scale, self.mu = vine.robot_radius, vine.length_scale, vine.tip_friction
        self.self_contact = self_contact
        """Whether the vine collides with itself (its crossings count too)."""
        self.base = np.zeros(3) if base is None else np.asarray(base, dtype=float)
        """The base point (m, world): the chain's first point."""
        self.stride = stride
        """Collision points per segment in a substep log (the end and its chord points)."""

    def chain(self, points: np.ndarray) -> np.ndarray:
        """The chain (the base, then the segment ends) of a substep log's collision points."""
        return np.vstack([self.base[None], points[:: self.stride]])

    def self_through(self, a: np.ndarray, b: np.ndarray) -> bool:
        """With self-contact, whether the move between two logged point sets crossed the body."""
        if not self.self_contact:
            return False
        depth = self_swept_depth3d(self.chain(a), self.chain(b), self.rr)
        return depth > 1e-3 * self.scale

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
    points: np.ndarray, length: float, k: tuple, env: VineNav3DEnv, scene: StressScene3D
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


def _logged_step(
    env: VineNav3DEnv, ds: float, dk: tuple, scene: StressScene3D
) -> tuple[GrowthStep, bool]:
    """``sim.step(ds, dk)``, and whether its settles passed through an obstacle or the body.

    A collision point through an obstacle, or with self-contact two segments of the body
    through each other. The step runs with the sim's ``substep_log`` on; each MuJoCo
    substep's straight paths of the collision points (consecutive logged states of the
    same points) are checked as ``pass_throughs`` checks a step's
    (:func:`~vine_mujoco.core.geometry3d.swept_depth3d` over 1 mm times the length
    scale; :meth:`StressScene3D.self_through` for the body). These are the paths the vine
    took: the straight path of a segment end over a whole step can cut a corner that the
    settle went round.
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
        a.points.shape == b.points.shape
        and not _restored(a, b)
        and (
            swept_depth3d(a.points, b.points, scene.obstacles, scene.rr) > tol
            or scene.self_through(a.points, b.points)
        )
        for a, b in zip(log[:-1], log[1:], strict=True)
    )
    return step, through


def _restored(a, b) -> bool:
    """Whether the logged state ``b`` follows ``a`` by a restore, not by a path.

    The growth rule undoes a settle whose growth it cuts back and retries from the state
    before it, a shorter vine: the vine never shortens, so a settle's end followed by a
    start of less length is a restore (the undone settle's own substeps were paths and
    stay checked).
    """
    return (
        (not a.stepped) and b.length is not None and a.length is not None and (b.length < a.length)
    )


def settled_through(env: VineNav3DEnv, before: Snapshot, action: int, scene: StressScene3D) -> bool:
    """Whether a step (``action`` from ``before``) passed through an obstacle in its settles.

    The step is redone with its substeps logged (:func:`_logged_step`).
    """
    ds, dk = _restore(env, before, action)
    return _logged_step(env, ds, dk, scene)[1]


def sub_stepped3d(
    env: VineNav3DEnv, before: Snapshot, action: int, scene: StressScene3D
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
