"""The 3D planner's lattice in closed form: its nodes, their free arcs' clearances, free BFS.

VineNav3D's 26 actions move the state ``(s, k1, k2)`` on a lattice: ``s = s0 + m ds``
(``ds = growth_rate dt``, the last step cut at ``s_max``), ``k = k0 + (i, j) dk`` with
``dk = curvature_rate dt /`` :data:`STEER_DIVISIONS` (the fine actions' half step),
inside the disk ``|k| <= kappa_max``. Action ``6 a + 2 b + g`` (0-17) moves ``(i, j, m)``
by ``(2 (1 - a), 2 (1 - b), g)``, action ``18 + 2 f + g`` (18-25) one of ``i``, ``j`` by
+-1 and ``m`` by ``g`` (:func:`move_of`). In free space the fewest steps from a node to
another are therefore :func:`fewest_moves` of their index differences, and the tip is the
free arc's (paper Eq. 1-2, :func:`~vine_mujoco.reference.kinematics3d.arc_points`).

A node is *clear* when its free arc keeps :data:`FREE_MARGIN` more than ``r_r`` from every
obstacle's surface; a step is *free* when its parent and child are clear and so are the
arcs the env passes through on the way (grown at the parent's target, then steered: the
child's length at the parent's target and at the middle of the two targets). Free steps
from free nodes need no simulation: :func:`free_level` is a breadth-first search over
them, vectorised over the whole grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.task3d import Nav3DConfig
from vine_mujoco.core.geometry3d import surface_distances
from vine_mujoco.envs.spaces3d import ACTIONS3D
from vine_mujoco.reference.kinematics3d import arc_points

HOLD3D = 8
"""The action that changes nothing (no steering, no growth)."""
STEER_DIVISIONS = 2
"""Lattice cells per unit steering step ``curvature_rate dt``: every action's steering
(:data:`~vine_mujoco.envs.spaces3d.ACTIONS3D`) is a multiple of 1/2 of it."""
MOVES3D = tuple(a for a in range(len(ACTIONS3D)) if a != HOLD3D)
"""The actions the search expands, in its order."""
FREE_MARGIN = 0.025
"""Clearance (m) beyond ``r_r`` a free arc keeps for its node to be solved in closed form:
it covers the arc's sampling (every ``ds / 4``), the chain's chords and the straight growth
path between lattice nodes; nodes nearer an obstacle are simulated."""
SAMPLES_PER_STEP = 4
"""Arc samples per growth step in the clearance check."""
KEY_TOL = 1e-6
"""How near (m, 1/m) a simulated state must lie to a lattice node to be that node."""


@dataclass(frozen=True)
class Lattice3D:
    """The lattice of a task: index ranges and the map to ``(s, k)``.

    Indices: ``m`` in ``0..n_s - 1``; ``i`` in ``0..n_k1 - 1`` and ``j`` in ``0..n_k2 - 1``,
    offset by ``i0``, ``j0`` (the start's ``(i, j)``).
    """

    s0: float
    ds: float
    s_max: float
    k0: tuple[float, float]
    dk: float
    kappa_max: float
    n_s: int
    i0: int
    j0: int
    n_k1: int
    n_k2: int

    @classmethod
    def of(cls, c: Nav3DConfig, max_steps: int | None = None) -> Lattice3D:
        """The lattice of ``c``'s rates, start and limits (within ``max_steps`` steps)."""
        ds, dk = c.growth_rate * c.dt, c.curvature_rate * c.dt / STEER_DIVISIONS
        n_s = int(math.ceil((c.s_max - c.s0) / ds - 1e-9)) + 1
        lo1 = int(math.ceil((-c.kappa_max - c.k0[0]) / dk - 1e-9))
        hi1 = int(math.floor((c.kappa_max - c.k0[0]) / dk + 1e-9))
        lo2 = int(math.ceil((-c.kappa_max - c.k0[1]) / dk - 1e-9))
        hi2 = int(math.floor((c.kappa_max - c.k0[1]) / dk + 1e-9))
        if max_steps is not None:  # the box the steps reach: nothing beyond
            reach = STEER_DIVISIONS * max_steps
            n_s = min(n_s, max_steps + 1)
            lo1, lo2 = max(lo1, -reach), max(lo2, -reach)
            hi1, hi2 = min(hi1, reach), min(hi2, reach)
        return cls(
            c.s0, ds, c.s_max, c.k0, dk, c.kappa_max, n_s, -lo1, -lo2, hi1 - lo1 + 1, hi2 - lo2 + 1
        )

    @property
    def shape(self) -> tuple[int, int, int]:
        """The grid's shape ``(n_s, n_k1, n_k2)``."""
        return (self.n_s, self.n_k1, self.n_k2)

    def s_of(self, m: NDArray | int) -> NDArray:
        """Length (m) of index ``m``."""
        return np.minimum(self.s0 + np.asarray(m) * self.ds, self.s_max)

    def k_of(self, i: NDArray | int, j: NDArray | int) -> NDArray:
        """Curvature vectors (..., 2) (1/m) of indices ``(i, j)`` (grid indices)."""
        i, j = np.asarray(i), np.asarray(j)
        return np.stack(
            [self.k0[0] + (i - self.i0) * self.dk, self.k0[1] + (j - self.j0) * self.dk], -1
        )

    def in_disk(self) -> NDArray[np.bool_]:
        """Which ``(i, j)`` lie in the disk ``|k| <= kappa_max`` (n_k1, n_k2)."""
        ii, jj = np.meshgrid(np.arange(self.n_k1), np.arange(self.n_k2), indexing="ij")
        k = self.k_of(ii, jj)
        return np.hypot(k[..., 0], k[..., 1]) <= self.kappa_max + 1e-12

    def index(self, s: float, k: tuple[float, float]) -> tuple[int, int, int] | None:
        """The grid index of ``(s, k)``, or None off the lattice (within :data:`KEY_TOL`)."""
        m = round((s - self.s0) / self.ds)
        i = round((k[0] - self.k0[0]) / self.dk) + self.i0
        j = round((k[1] - self.k0[1]) / self.dk) + self.j0
        if not (0 <= m < self.n_s and 0 <= i < self.n_k1 and 0 <= j < self.n_k2):
            return None
        kk = self.k_of(i, j)
        if abs(float(self.s_of(m)) - s) > KEY_TOL or np.abs(kk - np.asarray(k)).max() > KEY_TOL:
            return None
        if math.hypot(*kk) > self.kappa_max + 1e-12:
            return None
        return (m, i, j)

    @property
    def start(self) -> tuple[int, int, int]:
        """The start's index."""
        return (0, self.i0, self.j0)


def chain_tips3d(s: NDArray, k: NDArray, segment_length: float) -> NDArray[np.float64]:
    """Tips (N, 3) of the MuJoCo vine's free rest at lengths ``s`` (N,) and targets ``k`` (N, 2).

    In the base frame (m). The free chain lays each segment, of its length ``e_i``, along
    the chord of its span of the arc (paper Eq. 2; :mod:`vine_mujoco.physics.hinges3d`):
    its end moves by ``e_i t(s_i + e_i / 2) = f(e_i) (p(s_i + e_i) - p(s_i))`` with
    ``f(e) = (|k| e / 2) / sin(|k| e / 2)``. With the whole segments of
    ``config.edge_lengths`` and the shorter tip one that is
    ``f(l) p(n l) + f(e) (p(s) - p(n l))``: off the arc's tip by about
    ``|p| (|k| l)^2 / 24`` (0.4 mm at 5 m and 0.86 1/m for ``l = 0.08``).
    """
    s = np.asarray(s, dtype=float)
    k = np.asarray(k, dtype=float)
    whole = np.maximum(np.ceil(s / segment_length - 1e-9), 1.0) - 1.0
    body = whole * segment_length
    kk = np.sqrt(np.sum(k * k, axis=-1))

    def f(e: NDArray) -> NDArray:
        x = 0.5 * kk * e
        safe = np.where(x > 1e-8, x, 1.0)
        return np.where(x > 1e-8, x / np.sin(safe), 1.0 + x * x / 6.0)

    p_body = arc_points(body, k)
    return f(segment_length)[..., None] * p_body + f(s - body)[..., None] * (
        arc_points(s, k) - p_body
    )


def free_tips3d(config: Nav3DConfig, s: NDArray, k: NDArray) -> NDArray[np.float64]:
    """World-frame tips (N, 3) of the free rest at lengths ``s`` (N,) and targets ``k`` (N, 2)."""
    base = config.base
    return base.position + chain_tips3d(s, k, config.vine.segment_length) @ base.rotation.T


def move_of(action: int) -> tuple[int, int, int]:
    """``(dm, di, dj)`` of a discrete action (:data:`~vine_mujoco.envs.spaces3d.ACTIONS3D`)."""
    r1, r2, g = ACTIONS3D[action]
    return int(g), round(r1 * STEER_DIVISIONS), round(r2 * STEER_DIVISIONS)


def fewest_moves(dm: NDArray, di: NDArray, dj: NDArray) -> NDArray[np.int64]:
    """Fewest actions that move the indices by ``(dm, di, dj)`` (any shape; -1 for ``dm < 0``).

    The lattice alone (no disk, no obstacles): a unit step moves ``i`` and ``j`` by 0 or
    +-2 each, a fine step one of them by +-1, either may grow. An odd ``|di|`` needs a
    fine step in ``i`` (and an odd ``|dj|`` one in ``j``), and two fine steps do no more
    than one unit step, so the count is ``max(|di| // 2, |dj| // 2) + |di| % 2 + |dj| % 2``
    steers, and at least ``dm`` steps (a step may grow without steering).
    """
    a, b, dm = np.abs(np.asarray(di)), np.abs(np.asarray(dj)), np.asarray(dm)
    steer = np.maximum(a // 2, b // 2) + a % 2 + b % 2
    return np.where(dm >= 0, np.maximum(steer, dm), -1).astype(np.int64)


def clearances(
    lat: Lattice3D, c: Nav3DConfig, refine: int = 1, chunk: int = 2048
) -> NDArray[np.float64]:
    """Least gap (m) of each node's free arc to the obstacles' safe zones, ``(n_s, K1, K2)``.

    The gap is the surface distance less ``r_r`` (negative inside a safe zone), the least
    over samples of the arc from the base to the node's length (every ``ds /``
    :data:`SAMPLES_PER_STEP`, and as finely below ``s0``). ``refine = 2`` evaluates the
    half-steps of the curvature grid too (``K = refine (n - 1) + 1``): index ``2 i + di`` is
    the middle of the targets ``i`` and ``i + di``. Without obstacles: all ``inf``.
    """
    k1 = lat.k0[0] + (np.arange(refine * (lat.n_k1 - 1) + 1) / refine - lat.i0) * lat.dk
    k2 = lat.k0[1] + (np.arange(refine * (lat.n_k2 - 1) + 1) / refine - lat.j0) * lat.dk
    out = np.full((lat.n_s, k1.size, k2.size), np.inf)
    if not c.obstacles:
        return out
    h = lat.ds / SAMPLES_PER_STEP
    below = np.linspace(0.0, lat.s0, max(2, int(math.ceil(lat.s0 / h)) + 1))
    above = lat.s0 + np.arange(1, (lat.n_s - 1) * SAMPLES_PER_STEP + 1) * h
    samples = np.minimum(np.concatenate([below, above]), lat.s_max)
    at_node = below.size - 1 + np.arange(lat.n_s) * SAMPLES_PER_STEP  # sample of s_m
    kk = np.stack(np.meshgrid(k1, k2, indexing="ij"), -1).reshape(-1, 2)
    inside = np.hypot(kk[:, 0], kk[:, 1]) <= lat.kappa_max + lat.dk
    rot, origin = c.base.rotation, c.base.position
    rr = c.vine.robot_radius
    flat = out.reshape(lat.n_s, -1)
    rows = np.nonzero(inside)[0]
    for start in range(0, rows.size, chunk):
        part = rows[start : start + chunk]
        pts = arc_points(samples[None, :], kk[part][:, None, :])  # (P, S, 3), vine frame
        world = origin + pts.reshape(-1, 3) @ rot.T
        dist, _ = surface_distances(world, c.obstacles)
        gap = dist.min(axis=0).reshape(part.size, samples.size) - rr
        flat[:, part] = np.minimum.accumulate(gap, axis=1)[:, at_node].T
    return out


def free_steps(
    lat: Lattice3D, c: Nav3DConfig
) -> tuple[NDArray[np.bool_], dict[int, NDArray], dict[int, NDArray]]:
    """Clear nodes ``(n_s, n_k1, n_k2)`` and, per action of :data:`MOVES3D`, its steps.

    Returns ``(clear, steps, valid)``: ``valid[a][m, i, j]``, the step ``a`` from node
    ``(m, i, j)`` lands on the lattice, in the disk; ``steps[a][m, i, j]``, it is free too
    (every arc on the way clear). A growing action at ``s_max`` grows nothing and counts
    as its non-growing twin (not valid).
    """
    disk = lat.in_disk()
    fine = clearances(lat, c, refine=2)
    clear = (fine[:, ::2, ::2] > FREE_MARGIN) & disk[None]
    steps, valid = {}, {}
    n_s, n1, n2 = lat.shape
    for a in MOVES3D:
        dm, di, dj = move_of(a)
        ok = np.zeros(lat.shape, dtype=bool)
        ps = (slice(0, n_s - dm), _src(di, n1), _src(dj, n2))
        cs = (slice(dm, n_s), _dst(di, n1), _dst(dj, n2))
        # the child clear; the child's length at the parent's target and at the middle
        mid = (cs[0], _mid(di, n1), _mid(dj, n2))
        grown = (cs[0], ps[1], ps[2])
        ok[ps] = clear[ps] & clear[cs] & clear[grown] & (fine[mid] > FREE_MARGIN)
        steps[a] = ok
        on = np.zeros(lat.shape, dtype=bool)
        on[ps] = disk[None][(slice(None), cs[1], cs[2])]
        valid[a] = on
    return clear, steps, valid


def _src(d: int, n: int) -> slice:
    return slice(max(0, -d), n - max(0, d))


def _dst(d: int, n: int) -> slice:
    return slice(max(0, d), n + min(0, d))


def _mid(d: int, n: int) -> slice:
    """The fine (half-step) index ``2 i + d`` of the parents ``i`` of :func:`_src`."""
    lo = max(0, -d)
    return slice(2 * lo + d, 2 * (n - max(0, d) - 1) + d + 1, 2)


def free_level(
    lat: Lattice3D, steps: dict[int, NDArray], seen: NDArray[np.bool_], frontier: NDArray
) -> tuple[NDArray[np.bool_], NDArray[np.int8]]:
    """One level of the free search: the unseen nodes one free step from ``frontier``.

    Args:
        lat: The lattice.
        steps: :func:`free_steps`'s free steps.
        seen: Nodes already in the table (not changed).
        frontier: The free nodes of the last level (bool grid).

    Returns:
        ``(new, action)``: the new nodes (bool grid) and, for each, the first action of
        :data:`MOVES3D` that reaches it from ``frontier`` (-1 elsewhere).
    """
    n_s, n1, n2 = lat.shape
    action = np.full(lat.shape, -1, dtype=np.int8)
    new = np.zeros(lat.shape, dtype=bool)
    for a in MOVES3D:
        dm, di, dj = move_of(a)
        ps = (slice(0, n_s - dm), _src(di, n1), _src(dj, n2))
        cs = (slice(dm, n_s), _dst(di, n1), _dst(dj, n2))
        reach = (frontier[ps] & steps[a][ps]) & ~seen[cs] & ~new[cs]
        if reach.any():
            new[cs] |= reach
            action[cs][reach] = a
    return new, action


def need_simulation(
    lat: Lattice3D,
    steps: dict[int, NDArray],
    valid: dict[int, NDArray],
    seen: NDArray[np.bool_],
    frontier: NDArray[np.bool_],
) -> NDArray[np.bool_]:
    """The nodes of ``frontier`` with a valid step that is not free to a node not ``seen``."""
    n_s, n1, n2 = lat.shape
    need = np.zeros(lat.shape, dtype=bool)
    for a in MOVES3D:
        dm, di, dj = move_of(a)
        ps = (slice(0, n_s - dm), _src(di, n1), _src(dj, n2))
        cs = (slice(dm, n_s), _dst(di, n1), _dst(dj, n2))
        need[ps] |= frontier[ps] & valid[a][ps] & ~steps[a][ps] & ~seen[cs]
    return need


def child_of(cell: tuple[int, int, int], action: int) -> tuple[int, int, int]:
    """The grid index a valid step ``action`` leads to from ``cell``."""
    dm, di, dj = move_of(action)
    return (cell[0] + dm, cell[1] + di, cell[2] + dj)


__all__ = [
    "STEER_DIVISIONS",
    "chain_tips3d",
    "free_tips3d",
    "child_of",
    "fewest_moves",
    "need_simulation",
    "FREE_MARGIN",
    "HOLD3D",
    "MOVES3D",
    "Lattice3D",
    "clearances",
    "free_level",
    "free_steps",
    "move_of",
]
