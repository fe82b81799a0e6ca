"""The spatial vine's settle: MuJoCo substeps from rest to the quasi-static equilibrium.

The planar settle's rule (:mod:`vine_mujoco.physics.substep`), with the 3D signed
distances of :mod:`vine_mujoco.core.geometry3d`. It runs in one compiled call where the
direct MuJoCo calls can be trusted (:mod:`vine_mujoco.physics.settle3d_loop`), and through
the bindings here (:func:`_settle`) for a settle that logs its substeps, with self-contact,
or without the direct calls: the same operations in the same order, the same trajectory
to the bit (tested). Every substep starts
from rest and is a Newton step on the strain energy (paper Eq. 3; the armature makes the
mass matrix ``M + h^2 K``). MuJoCo constrains only the contacts that exist at a step's
start, so after each substep the straight path of every collision point (the spheres at
the segment ends and inside the chords) is checked against every obstacle's safe zone
(Eq. 4): a path that goes deeper than ``max_penetration`` (a point that starts inside: its
end deeper than its start by that) cuts the substep back, hinge angles interpolating
linearly, to where the deepest point lands about half ``max_penetration`` inside; the next
substep then holds it by its contact. The settle ends when

* a substep without contacts lands clear of every zone (the Newton step was exact; not
  with the vine's weight, whose moment is not quadratic),
* no joint moved faster than the tolerance,
* a substep ends back where one of the last ``CYCLE_SUBSTEPS`` substeps started (a
  cycle, such as the two-cycle about a contact: MuJoCo pushes the point out, the spring
  brings it back in, both within ``max_penetration``), or
* two substeps in a row are cut back to their start (wedged; not converged).

A substep is MuJoCo's Newton step on the energy with the contacts linearised at its start;
it leaves out the obstacle's curvature (the ``lambda`` times the constraint's Hessian of a
sequential quadratic program). Where the vine can move sideways across a curved surface
(a slanted post, a sphere), that omission makes the substeps alternate about the
equilibrium with a growing amplitude (the weight's moment, left out of the metric too, can
do the same). So a substep with contacts (or any, with weight) that reverses the last
one's direction (``REVERSAL``) halves the share of MuJoCo's step taken from then on
(down to ``MIN_RELAXATION``): under-relaxation, which turns that alternation into a
convergence; a damped substep that goes on in the last one's direction (a cosine above
``REVERSAL``) takes the share that would have landed on the equilibrium, judged by how
much the step shrank (at most all of it). The same omission can also turn the substeps
round the equilibrium without shrinking them (a spiral, or a cycle: on a sphere of the
stress run the tip went round a loop of about 0.3 m for 15,000 substeps). So otherwise,
between two full steps with the same contact count whose sizes have a ratio ``rho``
between ``ROT_LO`` and ``ROT_HI`` and whose directions have the cosine ``c``, the
share is multiplied by ``(1 - rho c) / (1 - 2 rho c + rho^2)`` (within
[``MIN_RELAXATION``, 1]): the share that brings a linear iteration whose steps turn and
scale so to its fixed point fastest. Steps in one direction (``c`` above
:data:`CREEP_COSINE`) that do not shrink along it (``rho c >= 1``) are a slide, which
takes full steps. The tests of convergence still use MuJoCo's full step.

The same omission makes a substep undershoot along a soft direction, where the body rolls
round a sphere or along an edge with little strain energy to lose: the true stiffness
there is the springs' less the contact force over the surface's radius, and the substeps
creep toward the equilibrium with a ratio close to 1 (0.999 on a sphere of the stress
test, which then ran out of its 400 substeps). Three substeps in a row with the same
contacts, in one direction (:data:`CREEP_COSINE`) and shrinking by a steady ratio ``r``
are such a creep, and the last is taken ``1 / (1 - r)`` times (at most
:data:`CREEP_TERMS` + 1): the geometric series summed (Aitken's extrapolation), its path
checked and cut back as any substep's.

The constants named here are :mod:`vine_mujoco.physics.settle3d_loop`'s.

Units: m, rad, rad/s.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, replace

import mujoco
import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.obstacles3d import SceneObstacle3D
from vine_mujoco.core.geometry3d import pack_obstacles, signed_distances
from vine_mujoco.core.self3d import self_depth3d, self_new_depth
from vine_mujoco.core.zones import SELF_SKIP
from vine_mujoco.physics.depths3d import new_depths
from vine_mujoco.physics.libmujoco import Direct
from vine_mujoco.physics.settle3d_loop import (
    CUT_BISECTIONS,
    CYCLE_SUBSTEPS,
    _extrapolate_k,
    next_share,
    settle_substeps3d,
)


@dataclass(frozen=True)
class SettleSpec3D:
    """What one settle needs: the model, its colliders and the tolerances."""

    model: mujoco.MjModel
    """The compiled pool."""
    data: mujoco.MjData
    """Its data."""
    colliders: NDArray[np.int64]
    """Geom ids of the active collision spheres."""
    obstacles: tuple[SceneObstacle3D, ...]
    """The obstacles (world frame)."""
    robot_radius: float
    """r_r (m): a point keeps its surface distance at least this."""
    max_penetration: float
    """Deepest new penetration a substep may make (m)."""
    tol_velocity: float
    """Settled when no joint is faster (rad/s)."""
    max_substeps: int
    """Most substeps a settle takes."""
    rows: NDArray[np.float64] | None = None
    """``obstacles`` packed (:func:`~vine_mujoco.core.geometry3d.pack_obstacles`); default:
    packed here."""
    quadratic: bool = True
    """Whether the energy is quadratic in the joint angles (no weight): a substep without
    contacts is then an exact Newton step, and one that lands clear ends the settle."""
    log: list | None = None
    """When a list, :class:`SubstepEntry` records are appended to it: one at each substep's
    start and one at the end, the path the settle took (``stress --3d``, ``bench``)."""
    self_base: NDArray[np.float64] | None = None
    """With self-contact, the base point (3,) in the world (m); None: no self-contact. The
    chain is then the base and every ``self_stride``-th collision point (the segment ends),
    and its segments :data:`~vine_mujoco.core.zones.SELF_SKIP` or more apart are checked
    along every substep's straight path too (:func:`~vine_mujoco.core.self3d.self_new_depth`)."""
    self_stride: int = 1
    """Collision points per segment (the end and its chord points)."""
    direct: Direct | None = None
    """The direct MuJoCo calls (:func:`vine_mujoco.physics.libmujoco.direct`): with them, a
    settle without a log or self-contact runs compiled (:func:`settle_substeps3d`, the same
    trajectory); None: in Python."""
    direct_args: tuple | None = None
    """:func:`direct_args` of ``direct``, ``model`` and ``data``, kept by the caller for its
    model; None: built here."""


