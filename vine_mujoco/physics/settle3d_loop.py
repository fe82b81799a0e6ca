"""The spatial settle loop compiled with numba, calling libmujoco directly.

:func:`settle_substeps3d` is :func:`vine_mujoco.physics.settle3d.settle3d`'s rule (its
module docstring: the tunnelling check and cut-back, the under-relaxation, the creep's
extrapolation and the four ways a settle ends) in one compiled call, stepping MuJoCo
through the error guard of :mod:`vine_mujoco.physics.libmujoco` as the planar loop does
(:func:`vine_mujoco.physics.settle_loop.settle_substeps`). It runs the same floating-point
operations in the same order as the Python loop (the vector products through the same
``dot``), so both give the same trajectory to the bit (tested). The Python loop stays for
settles that log their substeps and for self-contact, and wherever the direct calls are
off (:func:`vine_mujoco.physics.libmujoco.status`).

Units: joint angles in rad, velocities in rad/s, lengths in m.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from vine_mujoco.core.geometry3d import signed_distances
from vine_mujoco.physics.depths3d import new_depths
from vine_mujoco.physics.settle_loop import _guarded

CUT_BISECTIONS = 40
"""Most bisection steps of a cut-back on the substep's fraction."""

MIN_RELAXATION = 1.0 / 16.0
"""The least share of MuJoCo's substep that a damped substep takes."""

REVERSAL = 0.5
"""A substep whose direction has a cosine below minus this with the last one's reverses it
(the share halves). A contact that comes and goes turns the steps by about a right angle
(cosines near 0), which is no alternation: halving there slowed slides to a crawl."""

ROT_LO = 0.5
"""Two steps whose sizes have a ratio between this and :data:`ROT_HI` (and the same
contact count) set the share from their ratio and angle (``settle3d``'s docstring)."""

ROT_HI = 1.5
"""See :data:`ROT_LO`."""

CREEP_COSINE = 0.999
"""Substeps in contact whose directions have cosines above this with each other, and that
shrink by a steady ratio, creep along a soft direction (:func:`_extrapolate_k`)."""

CREEP_RATIO_TOL = 0.01
"""How steady the ratio of a creep's substeps must be (two ratios within this)."""

CREEP_TERMS = 200.0
"""Most of a creep's remaining steps that one extrapolation sums (a ratio up to 0.995 is
summed whole)."""

CYCLE_SUBSTEPS = 8
"""The settle is a cycle, and ends converged, when a substep ends (within 1e-3 of its own
move) where one of the last ``CYCLE_SUBSTEPS`` substeps started: the deterministic
substeps would repeat it to the end of the budget (a two-cycle about a contact; on a post
of the stress run, a six-cycle of contacts 1, 1, 1, 1, 2, 1 whose joints move at most
1.3e-3 rad)."""


@njit(cache=True)
def _norm(a: NDArray) -> float:
    """``np.linalg.norm`` of a vector: ``sqrt(a . a)``, as numpy computes it."""
    return math.sqrt(np.dot(a, a))


@njit(cache=True)
def _extrapolate_k(n: NDArray, v: NDArray, count: int) -> float:
    """The factor on the last step that sums a geometric creep, or 0.

    ``n`` and ``v``: the contact counts and steps of the last ``count`` substeps (at most
    3, oldest first), all in contact. Three in a row with the same contacts, turning by
    less than :data:`CREEP_COSINE` and shrinking by a steady ratio ``r`` in (1/2, 1) (to
    :data:`CREEP_RATIO_TOL`), are a creep along a soft direction: what is left of it is
    ``r / (1 - r)`` times the last step (at most :data:`CREEP_TERMS`), so the step is taken
    ``1 / (1 - r)`` times.
    """
    if count < 3 or not (n[2] == n[1] and n[1] == n[0]):
        return 0.0
    a0, a1, a2 = v[0], v[1], v[2]
    n0, n1, n2 = _norm(a0), _norm(a1), _norm(a2)
    if min(n0, n1, n2) == 0.0:
        return 0.0
    if np.dot(a0, a1) < CREEP_COSINE * n0 * n1 or np.dot(a1, a2) < CREEP_COSINE * n1 * n2:
        return 0.0
    r1, r2 = n1 / n0, n2 / n1
    if not 0.5 < r2 < 1.0 or abs(r2 - r1) >= CREEP_RATIO_TOL:
        return 0.0
    return 1.0 + min(r2 / (1.0 - r2), CREEP_TERMS)


