"""The growing vine in MuJoCo: :class:`VineSim` owns the ``MjModel`` / ``MjData`` pair.

A planar chain of hinged capsules (:mod:`~vine_mujoco.physics.mjcf`) in pools of
preallocated segments (:mod:`~vine_mujoco.physics.stage`): growing writes the new
segments' constants into the compiled model, it never recompiles
(:mod:`~vine_mujoco.physics.pool`). A control step follows the tip-growth rule shared with
the analytic model (:func:`vine_mujoco.core.growth.grow_step`), asking for each round's
plan and settle in one compiled call each (:mod:`~vine_mujoco.physics.rounds`); a settle
steps MuJoCo from rest to the quasi-static equilibrium of the strain energy (paper Eq. 3)
with the contact constraints of Eq. 4 (:mod:`~vine_mujoco.physics.settling`). ``VineSim``
is composed of :class:`~vine_mujoco.physics.pool.StagePool` (its state and growth
writes), :class:`~vine_mujoco.physics.settling.Settling` and
:class:`~vine_mujoco.physics.queries.Queries`.

Units: lengths and positions in m, curvatures in 1/m, angles in rad, forces in N. Invalid
arguments raise ``ValueError``; a MuJoCo error raises ``mujoco.FatalError``, with the
compiled settle as with the Python one.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import (
    Obstacle,
    SimConfig,
    VineConfig,
    check_finite,
    check_nonnegative,
    segments_for_length,
)
from vine_mujoco.config.obstacles import BasePose, as_base, check_obstacles
from vine_mujoco.config.physical import check_contact, check_self_contact
from vine_mujoco.core.compiled import EntryPoints
from vine_mujoco.core.frames import Posed, obstacles_to_vine
from vine_mujoco.core.growth import GrowthStep, SafeZones, SettleInfo, Tolerances, grow_step
from vine_mujoco.core.zones import check_start_clear, chord_points, safe_zones
from vine_mujoco.physics.contacts import contact_rows
from vine_mujoco.physics.queries import Queries
from vine_mujoco.physics.rounds import (
    PAIRWISE_BLOCK,
    advance_on,
    growth_points,
    plan,
    plan_on,
    tip_gap_on,
)
from vine_mujoco.physics.settling import Settling


@dataclass(frozen=True)
class VineState:
    """A restorable snapshot of the simulated vine."""

    length: float
    kappa_target: float
    qpos: NDArray[np.float64]


class VineSim(Queries, Settling, SafeZones, Posed):
    """A planar growing vine robot simulated in MuJoCo.

    Args:
        vine: Physical parameters (segment length, gamma1, gamma2, radius, max length).
        obstacles: Circular obstacles as :class:`Obstacle` or ``(x, y, r)`` triples.
        length: Initial length (m), in ``(0, vine.max_length]``.
        kappa: Initial target curvature (1/m). The vine starts on its free arc and
            settles (a no-op unless the arc meets an obstacle).
        sim: Numerical settings.
        contact: Collision geometry: ``"ends"`` (default) puts a sphere of the robot
            radius at every segment end, exactly the paper's Eq. 4 constraint (with
            segments longer than ``1.8 r_r``, spheres inside each chord too, which keep
            it out of thin walls: :func:`~vine_mujoco.core.zones.chord_points`);
            ``"chords"`` makes the segment capsules collide (capsules sliding over an
            obstacle hand the contact on across the shared joint: settles take more
            substeps).
        self_contact: The vine's own laid body is an obstacle for the rest of it:
            segment ends :data:`~vine_mujoco.core.zones.SELF_SKIP` or more segments
            apart keep ``2 r_r`` between them (MuJoCo contacts between the spheres, the
            settle's conservative advancement, and the tip-growth rule's circles).
            Off by default, as in the paper's model. Needs ``contact="ends"``.
        base: Where the base stands in the world (:class:`BasePose` or ``(x, y,
            heading)``; default the origin, heading +x). ``obstacles`` are given in the
            world and mapped into the vine's frame, where every position and heading this
            sim reports lies (:attr:`obstacles` too); ``world_points()``, ``world_tip()``
            and ``world_tip_heading()`` map them back.

    Example:
        >>> sim = VineSim(length=1.0, kappa=0.0)
        >>> sim.step(ds=0.1, dkappa=0.02)
    """

    _plan_entries: EntryPoints
    """Entry points of :func:`~vine_mujoco.physics.rounds.plan_on`, one per stage size."""
    _gap_entries: EntryPoints
    """Entry points of :func:`~vine_mujoco.physics.rounds.tip_gap_on`, one per stage size."""

    def __init__(
        self,
        vine: VineConfig | None = None,
        obstacles: Iterable[Obstacle | Sequence[float]] = (),
        length: float = 1.0,
        kappa: float = 0.0,
        sim: SimConfig | None = None,
        contact: str = "ends",
        self_contact: bool = False,
        base: BasePose | tuple[float, float, float] | None = None,
    ) -> None:
        self.vine = vine if vine is not None else VineConfig()
        self.contact = check_contact(contact)
        self.self_contact = check_self_contact(self_contact, self.contact, self.vine)
        self.sim_config = sim if sim is not None else SimConfig()
        self.base = as_base(base)
        world = check_obstacles(obstacles, self.vine.robot_radius, self.base)
        self.obstacles = obstacles_to_vine(world, self.base)  # the physics' frame
        self._axes, self._reach = safe_zones(self.obstacles, self.vine.robot_radius)
        self.tol = Tolerances.of(self.vine)
        self.chord_points = 0
        if self.contact == "ends":
            self.chord_points = chord_points(self.vine.segment_length, self.vine.robot_radius)
        self.substep_log = None
        self._stages = {}
        self._chains = {}
        self._exact_chains = {}
        self._stage = self._use_stage(self._stage_for(1))
        self._chain_now = None
        self._round_now = None
        self._settle_args = {}
        self._advance_entries = EntryPoints(advance_on)
        self._plan_entries = EntryPoints(plan_on)
        self._gap_entries = EntryPoints(tip_gap_on)
        self._contact_entries = EntryPoints(contact_rows)
        self._length = 0.0
        self._kappa = 0.0
        self._contacts_current = False
        self.reset(length, kappa)

    # --- state -----------------------------------------------------------------------
    def reset(self, length: float, kappa: float = 0.0) -> SettleInfo:
        """Place the vine on its free arc (``length``, target ``kappa``), then settle."""
        length = self._check_length("length", length)
        kappa = check_finite("kappa", kappa)
        self._length, self._kappa = length, kappa
        self._use_stage(self._stage_for(segments_for_length(length, self.vine.segment_length)))
        mujoco.mj_resetData(self.model, self.data)
        self._apply(self._chain(length))  # after the reset: the kink rest angles are ctrl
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
    def steer(self, dkappa: float) -> None:
        """Change the target curvature of the whole body by ``dkappa`` (1/m; does not settle)."""
        dkappa = check_finite("dkappa", dkappa)
        if dkappa != 0.0:  # the rest angles already follow kappa_t
            self.set_target_curvature(self._kappa + dkappa)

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
        return growth_points(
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
            float(self.tol.contact),
            float(self.tol.length_eps),
        )
        return plan(*args)

    def tip_gap(self, axes: NDArray[np.float64], reach: NDArray[np.float64]) -> float:
        """:meth:`SafeZones.tip_gap <vine_mujoco.core.growth.SafeZones.tip_gap>`.

        One compiled call on the chain's :class:`~vine_mujoco.physics.rounds.Round` for the
        sim's own zones.
        """
        if axes is self._axes and reach is self._reach:
            r = self._round_now
            if r is not None:
                return self._gap_entries.entry(self._stage.n_pool, (r,))(r)
        return SafeZones.tip_gap(self, axes, reach)