@dataclass(frozen=True)
class SubstepEntry:
    """A settle's state at a substep's start (or at its end): what a bare ``mj_step`` needs."""

    qpos: NDArray[np.float64]
    """The joint angles (the velocities are zero)."""
    warmstart: NDArray[np.float64]
    """The solver's warm start (``qacc_warmstart``)."""
    points: NDArray[np.float64]
    """The active collision points (M, 3), m."""
    stepped: bool
    """Whether an ``mj_step`` followed (False: the settle's end)."""
    length: float | None = None
    """The vine's length (m; filled in by ``VineSim3D.settle``)."""
    k: tuple[float, float] | None = None
    """Its target curvature vector (1/m; filled in by ``VineSim3D.settle``)."""


def _log(spec: SettleSpec3D, stepped: bool) -> None:
    d = spec.data
    entry = SubstepEntry(d.qpos.copy(), d.qacc_warmstart.copy(), _points(spec), stepped)
    spec.log.append(entry)


def _points(spec: SettleSpec3D) -> NDArray[np.float64]:
    return spec.data.geom_xpos[spec.colliders].copy()


def _depths(spec: SettleSpec3D, p0: NDArray, c0: NDArray, p1: NDArray) -> NDArray:
    """Each point's new depth on the path ``p0 -> p1`` (least over obstacles; m, < 0: in).

    The path's closest approach to a zone; for a point that starts inside (clearance
    ``c0 < 0``, held on the surface), its end clearance less its start's
    (:func:`~vine_mujoco.physics.depths3d.new_depths`, compiled).
    """
    return new_depths(p0, c0, p1, spec.rows, spec.robot_radius)


