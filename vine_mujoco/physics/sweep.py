"""Conservative advancement of one settling substep, compiled with numba.

MuJoCo only constrains contacts that exist at the start of a step, so after every
substep :class:`vine_mujoco.physics.sim.VineSim` asks :func:`check_substep` whether the straight
path of a collision point (segment ends; chord midpoints too) from the substep's start
to its end went deeper than ``max_penetration`` into an obstacle's safe zone
(radius ``r_o + r_r`` about its centre line, paper Eq. 4: a circle's centre, a
wall's segment), and if so cuts the substep back to where the first
such point lands just inside. It runs once per substep: in numpy it was about 20
array calls per substep and per cut-back iteration, more Python than the physics, so
it is one compiled call. The collision points come from the joint angles by the planar
forward kinematics of the chain (the positions MuJoCo's ``mj_kinematics`` gives, to
rounding; a test checks it), so trial configurations need no MuJoCo call. A substep
that ends clear hands its end points on to the next one, which starts there (the same
numbers, one forward kinematics less).
"""

from __future__ import annotations

import math

import numpy as np
from llvmlite import ir
from numba import literal_unroll, njit, types
from numba.extending import intrinsic
from numpy.typing import NDArray

from vine_mujoco.core.geometry import block_box, box_beyond, point_segment, segment_segment

NOT_NEAR = 0
"""No point that starts clear of every obstacle can have reached one: nothing to do."""
CLEAR = 1
"""A point could reach an obstacle, but no path went deeper than ``max_penetration``."""
CUT_BACK = 2
"""The substep was cut back: ``qpos`` and ``qvel`` were rewritten (velocities zero)."""
NO_SEGMENT = -2
"""A geom that is no point of the chain (:func:`contact_rows`; -1 is the base's sphere)."""


@njit(cache=True)
def chain_points(q: NDArray, q0: int, edges: NDArray, chords: bool, out: NDArray) -> None:
    """Collision points of the planar chain with joint angles ``q[q0 : q0 + n]``.

    Row ``i < n`` is the end of segment ``i`` (the origin of body ``segment_{i+1}``,
    or ``tip``); with ``chords`` rows ``n + i`` are the segments' chord midpoints.
    ``edges`` are the ``n`` active segment lengths; the base sits at the origin along x.
    """
    n = edges.size
    phi = 0.0
    x = 0.0
    y = 0.0
    for i in range(n):
        phi += q[q0 + i]
        nx = x + edges[i] * math.cos(phi)
        ny = y + edges[i] * math.sin(phi)
        out[i, 0] = nx
        out[i, 1] = ny
        if chords:
            out[n + i, 0] = 0.5 * (x + nx)
            out[n + i, 1] = 0.5 * (y + ny)
        x = nx
        y = ny


@njit(cache=True)
def _point_axis(px: float, py: float, axes: NDArray, k: int) -> float:
    """Distance of the point (px, py) to the centre line ``axes[k]`` (x1, y1, x2, y2)."""
    return point_segment(px, py, axes[k, 0], axes[k, 1], axes[k, 2], axes[k, 3])


_BLOCK = 8
"""Segment ends per block of :func:`check_substep`'s near test."""


@njit(cache=True)
def _start_rows(p: NDArray, axes: NDArray, reach: NDArray, col: int, start: NDArray) -> None:
    """``start[k, col + i]``: clearance of the point ``p[i]`` from the safe zone ``k``."""
    for k in range(reach.size):
        for i in range(p.shape[0]):
            start[k, col + i] = _point_axis(p[i, 0], p[i, 1], axes, k) - reach[k]