@njit(cache=True)
def _regrown_k(share: float, full: NDArray, last: NDArray) -> float:
    """The share after a damped substep that went on in the last one's direction.

    Taking ``share`` of a step that overshoots the equilibrium by the factor ``lam``
    leaves ``1 - share lam`` of it, so the next step is ``rho = 1 - share lam`` times the
    last along it: ``share / (1 - rho)`` (``1 / lam``, at most 1) lands on the equilibrium
    where the steps are linear. A step that does not shrink along the last (``rho >= 1``)
    is a slide: the share doubles (at most 1); one that reverses (``rho <= 0``) leaves it.
    """
    rho = np.dot(full, last) / max(np.dot(last, last), 1e-300)
    if rho >= 1.0:  # a steady slide: damping only slows it
        return min(1.0, 2.0 * share)
    if rho <= 0.0:
        return share
    return min(1.0, share / (1.0 - rho))


@njit(cache=True)
def next_share(share: float, full: NDArray, last: NDArray, same_contacts: bool) -> float:
    """The share of the next substeps from the last two full steps (``settle3d``'s rule).

    ``full`` and ``last``: MuJoCo's full steps of this substep and the last one (rad);
    ``same_contacts``: whether both began with the same number of contacts. A reversal
    halves the share (down to :data:`MIN_RELAXATION`); a damped step that goes on regrows
    it (``_regrown_k``); otherwise, between steps of the same contacts whose sizes have a
    ratio ``rho`` in (:data:`ROT_LO`, :data:`ROT_HI`) and the cosine ``c``, the share is
    multiplied by ``(1 - rho c) / (1 - 2 rho c + rho^2)`` (within [MIN_RELAXATION, 1]),
    except on a slide (``c`` above :data:`CREEP_COSINE`, ``rho c >= 1``). Both settle
    loops call it: the same share to the bit.
    """
    nf, nl = _norm(full), _norm(last)
    cos = np.dot(full, last) / max(nf * nl, 1e-300)
    if cos < -REVERSAL:  # an alternation: take less of each step
        return max(0.5 * share, MIN_RELAXATION)
    if share < 1.0 and cos > REVERSAL:
        return _regrown_k(share, full, last)
    if same_contacts and ROT_LO < nf / max(nl, 1e-300) < ROT_HI:
        rho = nf / nl
        if not (cos > CREEP_COSINE and rho * cos >= 1.0):  # a slide: full steps
            factor = (1.0 - rho * cos) / (1.0 - 2.0 * rho * cos + rho * rho)
            return min(1.0, max(MIN_RELAXATION, share * factor))
    return share


@njit(cache=True)
def _worst(p0: NDArray, c0: NDArray, p1: NDArray, rows: NDArray, rr: float) -> float:
    """The deepest new depth of the move ``p0 -> p1`` into an obstacle (m)."""
    return np.min(new_depths(p0, c0, p1, rows, rr))


@njit(cache=True)
def _cut_back_k(
    direct: tuple, qpos: NDArray, xpos: NDArray, colliders: NDArray, q0: NDArray, q1: NDArray,
    p0: NDArray, c0: NDArray, rows: NDArray, rr: float, pen: float,
) -> int:  # fmt: skip
    """``settle3d._cut_back``; returns the guard's status (nonzero: MuJoCo failed)."""
    guard, kinematics, model, data = direct[0], direct[2], direct[3], direct[4]
    lo, hi = 0.0, 1.0
    for _ in range(CUT_BISECTIONS):
        mid = 0.5 * (lo + hi)
        qpos[:] = q0 + mid * (q1 - q0)
        if _guarded(guard, kinematics, model, data) != 0:
            return 1
        worst = _worst(p0, c0, xpos[colliders], rows, rr)
        if worst < -0.75 * pen:
            hi = mid
        elif worst > -0.25 * pen:
            lo = mid
        else:
            return 0
    qpos[:] = q0 + lo * (q1 - q0)
    return _guarded(guard, kinematics, model, data)