def _chain(spec: SettleSpec3D, points: NDArray) -> NDArray:
    """The chain's points (n + 1, 3) from the collision points: the base, then the ends."""
    ends = points[:: spec.self_stride]
    out = np.empty((ends.shape[0] + 1, 3))
    out[0] = spec.self_base
    out[1:] = ends
    return out


def _worst(spec: SettleSpec3D, p0: NDArray, c0: NDArray | None, p1: NDArray) -> float:
    """The deepest new depth of the move ``p0 -> p1`` into an obstacle or the body (m)."""
    worst = float(np.min(_depths(spec, p0, c0, p1))) if c0 is not None else np.inf
    if spec.self_base is not None:
        depth = self_new_depth(_chain(spec, p0), _chain(spec, p1), spec.robot_radius, SELF_SKIP)
        worst = min(worst, depth)
    return worst


def _extrapolate(creep: Sequence[tuple[int, NDArray]]) -> float:
    """The factor on the last step that sums a geometric creep, or 0 (the Python loop's).

    ``creep``: ``(contacts, step)`` of the last substeps (three at most), all in contact;
    the rule is :func:`~vine_mujoco.physics.settle3d_loop._extrapolate_k`'s, which the
    compiled loop runs.
    """
    if len(creep) < 3:
        return 0.0
    counts = np.array([c[0] for c in creep], dtype=np.int64)
    return _extrapolate_k(counts, np.array([c[1] for c in creep]), len(creep))


def _cut_back(
    spec: SettleSpec3D, q0: NDArray, q1: NDArray, p0: NDArray, c0: NDArray | None
) -> None:
    """Put ``qpos`` at the fraction of ``q0 -> q1`` where the deepest path is about -pen / 2."""
    m, d = spec.model, spec.data
    pen = spec.max_penetration
    lo, hi = 0.0, 1.0
    for _ in range(CUT_BISECTIONS):
        mid = 0.5 * (lo + hi)
        d.qpos[:] = q0 + mid * (q1 - q0)
        mujoco.mj_kinematics(m, d)
        worst = _worst(spec, p0, c0, _points(spec))
        if worst < -0.75 * pen:
            hi = mid
        elif worst > -0.25 * pen:
            lo = mid
        else:
            return
    d.qpos[:] = q0 + lo * (q1 - q0)
    mujoco.mj_kinematics(m, d)


def settle3d(spec: SettleSpec3D) -> tuple[int, bool]:
    """Settle the vine from its current ``qpos`` (velocities zeroed): ``(substeps, converged)``.

    The rule of the module docstring. On return ``xpos`` and the geoms' positions are those
    of the final state.

    Raises:
        mujoco.FatalError: MuJoCo failed in a step.
    """
    if spec.direct is not None and spec.log is None and spec.self_base is None:
        return _compiled(spec, spec.direct)
    out = _settle(spec)
    if spec.log is not None:
        _log(spec, False)
    return out


def direct_args(lib: Direct, model: mujoco.MjModel, data: mujoco.MjData) -> tuple:
    """:func:`settle_substeps3d`'s first argument, valid while ``model`` and ``data`` live.

    The guard, MuJoCo's two calls, the model's and the data's addresses, and a view of
    ``data.ncon``.
    """
    calls = (lib.guard_address, lib.mj_step, lib.mj_kinematics)
    return (*calls, model._address, data._address, lib.ncon_view(data))


