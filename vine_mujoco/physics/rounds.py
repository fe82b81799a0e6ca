"""A growth round of the MuJoCo vine in one compiled call: the kernels and their ``Round``.

The growth rule (:func:`vine_mujoco.core.growth.grow_step`) asks a model per round for
its plan (:meth:`~vine_mujoco.physics.sim.VineSim.plan_round`) and for a settle after
growing and steering (:meth:`~vine_mujoco.physics.sim.VineSim.advance`). For the MuJoCo
vine each is one numba call (:func:`plan_on`, :func:`advance_on`) on a :class:`Round`:
the stage's views of the model and data, the chain's constants and the settle's
arguments, built once per chain and stage (:func:`make_round`). The kernels compute the
same numbers as the generic composition of the model's methods, to the bit (tests
compare them state by state). Lengths in m, angles in rad, curvatures in 1/m.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, types
from numba.experimental import structref
from numpy.typing import NDArray

from vine_mujoco.config import VineConfig
from vine_mujoco.core.geometry import deepest_kernel, nearest_gap
from vine_mujoco.core.growth import Tolerances, plan_round_kernel
from vine_mujoco.core.zones import collision_points
from vine_mujoco.physics.settle_loop import settle_substeps
from vine_mujoco.physics.stage import Chain, Stage, write_chain


@njit(cache=True)
def growth_points(
    x: float,
    y: float,
    tip_x: float,
    tip_y: float,
    heading: float,
    kappa: float,
    new_length: float,
    seg: float,
    n_old: int,
    n_new: int,
) -> NDArray:
    """The growth path from the tip segment's start ``(x, y)`` (``VineSim.growth_path``).

    ``(tip_x, tip_y)``: the tip; ``heading``: the tip segment's (rad); ``kappa``: the
    target curvature (1/m); ``seg``: the segment length; ``n_old`` and ``n_new``: the
    segments before and after growing to ``new_length`` (m). The tip segment fills up to
    a whole segment, then new ones join (the last partial); joints laid by growth rest at
    ``kappa w`` (Voronoi lengths w, paper Eq. 3). Returns the ``n_new - n_old + 2``
    points, the tip first.
    """
    m = n_new - n_old + 1
    edges = np.full(m, seg)
    edges[m - 1] = new_length - seg * (n_new - 1)
    if n_new == n_old:
        edges[0] = new_length - seg * (n_old - 1)
    out = np.empty((m + 1, 2))
    out[0, 0], out[0, 1] = tip_x, tip_y
    for i in range(m):
        if i:
            heading += kappa * (0.5 * (edges[i - 1] + edges[i]))
        x += edges[i] * math.cos(heading)
        y += edges[i] * math.sin(heading)
        out[i + 1, 0], out[i + 1, 1] = x, y
    return out


PAIRWISE_BLOCK = 128
"""Longest run numpy sums in one block (its ``PW_BLOCKSIZE``); :func:`pairwise_sum`'s limit."""


@njit(cache=True)
def pairwise_sum(a: NDArray, lo: int, n: int) -> float:
    """``a[lo : lo + n].sum()`` as numpy computes it, for ``n`` <= :data:`PAIRWISE_BLOCK`.

    numpy's pairwise summation within one block: eight running sums, combined pairwise,
    then the remainder (below 8 numbers, one running sum); to the bit (a test checks it
    against ``ndarray.sum`` for every length to the limit).
    """
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[lo + i]
        return res
    r = np.empty(8)
    for j in range(8):
        r[j] = a[lo + j]
    i = 8
    whole = n - n % 8
    while i < whole:
        for j in range(8):
            r[j] += a[lo + i + j]
        i += 8
    res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@njit(cache=True)
