"""Conservative advancement between settling substeps (compiled with numba).

MuJoCo only constrains contacts that exist at the start of a step, so after every
substep the settle (:mod:`vine_mujoco.physics.settle_loop`) asks :func:`check_substep`
whether the straight path of a collision point (segment ends; points inside the chords
too: ``contact="chords"``'s midpoints, the ``ends`` form's chord points) from
the substep's start to its end went deeper than ``max_penetration`` into a safe zone
(radius ``r_o + r_r`` about an obstacle's centre line, paper Eq. 4: a circle's centre, a
wall's segment), and if so cuts the substep back to where the first such point lands
just inside; :func:`after_substep` adds the convergence test and prepares the next
substep. A substep that ends clear hands its end points on to the next one, which starts
there (the same numbers, one forward kinematics less).

Units: metres, radians, rad/s. The kernels write only the arrays they are given
(``qpos``, ``qvel``, the workspaces) and raise nothing; the statuses they return are the
module's integer constants.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from vine_mujoco.core.geometry import block_box, box_beyond
from vine_mujoco.physics.depths import (
    chain_points,
    pair_depths,
    path_depths,
    point_axis,
    start_rows,
)

NOT_NEAR = 0
"""No point that starts clear of every obstacle can have reached one: nothing to do."""
CLEAR = 1
"""A point could reach an obstacle, but no path went deeper than ``max_penetration``."""
CUT_BACK = 2
"""The substep was cut back: ``qpos`` and ``qvel`` were rewritten (velocities zero)."""

CONTINUE = 0
"""The settle goes on: ``q_start`` now holds the next substep's start, ``qvel`` is zero."""
SETTLED = 1
"""The vine is at equilibrium (to the tolerance)."""
STUCK = 2
"""Two substeps in a row were cut back to their start: the contacts cannot all be
resolved (the vine is wedged, e.g. a point inside one obstacle whose way out is
another): the settle stops there, unconverged, instead of repeating the same step."""

SURFACE_TOL = 1e-9
"""A point within this (m) of a safe zone's surface, inside or out, counts as clear for the
near test: there MuJoCo's own distance may have the other sign, so its contact may not
hold the point (a tip grown exactly to its first touch lands on the surface)."""

_BLOCK = 8
"""Segment ends per block of :func:`check_substep`'s near test."""