def _compiled(spec: SettleSpec3D, lib: Direct) -> tuple[int, bool]:
    """:func:`_settle` in one compiled call (:func:`settle_substeps3d`; the same trajectory)."""
    m, d = spec.model, spec.data
    rows = spec.rows if spec.rows is not None else pack_obstacles(spec.obstacles)
    direct = spec.direct_args if spec.direct_args is not None else direct_args(lib, m, d)
    k, converged, failed = settle_substeps3d(
        direct, d.qpos, d.qvel, d.geom_xpos, spec.colliders, rows, spec.robot_radius,
        spec.max_penetration, spec.tol_velocity, spec.max_substeps, spec.quadratic,
    )  # fmt: skip
    if failed:
        raise lib.error()
    return k, converged


def _settle(spec: SettleSpec3D) -> tuple[int, bool]:
    """:func:`settle3d` without its end's log entry."""
    if spec.rows is None:
        spec = replace(spec, rows=pack_obstacles(spec.obstacles))
    m, d = spec.model, spec.data
    d.qvel[:] = 0.0
    mujoco.mj_kinematics(m, d)
    q_start = d.qpos.copy()
    ring: deque[NDArray] = deque(maxlen=CYCLE_SUBSTEPS)  # the last substeps' starts
    have = bool(spec.obstacles)
    selfc = spec.self_base is not None
    check = have or selfc
    r = spec.robot_radius
    p_start = _points(spec) if check else None
    c_start = signed_distances(p_start, spec.rows) - r if have else None
    stuck = 0
    share, last = 1.0, None
    creep: deque[tuple[int, NDArray]] = deque(maxlen=3)  # (contacts, step) of the last 3
    n_last = -1
    log = spec.log is not None
    for k in range(1, spec.max_substeps + 1):
        if log:
            _log(spec, True)
        mujoco.mj_step(m, d)  # contacts of the substep's start; xpos stale
        ncon = d.ncon
        full = d.qpos - q_start
        if (ncon or not spec.quadratic) and last is not None:
            share = next_share(share, full, last, ncon == n_last)
        last = full
        n_last = ncon
        if share < 1.0:
            d.qpos[:] = q_start + share * full
        if ncon:
            creep.append((ncon, d.qpos - q_start))
            factor = _extrapolate(creep)
            if factor:
                d.qpos[:] = q_start + factor * creep[-1][1]
                creep.clear()
        else:
            creep.clear()
        mujoco.mj_kinematics(m, d)
        clear = True
        if check:
            p_end = _points(spec)
            if _worst(spec, p_start, c_start, p_end) < -spec.max_penetration:
                q_end = d.qpos.copy()
                creep.clear()
                _cut_back(spec, q_start, q_end, p_start, c_start)
                d.qvel[:] = 0.0
                stuck = stuck + 1 if np.array_equal(d.qpos, q_start) else 0
                if stuck >= 2:
                    return k, False
                ring.append(q_start)
                q_start = d.qpos.copy()
                p_start = _points(spec)
                c_start = signed_distances(p_start, spec.rows) - r if have else None
                continue
            c_end = signed_distances(p_end, spec.rows) - r if have else None
            clear = bool(np.all(c_end > 0.0)) if have else True
            if selfc:
                clear = clear and self_depth3d(_chain(spec, p_end), r) < 0.0
        stuck = 0
        q = d.qpos
        if ring:
            step = float(np.max(np.abs(q - q_start)))
            if any(float(np.max(np.abs(q - back))) <= 1e-3 * step for back in ring):
                return k, True
        if ncon == 0 and clear and spec.quadratic:
            return k, True
        if float(np.max(np.abs(d.qvel))) < spec.tol_velocity:
            return k, True
        ring.append(q_start)
        q_start = q.copy()
        d.qvel[:] = 0.0
        if check:
            p_start, c_start = p_end, c_end
    return spec.max_substeps, False


__all__ = [
    "SettleSpec3D",
    "SubstepEntry",
    "direct_args",
    "settle3d",
]