@njit(cache=True)
def _depths(
    p0: NDArray,
    p1: NDArray,
    start: NDArray,
    axes: NDArray,
    reach: NDArray,
    new: NDArray,
    end: NDArray,
) -> None:
    """Per point, least over the obstacles: ``new`` depth of its path and ``end`` clearance.

    ``new`` is the closest approach of the straight path ``p0 -> p1`` to the safe zone;
    a point that starts inside (``start < 0``: held on the surface by MuJoCo's contact,
    sliding along it) is judged by its end depth less its starting depth instead, since
    the chord of its path cuts into the zone and its soft-contact penetration is not new.
    A circle (``axes[k]`` its centre twice) has the closed form; a wall the least
    distance between the path and its centre line.
    """
    n_pts = p0.shape[0]
    n_obs = reach.size
    for i in range(n_pts):
        sx = p1[i, 0] - p0[i, 0]
        sy = p1[i, 1] - p0[i, 1]
        ss = sx * sx + sy * sy + 1e-300
        moved = math.sqrt(ss) + 1e-9  # how far the point went, with room for rounding
        best_new = math.inf
        best_end = math.inf
        first = 0  # the zone nearest the point's start first: it bounds the others
        for k in range(1, n_obs):
            if start[k, i] < start[first, i]:
                first = k
        for j in range(n_obs):
            k = first if j == 0 else j - 1 if j <= first else j
            # A zone whose surface starts farther than the point moves can bring neither
            # its path nor its end nearer than start - moved: skip it if that cannot
            # lower what is already found (the same minima, fewer distances).
            if start[k, i] >= 0.0 and start[k, i] - moved >= max(best_new, best_end):
                continue
            if axes[k, 0] == axes[k, 2] and axes[k, 1] == axes[k, 3]:
                rx = axes[k, 0] - p0[i, 0]
                ry = axes[k, 1] - p0[i, 1]
                e = math.hypot(rx - sx, ry - sy) - reach[k]
                if start[k, i] < 0.0:
                    d = e - start[k, i]
                else:
                    t = min(max((rx * sx + ry * sy) / ss, 0.0), 1.0)
                    d = math.hypot(rx - t * sx, ry - t * sy) - reach[k]
            else:
                e = _point_axis(p1[i, 0], p1[i, 1], axes, k) - reach[k]
                if start[k, i] < 0.0:
                    d = e - start[k, i]
                else:
                    x0, y0, x1, y1 = p0[i, 0], p0[i, 1], p1[i, 0], p1[i, 1]
                    a0, a1, a2, a3 = axes[k, 0], axes[k, 1], axes[k, 2], axes[k, 3]
                    d = segment_segment(x0, y0, x1, y1, a0, a1, a2, a3) - reach[k]
            best_new = min(best_new, d)
            best_end = min(best_end, e)
        new[i] = best_new
        end[i] = best_end


@njit(cache=True)
def _pair_depths(
    p0: NDArray,
    p1: NDArray,
    n: int,
    start: NDArray,
    base0: NDArray,
    self_reach: float,
    self_skip: int,
    new: NDArray,
    end: NDArray,
) -> None:
    """Merge the vine's own pairs into ``new`` and ``end`` (self-contact, segment ends).

    ``start[i, j]``: the clearance of ends ``i < j`` at the start; ``base0[j]``: that of
    end ``j`` from the base (at the origin, a point of the chain as the ends are).
    For each pair of points ``self_skip`` or more apart along the chain, as
    :func:`_depths` does for an obstacle: the closest approach of their relative straight
    path to the safe distance ``self_reach`` (``2 r_r``), or, for a pair that starts
    closer (``start < 0``, held by MuJoCo's contact), its end depth less its start depth,
    in ``end`` too: a tight coil presses pairs deeper than ``max_penetration`` at rest,
    and a pair that stays where it started must not make every cut-back fail.
    """
    for i in range(n):
        for j in range(i + self_skip, n):
            d, e = _pair_path(
                p0[i, 0] - p0[j, 0],
                p0[i, 1] - p0[j, 1],
                p1[i, 0] - p1[j, 0],
                p1[i, 1] - p1[j, 1],
                start[i, j],
                self_reach,
            )
            if d < new[i]:
                new[i] = d
            if d < new[j]:
                new[j] = d
            if e < end[i]:
                end[i] = e
            if e < end[j]:
                end[j] = e
    # the base, fixed at the origin: a pair with the ends self_skip - 1 or more along
    for j in range(self_skip - 1, n):
        d, e = _pair_path(p0[j, 0], p0[j, 1], p1[j, 0], p1[j, 1], base0[j], self_reach)
        if d < new[j]:
            new[j] = d
        if e < end[j]:
            end[j] = e