@njit(cache=True)
def settle_substeps3d(
    direct: tuple, qpos: NDArray, qvel: NDArray, xpos: NDArray, colliders: NDArray,
    rows: NDArray, rr: float, pen: float, tol_velocity: float, max_substeps: int,
    quadratic: bool,
) -> tuple[int, bool, bool]:  # fmt: skip
    """The settle of ``settle3d._settle`` without self-contact or a log, compiled.

    Args:
        direct: ``(guard, mj_step, mj_kinematics, model, data, ncon)``: the addresses of
            the error guard, the two MuJoCo calls, the ``mjModel`` and the ``mjData``, and
            a one-element view of ``mjData.ncon`` (``Stage.direct``'s layout).
        qpos: The data's ``qpos``.
        qvel: The data's ``qvel``.
        xpos: The data's ``geom_xpos``.
        colliders: Geom ids of the active collision points.
        rows: The obstacles, packed (``pack_obstacles``; (0, 8) without any).
        rr: r_r (m).
        pen: Deepest new penetration a substep may make (m).
        tol_velocity: Settled when no joint is faster (rad/s).
        max_substeps: Most substeps.
        quadratic: Whether the energy is quadratic in the joint angles (no weight).

    Returns:
        ``(substeps, converged, failed)``; ``failed`` after a MuJoCo error (the caller
        raises it). On return the positions are those of the final state.
    """
    guard, step_fn, kinematics, model, data, ncon = direct
    qvel[:] = 0.0
    if _guarded(guard, kinematics, model, data) != 0:
        return 0, False, True
    q_start = qpos.copy()
    ring = np.empty((CYCLE_SUBSTEPS, qpos.shape[0]))  # the last substeps' starts
    ring_n = 0
    have = rows.shape[0] > 0
    p_start = xpos[colliders]
    c_start = signed_distances(p_start, rows) - rr
    p_end, c_end = p_start, c_start
    stuck = 0
    share = 1.0
    last = q_start
    has_last = False
    creep_n = np.zeros(3, np.int64)  # (contacts, step) of the last substeps, oldest first
    creep_v = np.zeros((3, qpos.shape[0]))
    count = 0
    n_last = -1
    for k in range(1, max_substeps + 1):
        if _guarded(guard, step_fn, model, data) != 0:  # contacts of the start; xpos stale
            return k, False, True
        n = int(ncon[0])
        full = qpos - q_start
        if (n != 0 or not quadratic) and has_last:
            share = next_share(share, full, last, n == n_last)
        last = full
        n_last = n
        has_last = True
        if share < 1.0:
            qpos[:] = q_start + share * full
        if n != 0:
            if count == 3:
                creep_n[:2] = creep_n[1:].copy()
                creep_v[:2] = creep_v[1:].copy()
                count = 2
            creep_n[count] = n
            creep_v[count] = qpos - q_start
            count += 1
            factor = _extrapolate_k(creep_n, creep_v, count)
            if factor != 0.0:
                qpos[:] = q_start + factor * creep_v[count - 1]
                count = 0
        else:
            count = 0
        if _guarded(guard, kinematics, model, data) != 0:
            return k, False, True
        clear = True
        if have:
            p_end = xpos[colliders]
            if _worst(p_start, c_start, p_end, rows, rr) < -pen:
                q_end = qpos.copy()
                count = 0
                if _cut_back_k(direct, qpos, xpos, colliders, q_start, q_end, p_start,
                               c_start, rows, rr, pen) != 0:  # fmt: skip
                    return k, False, True
                qvel[:] = 0.0
                stuck = stuck + 1 if np.array_equal(qpos, q_start) else 0
                if stuck >= 2:
                    return k, False, False
                ring[ring_n % CYCLE_SUBSTEPS] = q_start
                ring_n += 1
                q_start = qpos.copy()
                p_start = xpos[colliders]
                c_start = signed_distances(p_start, rows) - rr
                continue
            c_end = signed_distances(p_end, rows) - rr
            clear = bool(np.all(c_end > 0.0))
        stuck = 0
        if ring_n > 0:
            step = np.max(np.abs(qpos - q_start))
            for j in range(min(ring_n, CYCLE_SUBSTEPS)):
                if np.max(np.abs(qpos - ring[j])) <= 1e-3 * step:
                    return k, True, False
        if n == 0 and clear and quadratic:
            return k, True, False
        if np.max(np.abs(qvel)) < tol_velocity:
            return k, True, False
        ring[ring_n % CYCLE_SUBSTEPS] = q_start
        ring_n += 1
        q_start = qpos.copy()
        qvel[:] = 0.0
        if have:
            p_start, c_start = p_end, c_end
    return max_substeps, False, False


__all__ = [
    "CREEP_COSINE",
    "CREEP_RATIO_TOL",
    "CREEP_TERMS",
    "CUT_BISECTIONS",
    "CYCLE_SUBSTEPS",
    "MIN_RELAXATION",
    "REVERSAL",
    "ROT_HI",
    "ROT_LO",
    "next_share",
    "settle_substeps3d",
]
