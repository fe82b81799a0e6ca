"""The MuJoCo vine's tip for the tip-growth rule (a base of VineSim3D).

:func:`vine_mujoco.core.growth.grow_step` asks a model for its safe zones, the tip's gap
to them, one round's plan and whether the tip is jammed; the shared
:class:`~vine_mujoco.core.growth3d.TipZones3D` answers them for spheres, cylinders and
boxes from the tip, the push heading and the growth path, which :class:`TipRule3D` reads
off the MuJoCo chain, and the quasi-static continuation of a load step
(:meth:`TipRule3D.advance`). Lengths in m.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import segments_for_length
from vine_mujoco.core.growth import SafeZones, SettleInfo
from vine_mujoco.core.growth3d import FOLLOW_TOL, TipZones3D, jammed3d, tip_move_bound
from vine_mujoco.physics.chain import chain_parameters
from vine_mujoco.physics.hinges3d import hinge_rotation, k1_first, rest_angles3d

CONTINUATION_DEPTH = 6
"""Most halvings of a load step by :meth:`TipRule3D.advance` (pieces of 1/64 of it, the
stress test's :data:`~vine_mujoco.validation.stress.SNAP_PIECES`)."""


LAST_PIECE_BUDGET = 4
"""A last piece of a continuation (no halving left) settles with this many times
``SimConfig.max_substeps``: it cannot be split further, and a slow slide round a post
(contacts that switch on and off every substep) needed 455 substeps in the stress run."""


CONTINUATION_SLACK = 0.04
"""What a load step's tip may move beyond :func:`~vine_mujoco.core.growth3d.tip_move_bound`
before it is continued in halves (m, times the length scale): a steep but continuous
equilibrium path (the body rolling round a sphere) then stops halving after a few levels."""


class TipRule3D(TipZones3D):
    """The MuJoCo chain's push heading, growth path and load continuation (``VineSim3D``'s)."""

    def advance(
        self, u: float, dk: Sequence[float], steer: bool, measure: bool
    ) -> tuple[SettleInfo, float]:
        """One settle of the growth rule (grow ``u``, steer by ``dk`` if ``steer``), continued.

        :meth:`SafeZones.advance <vine_mujoco.core.growth.SafeZones.advance>`, except that
        the load step follows its quasi-static continuation. A settle from rest under the
        whole new load finds an equilibrium, not necessarily the one that the growth and
        the steer, applied gradually as a real vine applies them, reach: on a box's edge
        or across a soft valley the first substeps can slide the body off onto another
        branch, and a settle can also creep without converging. So a load step whose
        settle does not converge, or moves the tip beyond :func:`~vine_mujoco.core.
        growth3d.tip_move_bound` (the free arc's bound on one branch) by more than
        :data:`CONTINUATION_SLACK`, or by less where the same load in two halves does not
        end within :data:`~vine_mujoco.core.growth3d.FOLLOW_TOL` of it, is undone (with
        its logged substeps) and continued as two halves, each the same way, down to
        :data:`CONTINUATION_DEPTH` halvings (the last pieces stand as they settle, with
        :data:`LAST_PIECE_BUDGET` times the substeps).
        Returns the last settle's convergence with the substeps of every settle, and the
        depth reached
        (``measure``; NaN unless converged).
        """
        dk = (float(dk[0]), float(dk[1])) if steer else (0.0, 0.0)
        info = self._continued(u, dk, CONTINUATION_DEPTH)
        return info, self.penetration() if measure and info.converged else math.nan

    def _piece(self, u: float, dk: tuple[float, float], budget: int = 1) -> SettleInfo:
        """Grow ``u``, steer ``dk`` (when not zero) and settle once, ``budget`` x max_substeps."""
        self.substep_budget = budget
        try:
            return SafeZones.advance(self, u, dk, dk != (0.0, 0.0), False)[0]
        finally:
            self.substep_budget = 1

    def _continued(self, u: float, dk: tuple[float, float], depth: int) -> SettleInfo:
        """:meth:`advance`'s continuation of the load ``(u, dk)`` with ``depth`` halvings left."""
        if depth == 0:
            return self._piece(u, dk, LAST_PIECE_BUDGET)
        zones, reach = self.circles()
        state, warm, tip = self.get_state(), self.data.qacc_warmstart.copy(), self.tip()
        logged = None if self.substep_log is None else len(self.substep_log)
        touched = self.tip_gap(zones, reach) <= self.tol.contact
        whole = self._piece(u, dk)
        if whole.converged:
            touched = touched or self.tip_gap(zones, reach) <= self.tol.contact
            v = self.vine
            dk_norm = math.hypot(*dk)
            bound = tip_move_bound(
                u, dk_norm, self._length, touched, v.tip_friction, v.length_scale
            )
            moved = float(np.linalg.norm(self.tip() - tip))
            if moved <= bound:
                return whole
            if moved <= bound + CONTINUATION_SLACK * v.length_scale:
                halves = self._halves_agree(u, dk, (state, warm, logged), whole)
                if halves is not None:
                    return halves
        self._undo(state, warm, logged)  # the whole step is undone, and so is its path
        half_u, half_dk = 0.5 * u, (0.5 * dk[0], 0.5 * dk[1])
        lead = half_u if half_u > self.tol.length_eps else u  # growth below it is not grown
        first = self._continued(lead, half_dk, depth - 1)
        second = self._continued(u - lead, half_dk, depth - 1)
        used = whole.substeps + first.substeps + second.substeps
        return SettleInfo(used, first.converged and second.converged)

    def _undo(self, state: object, warm: NDArray, logged: int | None) -> None:
        """Return to ``state`` and its warm start, dropping the substeps logged since."""
        self.set_state(state)
        self.data.qacc_warmstart[:] = warm
        if logged is not None:
            del self.substep_log[logged:]

    def _halves_agree(
        self, u: float, dk: tuple[float, float], start: tuple, whole: SettleInfo
    ) -> SettleInfo | None:
        """The load again in two halves (one settle each), kept if it ends where ``whole`` did.

        For a settle whose tip moved beyond the bound by at most
        :data:`CONTINUATION_SLACK`: a steep but continuous path (a swing) ends within
        :data:`~vine_mujoco.core.growth3d.FOLLOW_TOL` of it in two halves, and those are
        kept; a settle that crossed to another branch does not, and None is returned
        with the step undone (the caller continues it in halves).
        """
        end = self.tip()
        self._undo(*start)
        lead = 0.5 * u if 0.5 * u > self.tol.length_eps else u
        half_dk = (0.5 * dk[0], 0.5 * dk[1])
        first = self._piece(lead, half_dk)
        second = self._piece(u - lead, half_dk) if first.converged else first
        near = float(np.linalg.norm(self.tip() - end)) <= FOLLOW_TOL * self.vine.length_scale
        if first.converged and second.converged and near:
            return SettleInfo(whole.substeps + first.substeps + second.substeps, True)
        self._undo(*start)
        return None

    substep_log: list | None
    """``VineSim3D.substep_log``."""

    substep_budget: int = 1
    """The next settle's substeps, in ``SimConfig.max_substeps`` (``VineSim3D.settle``)."""

    def _tip_frame(self) -> NDArray[np.float64]:
        """The tip segment's frame (3, 3): columns its chord, its y and z axes."""
        return self.data.xmat[self._body[self._n - 1]].reshape(3, 3).copy()

    def push_heading(self) -> NDArray[np.float64]:
        """The direction the growing tip pushes along (unit, world frame).

        The tangent at the tip of the arc the chain discretises: the tip chord turned on
        by half its joint's turn times ``e_n / w_n`` (the chord of an arc lags its end
        tangent by half the arc's turn), as in 2D.
        """
        pts = self.points()
        n = self._n
        chord = pts[n] - pts[n - 1]
        chord /= np.linalg.norm(chord)
        before = (pts[n - 1] - pts[n - 2]) if n >= 2 else self.base.rotation[:, 0]
        before = before / np.linalg.norm(before)
        axis = np.cross(before, chord)
        side = float(np.linalg.norm(axis))
        if side < 1e-15:
            return chord
        axis /= side
        theta = math.atan2(side, float(before @ chord))
        p = self._params
        extra = 0.5 * theta * float(p.edges[n - 1]) / float(p.weights[n - 1])
        c, s = math.cos(extra), math.sin(extra)
        return chord * c + np.cross(axis, chord) * s

    def growth_path(self, ds: float) -> NDArray[np.float64]:
        """The points the tip passes growing by ``ds`` with the body as it is (from the tip).

        The tip segment lengthens along its chord; new segments leave at their rest
        angles, as :meth:`grow` lays them.
        """
        v = self.vine
        n, p = self._n, self._params
        new_length = min(self._length + ds, v.max_length)
        need = segments_for_length(new_length, v.segment_length)
        frame = self._tip_frame()
        pos = self.tip()
        path = [pos.copy()]
        extend = min(ds, v.segment_length - float(p.edges[n - 1]))
        if extend > 0.0:
            pos = pos + extend * frame[:, 0]
            path.append(pos.copy())
        if need > n:
            q = chain_parameters(new_length, 0.0, v, v.max_segments)
            rest = rest_angles3d(self._k, q.edges[:need])
            for j in range(n, need):
                frame = frame @ hinge_rotation(rest[j, 0], rest[j, 1], k1_first(j))
                pos = pos + float(q.edges[j]) * frame[:, 0]
                path.append(pos.copy())
        return np.array(path)


__all__ = ["TipRule3D", "jammed3d"]