@njit(cache=True)
def _pair_path(
    rx: float, ry: float, ux: float, uy: float, start: float, self_reach: float
) -> tuple[float, float]:
    """``(path depth, end depth)`` of a pair whose offset moves from (rx, ry) to (ux, uy).

    See :func:`_pair_depths`; ``start`` is the pair's clearance at the start.
    """
    dx, dy = ux - rx, uy - ry
    e = math.hypot(ux, uy) - self_reach
    if start < 0.0:
        d = e - start
        return d, d  # judged against where it started: the cut-back lands it within pen
    dd = dx * dx + dy * dy + 1e-300
    t = min(max(-(rx * dx + ry * dy) / dd, 0.0), 1.0)
    return math.hypot(rx + t * dx, ry + t * dy) - self_reach, e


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
        chords: Whether chord midpoints are collision points too.
        self_reach: Self-contact: the distance ``2 r_r`` that points of the chain (the
            segment ends and the base at the origin) ``self_skip`` or more apart along it
            keep (:func:`_pair_depths`); 0: off. Segment ends only (``chords`` false).
        self_skip: See ``self_reach``.
        w0: Workspace, at least ``(2 n, 2)``: the collision points at ``q_start`` when
            ``valid[0]`` is 1 (then not recomputed); on return, those at ``qpos`` when
            ``valid[0]`` is 1 again.
        w1: Workspace of the same shape.
        valid: Two-element int array: the flag above (and the stuck count of
            :func:`after_substep`). A substep that ends clear hands
            its end points on to the next (which starts there): the same numbers as
            recomputing them, one forward kinematics less.

    Returns:
        :data:`NOT_NEAR`, :data:`CLEAR` or :data:`CUT_BACK`.

    Segment ends only (``chords`` false): a point that starts clear is checked only if
    its motion bound could carry it to an obstacle; a hinge turning by dq_j moves a
    point at arc position s further along the body by at most ``dq_j (s - s_j)``.
    The cut-back brings the point that goes deepest to an end depth within
    ``[-max_penetration, 0]`` (aiming at the middle) by regula falsi (Illinois) on the
    fraction of the substep, hinge angles interpolating linearly, with no other
    point's path deeper than ``max_penetration`` (if one is, it becomes the point to
    land). Landing just inside matters: MuJoCo constrains the contact from the next
    substep on, while a point left clear would jump in again.
    """
    n = edges.size
    n_obs = reach.size
    n_pts = 2 * n if chords else n
    p0 = w0[:n_pts]
    if valid[0] == 0:
        chain_points(q_start, q0, edges, chords, p0)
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
        _start_rows(p0, axes, reach, 0, start)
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
                    start[k, i] = _point_axis(p0[i, 0], p0[i, 1], axes, k) - reach[k]
                    if 0.0 < start[k, i] < bounds[i]:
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
                    _start_rows(
                        block, axes[k : k + 1], reach[k : k + 1], b * _BLOCK, start[k : k + 1]
                    )
    p1 = w1[:n_pts]
    new = np.empty(n_pts)
    end = np.empty(n_pts)
    chain_points(qpos, q0, edges, chords, p1)
    _depths(p0, p1, start, axes, reach, new, end)
    if selfc:
        _pair_depths(p0, p1, n, pair0, base0, self_reach, self_skip, new, end)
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
        chain_points(qpos, q0, edges, chords, p1)
        _depths(p0, p1, start, axes, reach, new, end)
        if selfc:
            _pair_depths(p0, p1, n, pair0, base0, self_reach, self_skip, new, end)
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


CONTINUE = 0
"""The settle goes on: ``q_start`` now holds the next substep's start, ``qvel`` is zero."""
SETTLED = 1
"""The vine is at equilibrium (to the tolerance)."""
STUCK = 2
"""Two substeps in a row were cut back to their start: the contacts cannot all be
resolved (the vine is wedged, e.g. a point inside one obstacle whose way out is
another): the settle stops there, unconverged, instead of repeating the same step."""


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
    self_reach: float,
    self_skip: int,
    w0: NDArray,
    w1: NDArray,
    valid: NDArray,
    q_prev: NDArray,
) -> int:
    """Everything between two settling substeps, in one call.

    Checks the substep for tunnelling (:func:`check_substep`, cutting it back if
    needed; no obstacles: nothing to check), then whether the settle is done: after one
    substep when no contact is active (``ncon`` 0) or reachable (the energy is then
    quadratic in the joint angles and the Newton step exact), or when no joint moved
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
    if not near and ncon == 0:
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


@intrinsic
def _guarded(typingctx, guard, fn, model, data):  # noqa: ARG001 (numba's signature)
    """``guard(fn, model, data)`` through the addresses (ints) of a C function and its args.

    ``guard`` is the address of ``int vine_guarded_call(void* fn, const mjModel*,
    mjData*)``; an address, not a ctypes object, so that a call costs no conversion of a
    Python object (about 1.3 us a settle) and the compiled code caches across processes.
    """
    sig = types.int32(types.intp, types.intp, types.intp, types.intp)

    def codegen(context, builder, signature, args):  # noqa: ARG001
        ptr = ir.IntType(8).as_pointer()
        fnty = ir.FunctionType(ir.IntType(32), [ptr, ptr, ptr])
        callee = builder.inttoptr(args[0], fnty.as_pointer())
        return builder.call(callee, [builder.inttoptr(a, ptr) for a in args[1:]])

    return sig, codegen


@intrinsic
def _load(typingctx, address, like):  # noqa: ARG001 (numba's signature)
    """The value of ``like``'s type (float64, int32 or intp) stored at ``address`` (an int)."""
    sig = like(types.intp, like)

    def codegen(context, builder, signature, args):  # noqa: ARG001
        ptr = builder.inttoptr(args[0], context.get_value_type(signature.return_type).as_pointer())
        return builder.load(ptr)

    return sig, codegen


