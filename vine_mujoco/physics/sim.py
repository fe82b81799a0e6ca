"""The growing vine in MuJoCo: ``VineSim`` owns the ``MjModel`` / ``MjData`` pair.

Growth: preallocated pool, not recompilation. Both were measured on this project's
2-core machines (``python scripts/measure_growth.py``, MuJoCo 4.0.1, mean of repeats):

===========================  ==========  ==========  ===========
growth by one segment        10 segs     30 segs     50 segs
===========================  ==========  ==========  ===========
``spec.recompile``           1.63 ms     2.22 ms     3.40 ms
pool activation (this code)  0.041 ms    0.042 ms    0.044 ms
===========================  ==========  ==========  ===========

``spec.recompile`` also returns new model/data objects (a renderer must be rebuilt),
and its cost alone would exceed the 1 ms budget of a control step at 50 segments.
The pool is sized for ``VineConfig.max_length``, in stages of ``SimConfig.pool_stage``
segments (each stage a model compiled on first use and kept, the smallest that holds
the vine is stepped: an ``mj_step`` costs the whole pool); growing writes the new segment
lengths (``body_pos``, ``geom_size``, ``geom_pos``), joint stiffness/rest angles and
tendon coefficients into the compiled model, and switches the new segments'
collisions on (their contact pairs' ``pair_margin``; with self-contact, their collision
bits). No ``mj_setConst`` is needed: segment masses sit at the hinges and
do not change with length. A fixed-size model also keeps ``mujoco.rollout`` /
batched stepping open.

Quasi-static settling. Segments are nearly massless (``SimConfig.segment_mass``), and
every joint and bending tendon carries the armature ``h^2 K`` (its stiffness times the
squared timestep), so the mass matrix is ``M + h^2 K``; an Euler step from rest then
moves the joints by ``(K + M / h^2)^-1 f``, a Newton step on the strain energy. Each
substep starts from rest (velocities zeroed) and the control step is settled when no
joint moves by more than ``SimConfig.tolerance`` in a substep, or after one substep when
no contact is active or reachable (the energy is then quadratic: the step is exact).
Contacts use
``solref = (h, 1)`` (below MuJoCo's ``refsafe`` floor of ``2 h``, so the flag is off):
from rest, that removes a contact's penetration in one substep; MuJoCo's stiffest
impedance (``solimp`` 0.9999) keeps the resting penetration below about 0.2 mm (median
0.06 mm over a random walk in contact; 0.999 let contacts creep). Measured on this
project's machines (``vine-mujoco bench``): this replaced MuJoCo's ``discrete``
integrator (metric ``M + h D + h^2 K`` rebuilt and factorised every step, 80 us of a
220 us step at 50 segments); a control step in contact takes 3.3 substeps (3.5
before). The armature must be in the model when it is compiled: the contacts'
regularisation comes from the compile-time mass matrix (compiled with the 1e-8 mass
alone, contacts were too soft to hold the vine). The PGS solver diverges on this
chain; the base scene uses Newton. Between substeps, the tunnelling check, the cut-back
and the convergence test are compiled code (:mod:`vine_mujoco.physics.sweep`, numba): in numpy
they cost more than the physics. The substep loop itself is compiled too, calling
libmujoco's ``mj_step`` directly (:mod:`vine_mujoco.physics.libmujoco`): a settle is one call
from Python, with the same trajectory as the Python loop (tested), which stays for
benchmarks that log substeps and wherever the direct calls are not to be trusted
(untested MuJoCo, error guard not built, ``VINE_MUJOCO_DIRECT=0``; a warning says so,
once per process). A MuJoCo error raises ``mujoco.FatalError`` on both paths.

The growth rule (:func:`vine_mujoco.core.growth.grow_step`, shared with the analytic
model) asks a model for two things per round: its plan (:meth:`VineSim.plan_round`) and
a settle after growing and steering (:meth:`VineSim.advance`). Here each is one compiled
call on views of the stage's model and data kept on the :class:`~.stage.Stage` (the
bindings make a new array object on every attribute access): the same numbers as the
generic composition of the model's own methods, which the analytic model runs (tests
compare them state by state).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
from numba import njit, types
from numba.experimental import structref
from numpy.typing import NDArray

from vine_mujoco.config import (
    Obstacle,
    SceneObstacle,
    SimConfig,
    VineConfig,
    check_finite,
    check_length,
    check_nonnegative,
    segments_for_length,
)
from vine_mujoco.config.physical import check_contact, check_obstacles, check_self_contact
from vine_mujoco.core.compiled import EntryPoints
from vine_mujoco.core.contacts import contact_record
from vine_mujoco.core.geometry import deepest_kernel, nearest_gap
from vine_mujoco.core.growth import (
    CONTACT_TOL,
    LENGTH_EPS,
    GrowthStep,
    SafeZones,
    SettleInfo,
    grow_step,
    plan_round_kernel,
)
from vine_mujoco.core.zones import SELF_SKIP, check_start_clear, safe_zones
from vine_mujoco.physics.libmujoco import warn_python_loop
from vine_mujoco.physics.mjcf import export_model
from vine_mujoco.physics.stage import Chain, Stage, chain_constants, compile_stage
from vine_mujoco.physics.sweep import (
    SETTLED,
    STUCK,
    after_substep,
    contact_rows,
    settle_substeps,
    write_chain,
)

_CHAIN_CACHE_SIZE = 1024


@njit(cache=True)
def _growth_points(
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
    """:meth:`VineSim.growth_path` from the tip segment's start ``(x, y)`` (compiled).

    The tip segment fills up to a whole segment, then new ones join (the last
    partial); joints laid by growth rest at ``kappa w`` (Voronoi lengths w, paper Eq. 3).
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
"""Longest run numpy sums in one block (its ``PW_BLOCKSIZE``); :func:`_pairwise_sum`'s limit."""


