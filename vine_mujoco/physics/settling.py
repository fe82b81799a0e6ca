"""Settling the MuJoCo vine to its quasi-static equilibrium (a part of ``VineSim``).

:class:`Settling` gives :class:`~vine_mujoco.physics.sim.VineSim` its settles: one
settle (:meth:`Settling.settle`, the compiled loop of
:mod:`vine_mujoco.physics.settle_loop` or its Python twin), the growth rule's settle after
growing and steering (:meth:`Settling.advance`, one compiled call of
:func:`vine_mujoco.physics.rounds.advance_on`) and the paper's curvature ramp. Lengths
in m, curvatures in 1/m. A MuJoCo error raises ``mujoco.FatalError`` on every path;
invalid arguments raise ``ValueError``.
"""

from __future__ import annotations

import math

from vine_mujoco.config import check_finite, check_nonnegative, segments_for_length
from vine_mujoco.core.compiled import EntryPoints
from vine_mujoco.core.growth import SafeZones, SettleInfo
from vine_mujoco.physics.libmujoco import warn_python_loop
from vine_mujoco.physics.pool import StagePool
from vine_mujoco.physics.settle_loop import python_settle, settle_substeps


class Settling(StagePool):
    """Settles of the vine in its current stage (a base of ``VineSim``)."""

    _advance_entries: EntryPoints
    """Entry points of :func:`~vine_mujoco.physics.rounds.advance_on`, one per stage size."""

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
        args = self._settle_arguments(self._chain_now)[0]
        if args.loop is not None and log is None:
            k, converged, failed = settle_substeps(*args.loop)
            self._contacts_current = converged
            if failed:
                raise st.settle_loop.direct.error()
            return SettleInfo(k, converged)
        # The same loop in Python (a bench logging substeps, or no trusted direct calls).
        if log is None:
            warn_python_loop(st.settle_loop.reason)
        k, converged = python_settle(args, log, self._length, self._kappa)
        self._contacts_current = converged
        return SettleInfo(k, converged)

    @property
    def settle_loop(self) -> tuple[str, str]:
        """Which loop :meth:`settle` runs, ``"compiled"`` or ``"python"``, and why.

        A settle that logs substeps (``substep_log``) always runs the Python loop.
        """
        return self._stage.settle_loop.loop, self._stage.settle_loop.reason

    def ramp_target_curvature(self, kappa: float, steps: int = 20) -> list[SettleInfo]:
        """Quasi-static continuation: ramp kappa_t to ``kappa`` in ``steps`` equal increments.

        Each increment settles; this is the protocol of the paper's obstacle figure.

        Raises:
            ValueError: If ``kappa`` is not finite or ``steps`` is not an integer >= 1.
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

    def advance(
        self, u: float, dkappa: float, steer: bool, measure: bool
    ) -> tuple[SettleInfo, float]:
        """:meth:`SafeZones.advance <vine_mujoco.core.growth.SafeZones.advance>`.

        The same in one compiled call (:func:`~vine_mujoco.physics.rounds.advance_on`) on
        the compiled settle (growth into a larger pool stage moves the vine there first,
        as ``grow`` does), but for self-contact and settles that run in Python (a bench
        logging substeps, or no trusted direct calls), which take the generic path. The
        argument checks of ``grow`` and ``steer`` come first. A test checks both paths
        give the same states.
        """
        st = self._stage
        if st.direct is None or self.substep_log is not None or self.self_contact:
            return SafeZones.advance(self, u, dkappa, steer, measure)
        old, length = self._chain_now, self._length
        chain, grow = old, u > self.tol.length_eps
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
        r = self._round_now if chain is old else self._settle_arguments(chain)[1]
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