@njit(cache=True)
def contact_rows(data: int, layout: tuple, seg_of: NDArray, obstacle_of: NDArray) -> NDArray:
    """The contacts of ``mjData`` at address ``data``, read from its memory in one call.

    ``layout``: the offset of ``ncon`` in ``mjData``, then
    :attr:`vine_mujoco.physics.libmujoco.Direct.contacts`; ``seg_of``: each geom id's
    segment index (-1: the base's sphere, :data:`NO_SEGMENT`: none); ``obstacle_of``: its
    obstacle index (-1: none). Returns one row per contact between a segment and an
    obstacle or between two points of the chain (self-contact, the base's as segment -1):
    ``(segment, obstacle, with_segment, distance, x, y, normal force)`` (-1: none), in
    MuJoCo's order; the caller makes the records.
    """
    at_ncon, base, efc, size, dist, pos, geom, adr = layout
    ncon = _load(data + at_ncon, np.int32(0))
    first = _load(data + base, 0)
    forces = _load(data + efc, 0)
    out = np.empty((ncon, 7))
    n = 0
    for i in range(ncon):
        at = first + i * size
        g1, g2 = _load(at + geom, np.int32(0)), _load(at + geom + 4, np.int32(0))
        s1, s2 = seg_of[g1], seg_of[g2]
        o1, o2 = obstacle_of[g1], obstacle_of[g2]
        if s1 >= 0 and o2 >= 0:
            seg, ob, other = s1, o2, -1
        elif s2 >= 0 and o1 >= 0:
            seg, ob, other = s2, o1, -1
        elif s1 > NO_SEGMENT and s2 > NO_SEGMENT:  # self-contact, between two spheres
            seg, ob, other = min(s1, s2), -1, max(s1, s2)
        else:
            continue
        a = _load(at + adr, np.int32(0))
        # frictionless (condim 1): one constraint row each, its force the normal force
        force = _load(forces + 8 * a, 0.0) if a >= 0 else 0.0
        out[n, 0], out[n, 1], out[n, 2] = seg, ob, other
        out[n, 3] = _load(at + dist, 0.0)
        out[n, 4], out[n, 5] = _load(at + pos, 0.0), _load(at + pos + 8, 0.0)
        out[n, 6] = force
        n += 1
    return out[:n]