def plan(
    joints: NDArray,
    ends: NDArray,
    tip: NDArray,
    n: int,
    edge: float,
    weight: float,
    kappa: float,
    length: float,
    max_length: float,
    seg: float,
    left: float,
    axes: NDArray,
    reach: NDArray,
    friction: float,
    growth_increment: float,
    last: bool,
    contact_tol: float,
    length_eps: float,
) -> tuple[bool, float, bool]:
    """``VineSim.plan_round`` in one compiled call (the generic one's arithmetic).

    ``joints``, ``ends``, ``tip``: the stage's views of the joint angles, the segments'
    starts and the tip; ``edge`` and ``weight``: the tip segment's length and Voronoi
    length; ``contact_tol`` and ``length_eps``: the vine's
    :class:`~vine_mujoco.core.growth.Tolerances`.
    """
    x, y = tip[0], tip[1]
    if nearest_gap(x, y, axes, reach) > left + contact_tol:
        return False, left, False
    push = push_heading(joints, n, edge, weight)
    path = growth_path(joints, ends, tip, n, kappa, length, max_length, seg, left)
    u, blocked = plan_round_kernel(
        x,
        y,
        push,
        path,
        axes,
        reach,
        left,
        friction,
        growth_increment,
        last,
        contact_tol,
        length_eps,
    )
    return True, u, blocked


@njit(cache=True)
def push_heading(joints: NDArray, n: int, edge: float, weight: float) -> float:
    """``VineSim.push_heading`` from the joint angles (rad; the same numbers)."""
    return pairwise_sum(joints, 0, n) + 0.5 * joints[n - 1] * edge / weight


@njit(cache=True)
def growth_path(
    joints: NDArray,
    ends: NDArray,
    tip: NDArray,
    n: int,
    kappa: float,
    length: float,
    max_length: float,
    seg: float,
    ds: float,
) -> NDArray:
    """``VineSim.growth_path`` from the stage's views (the same numbers)."""
    new_length = min(length + ds, max_length)
    x0, y0 = (ends[n - 1, 0], ends[n - 1, 1]) if n > 1 else (0.0, 0.0)
    need = max(1, math.ceil(new_length / seg - 1e-9))  # segments_for_length
    heading = pairwise_sum(joints, 0, n)  # tip_heading
    return growth_points(x0, y0, tip[0], tip[1], heading, kappa, new_length, seg, n, need)


@structref.register
class _RoundType(types.StructRef):
    """numba's type of :class:`Round` (its fields' types, literals made plain)."""

    def preprocess_fields(self, fields: tuple) -> tuple:
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class Round(structref.StructRefProxy):
    """What :func:`advance_on` reads of one chain in one stage, as one compiled struct.

    Built once per chain and stage (:func:`make_round`), so that a growth round passes
    one argument instead of forty arrays, each of which numba would otherwise convert on
    every call. One :class:`Round` type per stage: its fields' types are fixed by the
    stage's arrays (see :class:`~vine_mujoco.core.compiled.EntryPoints`). Fields: the
    chain's ``writes`` and ``weights``; the stage's views ``spring``, ``joints``,
    ``ends``, ``tip_xy``; the safe zones ``axes`` and ``reach``; ``loop``, the arguments of
    :func:`~vine_mujoco.physics.settle_loop.settle_substeps`; and for :func:`plan`, the
    chain's segments ``n``, its tip segment's length ``edge`` and Voronoi length
    ``weight``, and the vine's ``max_length``, segment length ``seg``, tip
    ``friction``, ``growth_increment`` and tolerances ``contact_tol`` and ``length_eps``
    (:class:`~vine_mujoco.core.growth.Tolerances`); and for the depth :func:`advance_on`
    measures, ``inner``, the collision points inside each chord (``Stage.chord_points``).
    """

    def __new__(cls, *fields):  # noqa: D102
        return structref.StructRefProxy.__new__(cls, *fields)


_ROUND_FIELDS = [
    "writes",
    "weights",
    "spring",
    "joints",
    "ends",
    "tip_xy",
    "axes",
    "reach",
    "loop",
    "n",
    "edge",
    "weight",
    "max_length",
    "seg",
    "friction",
    "growth_increment",
    "contact_tol",
    "length_eps",
    "inner",
]
structref.define_proxy(Round, _RoundType, _ROUND_FIELDS)