@njit(cache=True)
def check_substep(
    q_start: NDArray,
    qpos: NDArray,
    qvel: NDArray,
    q0: int,
    edges: NDArray,
    s_joint: NDArray,
    s_end: NDArray,
    axes: NDArray,
    reach: NDArray,
    max_penetration: float,
    chords: bool,
    inner: int,
    self_reach: float,
    self_skip: int,
    w0: NDArray,
    w1: NDArray,
    valid: NDArray,
) -> int:
    """Check the substep ``q_start -> qpos`` for tunnelling; cut it back if needed.

    Args:
        q_start: Joint angles at the substep's start (the whole ``qpos``).
        qpos: Joint angles at its end (MuJoCo's ``qpos``; rewritten on a cut-back).
        qvel: MuJoCo's ``qvel`` (zeroed on a cut-back).
        q0: Address of the first vine joint in ``qpos``.
        edges: Lengths of the ``n`` active segments (m).
        s_joint: Arc position of each active joint (m).
        s_end: Arc position of each segment end (m).
        axes: Obstacles' centre lines (K, 4): ``(x1, y1, x2, y2)``, a circle's centre
            twice (m).
        reach: Safe radii ``r_o + r_r`` (m).
        max_penetration: Deepest new penetration a substep may make (m).
        chords: ``contact="chords"``: every point is checked (no near test).
        inner: Collision points inside each chord (:func:`chain_points`): 1 with
            ``chords`` (the midpoints), the ``ends`` form's chord points otherwise
            (:func:`vine_mujoco.core.zones.chord_points`; 0 by default).
        self_reach: Self-contact: the distance ``2 r_r`` that points of the chain (the
            segment ends and the base at the origin) ``self_skip`` or more apart along it
            keep (:func:`~vine_mujoco.physics.depths.pair_depths`); 0: off. Segment ends
            only (``chords`` false).
        self_skip: See ``self_reach``.
        w0: Workspace, at least ``((1 + inner) n, 2)``: the collision points at ``q_start`` when
            ``valid[0]`` is 1 (then not recomputed); on return, those at ``qpos`` when
            ``valid[0]`` is 1 again.
        w1: Workspace of the same shape.
        valid: Two-element int array: the flag above (and the stuck count of
            :func:`after_substep`). A substep that ends clear hands
            its end points on to the next (which starts there): the same numbers as
            recomputing them, one forward kinematics less.

    Returns:
        :data:`NOT_NEAR`, :data:`CLEAR` or :data:`CUT_BACK`.

    Without ``chords``: a point that starts clear (or within :data:`SURFACE_TOL` inside)
    is checked only if its motion bound could carry it to an obstacle; a hinge turning by
    dq_j moves a point at arc position s further along the body by at most
    ``dq_j (s - s_j)`` (a point inside segment i's chord at the fraction f:
    ``s = s_j[i] + f e_i``).
    The cut-back brings the point that goes deepest to an end depth within
    ``[-max_penetration, 0]`` (aiming at the middle) by regula falsi (Illinois) on the
    fraction of the substep, hinge angles interpolating linearly, with no other
    point's path deeper than ``max_penetration`` (if one is, it becomes the point to
    land). Landing just inside matters: MuJoCo constrains the contact from the next
    substep on, while a point left clear would jump in again.
    """
    n = edges.size
    n_obs = reach.size
    n_pts = (1 + inner) * n
    p0 = w0[:n_pts]
    if valid[0] == 0:
        chain_points(q_start, q0, edges, inner, p0)
    valid[0] = 0
    start = np.empty((n_obs, n_pts))
    selfc = self_reach > 0.0
    pair0 = np.empty((n, n) if selfc else (0, 0))
    base0 = np.full(n if selfc else 0, math.inf)  # each end's clearance from the base
    if selfc:
        for i in range(n):
            for j in range(i + self_skip, n):
                pair0[i, j] = math.hypot(p0[i, 0] - p0[j, 0], p0[i, 1] - p0[j, 1]) - self_reach
        for j in range(self_skip - 1, n):
            base0[j] = math.hypot(p0[j, 0], p0[j, 1]) - self_reach
    if chords:
        start_rows(p0, axes, reach, 0, start)
    else:
        near = False
        c1 = 0.0  # sum_{j <= i} dq_j
        c2 = 0.0  # sum_{j <= i} dq_j s_j
        bounds = np.empty(n)  # each end's motion bound
        for i in range(n):
            dq = abs(qpos[q0 + i] - q_start[q0 + i])
            c1 += dq
            c2 += dq * s_joint[i]
            bounds[i] = s_end[i] * c1 - c2 + max_penetration
            for j in range(inner):  # the chord points (the ends form's long segments)
                r = n + i * inner + j
                s = s_joint[i] + (j + 1) / (inner + 1) * edges[i]
                bound = s * c1 - c2 + max_penetration
                for k in range(n_obs):
                    start[k, r] = point_axis(p0[r, 0], p0[r, 1], axes, k) - reach[k]
                    if 0.0 < start[k, r] < bound:
                        near = True
        # The near test by blocks of ends: a block whose bounding box lies farther from a
        # zone than its ends can move cannot bring one of them near it, and its distances
        # are left until they are needed (the same numbers, computed only then).
        n_blocks = (n + _BLOCK - 1) // _BLOCK
        todo = np.zeros((n_obs, n_blocks), dtype=np.bool_)
        for b in range(n_blocks):
            lo, hi = b * _BLOCK, min(n, (b + 1) * _BLOCK)
            box = block_box(p0, lo, hi)
            most = 0.0
            for i in range(lo, hi):
                most = max(most, bounds[i])
            for k in range(n_obs):
                if box_beyond(box, axes, k, most + 1e-9 + reach[k]):  # box_gap - reach > most
                    todo[k, b] = True
                    continue
                for i in range(lo, hi):
                    start[k, i] = point_axis(p0[i, 0], p0[i, 1], axes, k) - reach[k]
                    if -SURFACE_TOL < start[k, i] < bounds[i]:
                        near = True
        if selfc and not near:  # two ends approach by at most the sum of their bounds
            for i in range(n):
                for j in range(i + self_skip, n):
                    if 0.0 < pair0[i, j] < bounds[i] + bounds[j]:
                        near = True
                if 0.0 < base0[i] < bounds[i]:
                    near = True
        if not near:
            return NOT_NEAR
        for k in range(n_obs):
            for b in range(n_blocks):
                if todo[k, b]:
                    block = p0[b * _BLOCK : min(n, (b + 1) * _BLOCK)]
                    start_rows(
                        block, axes[k : k + 1], reach[k : k + 1], b * _BLOCK, start[k : k + 1]
                    )
    p1 = w1[:n_pts]
    new = np.empty(n_pts)
    end = np.empty(n_pts)
    chain_points(qpos, q0, edges, inner, p1)
    path_depths(p0, p1, start, axes, reach, new, end)
    if selfc:
        pair_depths(p0, p1, n, pair0, base0, self_reach, self_skip, new, end)
    i = int(np.argmin(new))
    if new[i] >= -max_penetration:
        p0[:] = p1  # the points at qpos, where the next substep starts
        valid[0] = 1
        return CLEAR
    q_to = qpos.copy()
    pen = max_penetration
    target = -0.5 * pen
    end_lo = np.empty(n_pts)  # end clearances at the fraction lo
    for j in range(n_pts):
        end_lo[j] = math.inf
        for k in range(n_obs):
            end_lo[j] = min(end_lo[j], start[k, j])
    if selfc:  # (a and b, not i: i is the point to land)
        for a in range(n):
            for b in range(a + self_skip, n):
                at0 = max(pair0[a, b], 0.0)  # a pair starting inside: 0 (see _pair_depths)
                end_lo[a] = min(end_lo[a], at0)
                end_lo[b] = min(end_lo[b], at0)
            end_lo[a] = min(end_lo[a], max(base0[a], 0.0))
    lo, hi = 0.0, 1.0
    f_lo, f_hi = end_lo[i] - target, end[i] - target
    side = 0
    done = False
    for _ in range(40):
        # regula falsi, or halving where it has no secant (or leaves the bracket)
        mid = lo + (hi - lo) * f_lo / (f_lo - f_hi) if f_lo != f_hi else lo
        if not lo < mid < hi:
            mid = 0.5 * (lo + hi)
        for j in range(qpos.size):
            qpos[j] = q_start[j] + mid * (q_to[j] - q_start[j])
        chain_points(qpos, q0, edges, inner, p1)
        path_depths(p0, p1, start, axes, reach, new, end)
        if selfc:
            pair_depths(p0, p1, n, pair0, base0, self_reach, self_skip, new, end)
        worst = int(np.argmin(new))
        if new[worst] < -pen and worst != i:
            i = worst  # another point goes too deep first: land that one
            hi, f_hi = mid, end[i] - target
            f_lo = end_lo[i] - target
            side = 0
        elif new[i] < -pen or end[i] < -pen:
            hi, f_hi = mid, end[i] - target
            if side == -1:
                f_lo *= 0.5  # Illinois: the bracket end kept twice is weighted down
            side = -1
        elif end[i] > 0.0:
            lo, f_lo = mid, end[i] - target
            end_lo[:] = end
            if side == 1:
                f_hi *= 0.5
            side = 1
        else:
            done = True
            break
    if not done:
        for j in range(qpos.size):
            qpos[j] = q_start[j] + lo * (q_to[j] - q_start[j])
    qvel[:] = 0.0
    return CUT_BACK