@njit(cache=True)
def write_chain(writes: tuple, spring: NDArray, weights: NDArray, kappa: float) -> None:
    """Write a chain's constants into its stage's model, in one call.

    ``writes``: (view of a model array, values) pairs (see
    :class:`vine_mujoco.physics.stage.Chain`); then the rest angles ``spring`` (a view of
    ``qpos_spring``) take ``kappa * weights`` (paper Eq. 3: ``kappa_t w_i``).
    """
    for pair in literal_unroll(writes):
        dst, src = pair
        for i in range(dst.size):
            dst[i] = src[i]
    for i in range(spring.size):
        spring[i] = kappa * weights[i]


@njit(cache=True)
def settle_substeps(
    guard: int,
    mj_step: int,
    mj_kinematics: int,
    model: int,
    data: int,
    ncon: NDArray,
    qpos: NDArray,
    qvel: NDArray,
    tol_velocity: float,
    max_substeps: int,
    q0: int,
    edges: NDArray,
    s_joint: NDArray,
    s_end: NDArray,
    axes: NDArray,
    reach: NDArray,
    max_penetration: float,
    chords: bool,
    self_reach: float,
    self_skip: int,
    w0: NDArray,
    w1: NDArray,
    valid: NDArray,
    q_prev: NDArray,
) -> tuple[int, bool, bool]:
    """The whole settle of :meth:`vine_mujoco.physics.sim.VineSim.settle` in compiled code.

    Steps MuJoCo from rest (``mj_step`` of libmujoco, see :mod:`vine_mujoco.physics.libmujoco`),
    with :func:`after_substep` between substeps, until it returns :data:`SETTLED` or
    ``max_substeps`` were taken or it returns :data:`STUCK`, then computes the positions
    of the final state (``mj_kinematics``). The loop of the Python path, without a
    Python call per substep.
    Each MuJoCo call goes through ``guard``, which catches a MuJoCo error: the loop then
    stops there and says so (the caller raises it).

    Args:
        guard: Address of ``vine_guarded_call`` of the error guard: calls
            ``fn(model, data)``, returns 0, or nonzero after a MuJoCo error.
        mj_step: Address of libmujoco's ``mj_step``.
        mj_kinematics: Address of libmujoco's ``mj_kinematics``.
        model: Address of the ``mjModel``.
        data: Address of the ``mjData``.
        ncon: One-element view of ``mjData.ncon``.
        qpos: The data's ``qpos``.
        qvel: The data's ``qvel``.
        tol_velocity: Convergence tolerance on joint velocities (rad/s).
        max_substeps: Most substeps to take.
        q0: Address of the first vine joint in ``qpos``.
        edges: Lengths of the ``n`` active segments (m).
        s_joint: Arc position of each active joint (m).
        s_end: Arc position of each segment end (m).
        axes: Obstacles' centre lines (K, 4): ``(x1, y1, x2, y2)``, a circle's centre
            twice (m).
        reach: Safe radii ``r_o + r_r`` (m).
        max_penetration: Deepest new penetration a substep may make (m).
        chords: Whether chord midpoints are collision points too.
        self_reach: Self-contact distance ``2 r_r`` (0: off; :func:`check_substep`).
        self_skip: Segment ends this many apart or more keep it.
        w0: Workspace of :func:`check_substep`.
        w1: Workspace of :func:`check_substep`.
        valid: Its flag, stuck count and cut-back flag (reset here).
        q_prev: The start of the last cut-back substep (see :func:`after_substep`).

    Returns:
        ``(substeps, converged, failed)``: ``failed`` after a MuJoCo error (the state is
        then that of the failed call).
    """
    q_start = qpos.copy()
    qvel[:] = 0.0
    valid[:] = 0
    k = 0
    converged = False
    while k < max_substeps:
        k += 1
        # leaves xpos (and ncon) at the start of the substep
        if _guarded(guard, mj_step, model, data) != 0:
            return k, False, True
        status = after_substep(
            q_start,
            qpos,
            qvel,
            int(ncon[0]),
            tol_velocity,
            q0,
            edges,
            s_joint,
            s_end,
            axes,
            reach,
            max_penetration,
            chords,
            self_reach,
            self_skip,
            w0,
            w1,
            valid,
            q_prev,
        )
        if status == SETTLED:
            converged = True
            break
        if status == STUCK:
            break
    if _guarded(guard, mj_kinematics, model, data) != 0:
        return k, False, True
    return k, converged, False