@njit(cache=True)
def _pairwise_sum(a: NDArray, lo: int, n: int) -> float:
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
def _plan(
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
) -> tuple[bool, float, bool]:
    """:meth:`VineSim.plan_round` in one compiled call (the generic one's arithmetic).

    ``joints``, ``ends``, ``tip``: the stage's views of the joint angles, the segments'
    starts and the tip; ``edge`` and ``weight``: the tip segment's length and Voronoi
    length.
    """
    x, y = tip[0], tip[1]
    if nearest_gap(x, y, axes, reach) > left + CONTACT_TOL:
        return False, left, False
    push = _push_heading(joints, n, edge, weight)
    path = _growth_path(joints, ends, tip, n, kappa, length, max_length, seg, left)
    u, blocked = plan_round_kernel(
        x, y, push, path, axes, reach, left, friction, growth_increment, last
    )
    return True, u, blocked


@njit(cache=True)
def _push_heading(joints: NDArray, n: int, edge: float, weight: float) -> float:
    """:meth:`VineSim.push_heading` from the joint angles (compiled, the same numbers)."""
    return _pairwise_sum(joints, 0, n) + 0.5 * joints[n - 1] * edge / weight


@njit(cache=True)
def _growth_path(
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
    """:meth:`VineSim.growth_path` from the stage's views (compiled, the same numbers)."""
    new_length = min(length + ds, max_length)
    x0, y0 = (ends[n - 1, 0], ends[n - 1, 1]) if n > 1 else (0.0, 0.0)
    need = max(1, math.ceil(new_length / seg - 1e-9))  # segments_for_length
    heading = _pairwise_sum(joints, 0, n)  # tip_heading
    return _growth_points(x0, y0, tip[0], tip[1], heading, kappa, new_length, seg, n, need)


@structref.register
class _RoundType(types.StructRef):
    """numba's type of :class:`Round` (its fields' types, literals made plain)."""

    def preprocess_fields(self, fields: tuple) -> tuple:
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class Round(structref.StructRefProxy):
    """What :func:`_advance` reads of one chain in one stage, as one compiled struct.

    Built once per chain (with its settle's arguments), so that a growth round passes
    one argument instead of forty arrays, each of which numba would otherwise convert
    on every call (about 10 us a round in an env step). Fields: the chain's ``writes``
    and ``weights``; the stage's views ``spring``, ``joints``, ``ends``, ``tip_xy``;
    the safe zones ``axes`` and ``reach``; ``loop``, the arguments of
    :func:`~vine_mujoco.physics.sweep.settle_substeps`; and for :func:`_plan`, the
    chain's segments ``n``, its tip segment's length ``edge`` and Voronoi length
    ``weight``, and the vine's ``max_length``, segment length ``seg``, tip
    ``friction`` and ``growth_increment``.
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
]
structref.define_proxy(Round, _RoundType, _ROUND_FIELDS)


@njit(cache=True)
def _tip_gap_on(r: Round) -> float:
    """:meth:`VineSim.tip_gap` on the chain's :class:`Round` (its tip view and zones)."""
    return nearest_gap(r.tip_xy[0], r.tip_xy[1], r.axes, r.reach)


@njit(cache=True)
def _plan_on(
    r: Round, kappa: float, length: float, left: float, last: bool
) -> tuple[bool, float, bool]:
    """:func:`_plan` on the chain's :class:`Round` (its views, zones and constants)."""
    return _plan(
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
    )


@njit(cache=True)
def _advance(
    r: Round,
    old_n: int,
    new_n: int,
    kappa: float,
    new_kappa: float,
    grow: bool,
    steer: bool,
    measure: bool,
) -> tuple[int, bool, bool, float]:
    """:meth:`VineSim.advance` in one compiled call: grow, steer, settle, depth.

    ``r``: the chain's :class:`Round`. With ``grow``, the new joints take their rest
    angles ``kappa w_i`` and the chain's constants are written (:meth:`VineSim.grow`);
    with ``steer`` the rest angles follow ``new_kappa``
    (:meth:`VineSim.set_target_curvature`); then the compiled settle and, with
    ``measure`` after a converged settle, the deepest segment end
    (:meth:`VineSim.penetration` without self-contact).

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
            depth = deepest_kernel(points, axes, reach)
    return k, converged, failed, depth


@dataclass(frozen=True)
class VineState:
    """A restorable snapshot of the simulated vine."""

    length: float
    kappa_target: float
    qpos: NDArray[np.float64]


class VineSim(SafeZones):
    """A planar growing vine robot simulated in MuJoCo.

    Args:
        vine: Physical parameters (segment length, gamma1, gamma2, radius, max length).
        obstacles: Circular obstacles as :class:`Obstacle` or ``(x, y, r)`` triples.
        length: Initial length (m), in ``(0, vine.max_length]``.
        kappa: Initial target curvature (1/m). The vine starts on its free arc and
            settles (a no-op unless the arc meets an obstacle).
        sim: Numerical settings.
        contact: Collision geometry: ``"ends"`` (default) puts a sphere of the robot
            radius at every segment end, exactly the paper's Eq. 4 constraint;
            ``"chords"`` makes the segment capsules collide. Capsules sliding over an
            obstacle hand the contact from one capsule to the next across the shared
            joint, which makes settling chatter (about 10x more substeps), so the
            paper's form is the default.
        self_contact: The vine's own laid body is an obstacle for the rest of it:
            segment ends :data:`~vine_mujoco.core.zones.SELF_SKIP` or more segments
            apart keep ``2 r_r`` between them (MuJoCo contacts between the spheres, the
            settle's conservative advancement, and the tip-growth rule's circles).
            Off by default, as in the paper's model. Needs ``contact="ends"``.

    Example:
        >>> sim = VineSim(length=1.0, kappa=0.0)
        >>> sim.step(ds=0.1, dkappa=0.02)
    """

    vine: VineConfig
    """Physical parameters."""
    contact: str
    """Collision geometry, ``"ends"`` or ``"chords"``."""
    self_contact: bool
    """Whether the vine collides with itself."""
    sim_config: SimConfig
    """Numerical settings."""
    obstacles: tuple[SceneObstacle, ...]
    """The obstacles."""
    substep_log: list[tuple[float, float, NDArray, NDArray]] | None
    """For benchmarks: when a list, :meth:`settle` appends (length, kappa_t, qpos,
    qacc_warmstart) at the start of every substep (the warm start is the solver's
    starting point: a step is reproduced only with it)."""
    _stages: dict[int, Stage]
    """The compiled pool stages by size (see :mod:`vine_mujoco.physics.stage`)."""
    _stage: Stage
    """The stage the vine is in."""
    _chains: dict[tuple[int, float], Chain]
    """Chain constants by (stage size, length), a bounded cache."""
    _chain_now: Chain | None
    """The constants written into the current stage (None before the first reset)."""
    _length: float
    """Current length (m)."""
    _kappa: float
    """Current target curvature (1/m)."""
    _contacts_current: bool
    """Whether ``data``'s contacts belong to the current state."""

    def __init__(
        self,
        vine: VineConfig | None = None,
        obstacles: Iterable[Obstacle | Sequence[float]] = (),
        length: float = 1.0,
        kappa: float = 0.0,
        sim: SimConfig | None = None,
        contact: str = "ends",
        self_contact: bool = False,
    ) -> None:
        self.vine = vine if vine is not None else VineConfig()
        self.contact = check_contact(contact)
        self.self_contact = check_self_contact(self_contact, self.contact, self.vine)
        self.sim_config = sim if sim is not None else SimConfig()
        self.obstacles = check_obstacles(obstacles, self.vine.robot_radius)
        self._axes, self._reach = safe_zones(self.obstacles, self.vine.robot_radius)
        self.substep_log = None
        self._stages = {}
        self._chains = {}
        self._exact_chains: dict[tuple[int, float], Chain] = {}  # the same, by exact length
        self._stage = self._use_stage(self._stage_for(1))
        self._chain_now = None
        self._round_now: Round | None = None  # the Round of _chain_now (None: no direct calls)
        self._settle_args: dict[Chain, tuple] = {}
        self._advance_entries = EntryPoints(_advance)
        self._plan_entries = EntryPoints(_plan_on)
        self._gap_entries = EntryPoints(_tip_gap_on)
        self._contact_entries = EntryPoints(contact_rows)
        self._length = 0.0
        self._kappa = 0.0
        self._contacts_current = False
        self.reset(length, kappa)

    # --- construction ----------------------------------------------------------------
    def _stage_for(self, n_segments: int) -> int:
        """Pool size of the smallest stage that holds ``n_segments``."""
        step = self.sim_config.pool_stage
        return min(self.vine.max_segments, -(-n_segments // step) * step)

    def _use_stage(self, n_pool: int) -> Stage:
        """Make the ``n_pool``-segment stage current (compiled on first use, then kept).

        Its state is cleared; the caller puts the vine into it.
        """
        current = getattr(self, "_stage", None)
        if current is not None and current.n_pool == n_pool:
            return current
        stage = self._stages.get(n_pool)
        if stage is None:
            stage = compile_stage(
                self.vine, self.obstacles, self.sim_config, self.contact, n_pool, self.self_contact
            )
            self._stages[n_pool] = stage
        self._stage = stage
        stage.clear()
        return stage

    def _chain(self, length: float) -> Chain:
        """The model constants of a vine of ``length`` in the current stage (cached).

        Lengths repeat (a vine grows in equal steps, planners revisit states), so the
        per-segment arrays are computed once per stage and length.
        """
        exact = (self._stage.n_pool, length)
        chain = self._exact_chains.get(exact)  # a length seen before: no rounding (1 us)
        if chain is None:
            key = (self._stage.n_pool, round(length, 9))
            chain = self._chains.get(key)
            if chain is None:
                if len(self._chains) >= _CHAIN_CACHE_SIZE:
                    self._chains.clear()
                    self._exact_chains.clear()
                    self._settle_args.clear()
                chain = chain_constants(self._stage, length, self.vine, self.sim_config)
                self._chains[key] = chain
            if len(self._exact_chains) >= 4 * _CHAIN_CACHE_SIZE:  # many lengths a key
                self._exact_chains.clear()
            self._exact_chains[exact] = chain  # the chain its rounded length maps to
        return chain

    def _apply(self, chain: Chain) -> None:
        """Write the per-segment constants of ``chain`` into the compiled model.

        The rest angles follow the current target curvature (``kappa_t w_i``).
        """
        write_chain(chain.writes, self._stage.spring, chain.params.weights, self._kappa)
        self._chain_now = chain
        self._round_now = self._settle_arguments(chain)[5]

    # --- state -----------------------------------------------------------------------
    def reset(self, length: float, kappa: float = 0.0) -> SettleInfo:
        """Place the vine on its free arc (``length``, target ``kappa``), then settle."""
        length = self._check_length("length", length)
        kappa = check_finite("kappa", kappa)
        self._length, self._kappa = length, kappa
        self._use_stage(self._stage_for(segments_for_length(length, self.vine.segment_length)))
        self._apply(self._chain(length))
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self._stage.qadr] = kappa * self._chain_now.params.weights
        mujoco.mj_kinematics(self.model, self.data)
        self._check_start_clear()
        return self.settle()

    def _check_start_clear(self) -> None:
        """Raise if the free arc the vine starts on cuts into an obstacle (or itself)."""
        check_start_clear(
            self.points(),
            self._axes,
            self._reach,
            self.vine.robot_radius,
            self.self_contact,
            self._length,
            self._kappa,
        )

    def get_state(self) -> VineState:
        """A snapshot to restore with :meth:`set_state`."""
        return VineState(self._length, self._kappa, self.joint_angles())

    def set_state(self, state: VineState) -> None:
        """Restore a snapshot taken by :meth:`get_state` (velocities are zero).

        ``state.qpos`` holds at least the active joints' angles, base first.
        """
        n = segments_for_length(state.length, self.vine.segment_length)
        if np.size(state.qpos) < n:
            raise ValueError(f"state.qpos must hold {n} joint angles, got {np.size(state.qpos)}")
        self._use_stage(self._stage_for(n))
        self._length, self._kappa = state.length, state.kappa_target
        self._apply(self._chain(state.length))
        self.data.qpos[:] = 0.0
        self.data.qpos[self._stage.qadr[:n]] = np.asarray(state.qpos)[:n]
        self.data.qvel[:] = 0.0
        mujoco.mj_forward(self.model, self.data)
        self._contacts_current = True

    # --- actions ---------------------------------------------------------------------
    def grow(self, ds: float) -> None:
        """Extend the vine at the tip by ``ds`` metres (does not settle).

        As an everting vine, only the tip moves: the tip segment lengthens and, past
        ``segment_length``, new segments join at the tip, leaving it along the target
        curvature. Joints already laid keep their angles.

        Raises:
            ValueError: If ``ds`` is negative/NaN or the vine would exceed ``max_length``.
        """
        ds = check_nonnegative("ds", ds)
        if ds == 0.0:
            return
        new_length = self._check_length("length + ds", self._length + ds)
        old_n = self.n_segments
        need = segments_for_length(new_length, self.vine.segment_length)
        if need > self.n_pool:
            self._move_to_stage(need)
        chain = self._chain(new_length)
        if chain.n > old_n:
            self._stage.joints[old_n : chain.n] = (
                self._kappa * chain.params.weights[old_n : chain.n]
            )
        self._apply(chain)
        self._length = new_length

    def _move_to_stage(self, need: int) -> None:
        """Move the vine as it is into the smallest stage of ``need`` segments or more."""
        old_n = self.n_segments
        q = self.joint_angles()
        self._use_stage(self._stage_for(need))
        self._apply(self._chain(self._length))
        self.data.qpos[self._stage.qadr[:old_n]] = q

    def steer(self, dkappa: float) -> None:
        """Change the target curvature of the whole body by ``dkappa`` (1/m; does not settle)."""
        dkappa = check_finite("dkappa", dkappa)
        if dkappa != 0.0:  # the rest angles already follow kappa_t
            self.set_target_curvature(self._kappa + dkappa)

    def set_target_curvature(self, kappa: float) -> None:
        """Set the target curvature kappa_t of the whole body (1/m; does not settle)."""
        kappa = self._check_kappa(kappa)
        self._kappa = kappa
        self._stage.spring[:] = kappa * self._chain_now.params.weights

    def _check_kappa(self, kappa: float) -> float:
        kappa = check_finite("kappa", kappa)
        if abs(kappa) > self.vine.max_curvature:
            limit = self.vine.max_curvature
            raise ValueError(
                f"kappa must be in [-{limit:.4g}, {limit:.4g}] 1/m (a segment of "
                f"{self.vine.segment_length:g} m turns by at most pi), got {kappa!r}"
            )
        return kappa

    def advance(
        self, u: float, dkappa: float, steer: bool, measure: bool
    ) -> tuple[SettleInfo, float]:
        """:meth:`SafeZones.advance <vine_mujoco.core.growth.SafeZones.advance>`.

        The same in one compiled call (:func:`_advance`) on the compiled settle (growth
        into a larger pool stage moves the vine there first, as :meth:`grow` does), but
        for self-contact and settles that run in Python (a bench logging substeps, or no
        trusted direct calls), which take the generic path. The argument checks of
        :meth:`grow` and :meth:`steer` come first. A test checks both paths give the same
        states.
        """
        st = self._stage
        if st.direct is None or self.substep_log is not None or self.self_contact:
            return SafeZones.advance(self, u, dkappa, steer, measure)
        old, length = self._chain_now, self._length
        chain, grow = old, u > LENGTH_EPS
        if grow:
            max_length = self.vine.max_length
            if type(u) is float and length + u <= max_length + 1e-9:  # valid: no checks
                length = min(length + u, max_length)  # as check_length returns it
            else:
                length = self._check_length("length + ds", length + check_nonnegative("ds", u))
            need = segments_for_length(length, self.vine.segment_length)
            if need > st.n_pool:  # into a larger stage first, then as in grow()
                self._move_to_stage(need)
                st, old = self._stage, self._chain_now
                if st.direct is None:  # a stage built where direct calls are off
                    return SafeZones.advance(self, u, dkappa, steer, measure)
            chain = self._chain(length)
        kappa = new_kappa = self._kappa
        if steer:
            if type(dkappa) is not float or not math.isfinite(dkappa):  # else valid as it is
                dkappa = check_finite("dkappa", dkappa)
            steer = dkappa != 0.0  # steer(0) writes nothing
            if steer:
                new_kappa = kappa + dkappa
                if not abs(new_kappa) <= self.vine.max_curvature:
                    self._check_kappa(new_kappa)
        r = self._round_now if chain is old else self._settle_arguments(chain)[5]
        args = (
            r,
            old.n,
            chain.n,
            float(kappa),
            float(new_kappa),
            grow,
            steer,
            measure,
        )
        # one Round type per stage (see EntryPoints)
        k, converged, failed, depth = self._advance_entries.entry(st.n_pool, args)(*args)
        self._length, self._kappa, self._chain_now, self._round_now = length, new_kappa, chain, r
        self._contacts_current = converged
        if failed:
            raise st.settle_loop.direct.error()
        return SettleInfo(k, converged), depth

    def _settle_arguments(self, ch: Chain) -> tuple:
        """``(stage, chain, check, loop, tol, round)`` of a settle of the chain ``ch`` (cached).

        ``check``: what :func:`vine_mujoco.physics.sweep.check_substep` needs besides
        the state (both loops); ``loop``: the compiled loop's arguments and ``round``
        the chain's :class:`Round` (both None without trusted direct calls); ``tol``:
        the velocity tolerance. Kept per chain, as the chains are (a chain belongs to
        one stage).
        """
        st = self._stage
        cached = self._settle_args.get(ch)
        if cached is None or cached[0] is not st:
            cfg = self.sim_config
            tol = cfg.tolerance / st.model.opt.timestep
            check = (
                st.q0,
                ch.edges,
                ch.s_joint,
                ch.s_end,
                st.oaxes,
                st.oreach,
                cfg.max_penetration,
                self.contact == "chords",
                2.0 * self.vine.robot_radius if self.self_contact else 0.0,
                SELF_SKIP,
                *st.work,
            )
            loop = round_ = None
            if st.direct is not None:
                loop = (*st.direct, st.qpos, st.qvel, tol, cfg.max_substeps, *check)
                v, n = self.vine, ch.n
                round_ = Round(
                    ch.writes,
                    ch.params.weights,
                    st.spring,
                    st.joints,
                    st.ends,
                    st.tip_xy,
                    self._axes,
                    self._reach,
                    loop,
                    n,
                    float(ch.params.edges[n - 1]),
                    float(ch.params.weights[n - 1]),
                    float(v.max_length),
                    float(v.segment_length),
                    float(v.tip_friction),
                    float(v.growth_increment),
                )
            cached = self._settle_args[ch] = (st, ch, check, loop, tol, round_)
        return cached

    def settle(self) -> SettleInfo:
        """Step MuJoCo from rest until the vine reaches its quasi-static equilibrium.

        Each substep starts from rest and is a Newton step on the strain energy, exact
        when no contact is active or reachable (the energy is quadratic in the joint
        angles: the settle then ends after that substep). MuJoCo only
        constrains contacts that exist at the start of a step: a long step could carry
        the vine into, or clean through, an obstacle it was not yet touching. So each
        substep is checked by conservative advancement: if the straight path of any
        collision point (segment ends; chord midpoints too for ``contact="chords"``)
        passes deeper than ``SimConfig.max_penetration`` into an obstacle, the substep
        is cut back (regula falsi on its fraction; hinge angles interpolate linearly)
        to where the first new point lands just inside, and the next substep then
        respects that contact.

        Raises:
            mujoco.FatalError: MuJoCo failed in a step (e.g. out of stack memory), on
                the compiled loop as on the Python one.
        """
        st = self._stage
        log = self.substep_log
        cached = self._settle_arguments(self._chain_now)
        if cached[3] is not None and log is None:
            k, converged, failed = settle_substeps(*cached[3])
            self._contacts_current = converged
            if failed:
                raise st.settle_loop.direct.error()
            return SettleInfo(k, converged)
        check, tol = cached[2], cached[4]
        m, d = st.model, st.data
        qpos, qvel = st.qpos, st.qvel
        cfg = self.sim_config
        # The same loop in Python (a bench logging substeps, or no trusted direct calls).
        if log is None:
            warn_python_loop(st.settle_loop.reason)
        q_start = qpos.copy()
        qvel[:] = 0.0
        st.work[2][:] = 0  # no points handed on into the first substep, no stuck substep
        converged = False
        k = 0
        for k in range(1, cfg.max_substeps + 1):  # noqa: B007
            if log is not None:
                log.append((self._length, self._kappa, qpos.copy(), d.qacc_warmstart.copy()))
            mujoco.mj_step(m, d)  # leaves xpos (and ncon) at the start of the substep
            # tunnelling check / cut-back, convergence, next substep from rest
            status = after_substep(q_start, qpos, qvel, d.ncon, tol, *check)
            if status == SETTLED:
                converged = True
                break
            if status == STUCK:
                break
        # Positions of the final state; contacts and their forces stay those of the last
        # substep (it moved no joint by more than the tolerance) unless it was cut back.
        mujoco.mj_kinematics(m, d)
        self._contacts_current = converged
        return SettleInfo(k, converged)

    @property
    def settle_loop(self) -> tuple[str, str]:
        """Which loop :meth:`settle` runs, ``"compiled"`` or ``"python"``, and why.

        A settle that logs substeps (:attr:`substep_log`) always runs the Python loop.
        """
        return self._stage.settle_loop.loop, self._stage.settle_loop.reason

    def ramp_target_curvature(self, kappa: float, steps: int = 20) -> list[SettleInfo]:
        """Quasi-static continuation: ramp kappa_t to ``kappa`` in ``steps`` equal increments.

        Each increment settles; this is the protocol of the paper's obstacle figure.
        """
        kappa = check_finite("kappa", kappa)
        if int(steps) != steps or steps < 1:
            raise ValueError(f"steps must be an integer >= 1, got {steps!r}")
        start = self._kappa
        infos = []
        for k in range(1, int(steps) + 1):
            self.set_target_curvature(start + (kappa - start) * k / steps)
            infos.append(self.settle())
        return infos

    def step(self, ds: float = 0.0, dkappa: float = 0.0) -> GrowthStep:
        """One control step: grow by up to ``ds``, steer by ``dkappa``, settle.

        Growth follows the tip-growth rule of :mod:`vine_mujoco.core.growth`: free
        growth up to the first touch of an obstacle, then sliding in increments with a
        settle after each, or a stall (``blocked``) when the tip cannot advance without
        entering an obstacle. With nothing touched it is one grow, steer and settle.
        """
        v = self.vine
        if type(ds) is not float or not (0.0 <= ds and self._length + ds <= v.max_length + 1e-9):
            ds = check_nonnegative("ds", ds)  # raise unless valid (the common case skips it)
            self._check_length("length + ds", self._length + ds)
        if type(dkappa) is not float or not math.isfinite(dkappa):
            dkappa = check_finite("dkappa", dkappa)
        return grow_step(self, ds, dkappa, v.tip_friction, v.growth_increment)

    def growth_path(self, ds: float) -> NDArray[np.float64]:
        """The points the tip passes growing by ``ds`` with the body as it is (from the tip).

        The tip segment lengthens along its heading; the new segments leave at the
        target curvature (their joints' rest angles), as :meth:`grow` lays them.
        """
        ds = check_nonnegative("ds", ds)
        st, n = self._stage, self._chain_now.n
        x0, y0 = st.ends[n - 1].tolist() if n > 1 else (0.0, 0.0)
        x1, y1 = st.tip_xy.tolist()
        seg = self.vine.segment_length
        new_length = min(self._length + ds, self.vine.max_length)
        return _growth_points(
            x0,
            y0,
            x1,
            y1,
            float(st.joints[:n].sum()),  # the tip heading
            self._kappa,
            new_length,
            seg,
            n,
            segments_for_length(new_length, seg),
        )

    def plan_round(
        self,
        left: float,
        axes: NDArray[np.float64],
        reach: NDArray[np.float64],
        friction: float,
        growth_increment: float,
        last: bool,
    ) -> tuple[bool, float, bool]:
        """:meth:`SafeZones.plan_round <vine_mujoco.core.growth.SafeZones.plan_round>`.

        The same numbers in one compiled call on the stage's views (tip, push heading,
        growth path, the round's plan): a test checks it against the generic one.
        """
        st, ch = self._stage, self._chain_now
        p, n = ch.params, ch.n
        if n > PAIRWISE_BLOCK:  # numpy sums the heading in halves: the generic path
            return SafeZones.plan_round(self, left, axes, reach, friction, growth_increment, last)
        v = self.vine
        if (
            axes is self._axes
            and reach is self._reach
            and friction == v.tip_friction
            and growth_increment == v.growth_increment
        ):
            r = self._round_now
            if r is not None:  # the chain's Round holds all but these (one Round type a stage)
                args = (r, float(self._kappa), float(self._length), float(left), bool(last))
                return self._plan_entries.entry(st.n_pool, args)(*args)
        args = (
            st.joints,
            st.ends,
            st.tip_xy,
            n,
            float(p.edges[n - 1]),
            float(p.weights[n - 1]),
            float(self._kappa),
            float(self._length),
            float(self.vine.max_length),
            float(self.vine.segment_length),
            float(left),
            axes,
            reach,
            float(friction),
            float(growth_increment),
            bool(last),
        )
        return _plan(*args)

    def tip_gap(self, axes: NDArray[np.float64], reach: NDArray[np.float64]) -> float:
        """:meth:`SafeZones.tip_gap <vine_mujoco.core.growth.SafeZones.tip_gap>`.

        One compiled call on the chain's :class:`Round` for the sim's own zones.
        """
        if axes is self._axes and reach is self._reach:
            r = self._round_now
            if r is not None:
                return self._gap_entries.entry(self._stage.n_pool, (r,))(r)
        return SafeZones.tip_gap(self, axes, reach)

    # --- queries ---------------------------------------------------------------------
    @property
    def model(self) -> mujoco.MjModel:
        """The compiled model of the current pool stage."""
        return self._stage.model

    @property
    def data(self) -> mujoco.MjData:
        """Its data."""
        return self._stage.data

    @property
    def n_pool(self) -> int:
        """Segments in the current pool stage."""
        return self._stage.n_pool

    @property
    def length(self) -> float:
        """Current length s (m)."""
        return self._length

    @property
    def target_curvature(self) -> float:
        """Current target curvature kappa_t (1/m)."""
        return self._kappa

    @property
    def n_segments(self) -> int:
        """Number of active segments."""
        return self._chain_now.n

    def joint_angles(self) -> NDArray[np.float64]:
        """Angles q_i of the active joints (rad), base first."""
        return self._stage.joints[: self._chain_now.n].copy()

    def curvatures(self) -> NDArray[np.float64]:
        """Discrete curvature ``q_i / w_i`` at each active joint (1/m), base first."""
        n = self.n_segments
        return self.data.qpos[self._stage.qadr[:n]] / self._chain_now.params.weights[:n]

    def points(self) -> NDArray[np.float64]:
        """Backbone points: each active segment's start, then the tip; shape (n + 1, 2)."""
        st, n = self._stage, self._chain_now.n
        pts = np.empty((n + 1, 2))
        pts[:n] = st.ends[:n]
        pts[n] = st.tip_xy
        return pts

    def tip(self) -> NDArray[np.float64]:
        """Tip position (x, y) in metres."""
        return self._stage.tip_xy.copy()

    def tip_heading(self) -> float:
        """Heading of the tip segment (rad from +x toward +y)."""
        return float(self._stage.joints[: self._chain_now.n].sum())

    def push_heading(self) -> float:
        """Heading the growing tip pushes along (``GrowthModel.push_heading``, rad).

        The tangent at the tip of the arc the chain discretises: the tip chord's heading
        plus half its turn, ``q_n e_n / (2 w_n)`` (the chord of an arc lags its end
        tangent by half the arc's turn). On the free arc it is ``kappa_t s``, the
        analytic model's tip heading, so both backends judge a stall alike.
        """
        ch = self._chain_now
        n = ch.n
        q = self._stage.joints[:n]
        p = ch.params
        return float(q.sum()) + 0.5 * float(q[n - 1]) * float(p.edges[n - 1]) / float(
            p.weights[n - 1]
        )

    def contacts(self) -> list[dict]:
        """Active contacts, with the analytic model's keys (``contact_record``).

        Keys: ``segment``, ``obstacle``, ``with_segment``, ``distance_m``, ``point``,
        ``normal_force_N``; ``segment`` i touches with its end (``contact="ends"``) or
        its capsule; a self-contact has ``obstacle`` None and ``with_segment`` j.
        """
        st = self._stage
        d = st.data
        if not self._contacts_current:
            mujoco.mj_forward(st.model, d)
            self._contacts_current = True
        args = st.contact_args
        if args is not None:  # read from the data's memory in one call (the same numbers)
            rows = self._contact_entries.entry(st.n_pool, args)(*args).tolist()
            return [
                contact_record(
                    int(seg),
                    None if ob < 0 else int(ob),
                    dist,
                    (x, y),
                    force,
                    with_segment=None if other < 0 else int(other),
                )
                for seg, ob, other, dist, x, y, force in rows
            ]
        if d.ncon == 0:
            return []
        con = d.contact
        seg_of, ob_of, efc_force = st.seg_of_geom, st.obstacle_of_geom, d.efc_force
        out: list[dict] = []
        rows = zip(
            con.geom.tolist(),
            con.dist.tolist(),
            con.pos.tolist(),
            con.efc_address.tolist(),
            strict=True,
        )
        for (g1, g2), dist, point, adr in rows:
            # Frictionless contacts (condim 1): one constraint row each, whose force is
            # the normal force (what mj_contactForce returns first; tested).
            force = float(efc_force[adr]) if adr >= 0 else 0.0
            seg = seg_of.get(g1, seg_of.get(g2))
            ob = ob_of.get(g1, ob_of.get(g2))
            if seg is not None and ob is not None:
                out.append(contact_record(seg, ob, dist, point, force))
            elif g1 in seg_of and g2 in seg_of:  # self-contact, between two spheres
                a, b = sorted((seg_of[g1], seg_of[g2]))
                out.append(contact_record(a, None, dist, point, force, with_segment=b))
        return out

    def warnings(self) -> dict[str, int]:
        """MuJoCo warnings raised so far (name -> count); empty when none."""
        out = {}
        for i, w in enumerate(self.data.warning):
            if w.number:
                out[mujoco.mjtWarning(i).name] = int(w.number)
        return out

    def export(self, path: str) -> str:
        """Write the current vine (its equilibrium as keyframe ``current``) as standalone MJCF."""
        return str(
            export_model(
                path,
                self.vine,
                self.obstacles,
                self._length,
                self._kappa,
                qpos=np.pad(self.joint_angles(), (0, self.vine.max_segments - self.n_segments)),
                sim=self.sim_config,
                contact=self.contact,
                self_contact=self.self_contact,
            )
        )

    # --- helpers ---------------------------------------------------------------------
    def _check_length(self, name: str, length: float) -> float:
        return check_length(name, length, self.vine.max_length)