@njit(cache=True)
def after_substep(
    q_start: NDArray,
    qpos: NDArray,
    qvel: NDArray,
    ncon: int,
    tol_velocity: float,
    q0: int,
    edges: NDArray,
    s_joint: NDArray,
    s_end: NDArray,
    axes: NDArray,
    reach: NDArray,
    max_penetration: float,
    chords: bool,
    inner: int,
    self_reach: float,
    self_skip: int,
    w0: NDArray,
    w1: NDArray,
    valid: NDArray,
    q_prev: NDArray,
    quadratic: bool = True,
) -> int:
    """Everything between two settling substeps, in one call.

    Checks the substep for tunnelling (:func:`check_substep`, cutting it back if
    needed; no obstacles: nothing to check), then whether the settle is done: after one
    substep when no contact is active (``ncon`` 0) or reachable and ``quadratic`` (the
    energy is then quadratic in the joint angles and the Newton step exact; False with
    body tension, whose follower force is not), or when no joint moved
    faster than ``tol_velocity``. Otherwise prepares the next substep: ``q_start``
    takes ``qpos`` and ``qvel`` is zeroed (each substep starts from rest). ``w0``,
    ``w1``, ``valid``: see :func:`check_substep` (``valid[0]`` must be 0 at the first
    substep of a settle).

    ``valid[1]`` counts the substeps in a row cut back to their start (0 at the first
    substep of a settle). ``valid[2]`` is 1 once ``q_prev`` holds the last substep's
    start: a substep that ends back there (within 1e-3 of its own motion) is a two-cycle
    about a contact, and the settle ends. MuJoCo's substep with the contact active
    pushes its point out to just clear of the surface; the next, without it, moves the
    point back in, within ``max_penetration`` (or is cut back to land there), and so on:
    both states hold the point within ``max_penetration`` of the surface.

    Returns:
        :data:`CONTINUE`, :data:`SETTLED` or :data:`STUCK`.
    """
    near = False
    if reach.size > 0 or self_reach > 0.0:
        status = check_substep(
            q_start,
            qpos,
            qvel,
            q0,
            edges,
            s_joint,
            s_end,
            axes,
            reach,
            max_penetration,
            chords,
            inner,
            self_reach,
            self_skip,
            w0,
            w1,
            valid,
        )
        if status == CUT_BACK:
            moved = 0.0
            for j in range(qpos.size):
                moved = max(moved, abs(qpos[j] - q_start[j]))
            valid[1] = valid[1] + 1 if moved == 0.0 else 0
            if valid[1] >= 2:
                return STUCK
            q_prev[:] = q_start
            valid[2] = 1
            q_start[:] = qpos
            return CONTINUE
        valid[1] = 0
        if valid[2] == 1:  # back where the last substep started: a two-cycle
            step = 0.0
            back = 0.0
            for j in range(qpos.size):
                step = max(step, abs(qpos[j] - q_start[j]))
                back = max(back, abs(qpos[j] - q_prev[j]))
            if back <= 1e-3 * step:
                return SETTLED
        near = status != NOT_NEAR
    if quadratic and not near and ncon == 0:
        return SETTLED
    fastest = 0.0
    for j in range(qvel.size):
        fastest = max(fastest, abs(qvel[j]))
    if fastest < tol_velocity:
        return SETTLED
    q_prev[:] = q_start
    valid[2] = 1
    q_start[:] = qpos
    qvel[:] = 0.0
    return CONTINUE