@njit(cache=True)
def tip_gap_on(r: Round) -> float:
    """``VineSim.tip_gap`` on the chain's :class:`Round` (its tip view and zones; m)."""
    return nearest_gap(r.tip_xy[0], r.tip_xy[1], r.axes, r.reach)


@njit(cache=True)
def plan_on(
    r: Round, kappa: float, length: float, left: float, last: bool
) -> tuple[bool, float, bool]:
    """:func:`plan` on the chain's :class:`Round` (its views, zones and constants)."""
    return plan(
        r.joints,
        r.ends,
        r.tip_xy,
        r.n,
        r.edge,
        r.weight,
        kappa,
        length,
        r.max_length,
        r.seg,
        left,
        r.axes,
        r.reach,
        r.friction,
        r.growth_increment,
        last,
        r.contact_tol,
        r.length_eps,
    )


@njit(cache=True)
def advance_on(
    r: Round,
    old_n: int,
    new_n: int,
    kappa: float,
    new_kappa: float,
    grow: bool,
    steer: bool,
    measure: bool,
) -> tuple[int, bool, bool, float]:
    """``VineSim.advance`` in one compiled call: grow, steer, settle, depth.

    ``r``: the chain's :class:`Round` (of the chain after growth). With ``grow``, joints
    ``old_n`` to ``new_n`` take their rest angles ``kappa w_i`` and the chain's
    constants are written (``VineSim.grow``); with ``steer`` the rest angles follow
    ``new_kappa`` (``VineSim.set_target_curvature``); then the compiled settle and, with
    ``measure`` after a converged settle, the deepest segment end or chord point (m;
    ``penetration`` without self-contact).

    Returns:
        ``(substeps, converged, failed, depth)``; ``depth`` NaN when not measured.
    """
    spring, weights, joints = r.spring, r.weights, r.joints
    if grow:
        for i in range(old_n, new_n):
            joints[i] = kappa * weights[i]
        write_chain(r.writes, spring, weights, kappa)
    if steer:
        for i in range(spring.size):
            spring[i] = new_kappa * weights[i]
    k, converged, failed = settle_substeps(*r.loop)
    depth = math.nan
    axes, reach = r.axes, r.reach
    if measure and converged and not failed:
        depth = -math.inf
        if reach.size:
            ends, tip = r.ends, r.tip_xy
            points = np.empty((new_n, 2))  # the segment ends past the base, tip last
            for i in range(new_n - 1):
                points[i, 0] = ends[i + 1, 0]
                points[i, 1] = ends[i + 1, 1]
            points[new_n - 1, 0] = tip[0]
            points[new_n - 1, 1] = tip[1]
            if r.inner:  # the chord points too: from the backbone, base first
                backbone = np.empty((new_n + 1, 2))
                backbone[0, 0], backbone[0, 1] = ends[0, 0], ends[0, 1]
                backbone[1:] = points
                points = collision_points(backbone, r.inner)
            depth = deepest_kernel(points, axes, reach)
    return k, converged, failed, depth


def make_round(
    stage: Stage,
    chain: Chain,
    axes: NDArray[np.float64],
    reach: NDArray[np.float64],
    loop: tuple,
    vine: VineConfig,
) -> Round:
    """The :class:`Round` of ``chain`` in ``stage``: its views, the zones and ``loop``.

    Args:
        stage: The pool stage the chain is written into.
        chain: The chain's constants.
        axes: The sim's safe zones' centre lines (K, 4; m).
        reach: Their safe radii (K,; m).
        loop: The arguments of :func:`~vine_mujoco.physics.settle_loop.settle_substeps`.
        vine: The vine's parameters.
    """
    n = chain.n
    tol = Tolerances.of(vine)
    return Round(
        chain.writes,
        chain.params.weights,
        stage.spring,
        stage.joints,
        stage.ends,
        stage.tip_xy,
        axes,
        reach,
        loop,
        n,
        float(chain.params.edges[n - 1]),
        float(chain.params.weights[n - 1]),
        float(vine.max_length),
        float(vine.segment_length),
        float(vine.tip_friction),
        float(vine.growth_increment),
        float(tol.contact),
        float(tol.length_eps),
        int(stage.chord_points),
    )
