"""The analytic vines' settle: warm-started solves, a swept check, halvings and splits.

Both analytic vines (:class:`~vine_mujoco.reference.vine.AnalyticVine` in the plane,
:class:`~vine_mujoco.reference.vine3d.AnalyticVine3D` in space) reach the equilibrium
of a control step the same way, which :class:`Continuation` implements once:

* solve the interaction problem (Eq. 3-4) at the step's length and target, from the
  grown warm start or the previous equilibrium;
* accept it only if no collision point's straight path from the previous equilibrium
  passes through an obstacle (beyond ``_swept_tol``) and no segment end moves by more
  than a free vine's swing under the same change of target (``|dkappa| s^2 / 2``) plus
  the length grown plus ``_jump_tol``; else solve the midpoint target first, up to
  :data:`~vine_mujoco.reference.vine.MAX_HALVINGS` times (a move that survives them
  without growth is a snap: a fold of the equilibrium path);
* a model may settle along a path of its own (``_flow``: the spatial vine's proximal
  flow; the planar vine has none) where the halvings fail, and through a snap;
* a failed step with growth is redone in two halves of growth and steering, each solved
  in turn, up to :data:`~vine_mujoco.reference.vine.MAX_SPLITS` times.

The target is a float (the planar curvature) or an array (2,) (the curvature vector);
the field a curvature per arc (N,) or a vector per arc (N, 2).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import VineConfig, edge_lengths, segments_for_length
from vine_mujoco.core.growth import SettleInfo, Tolerances

MAX_SPLITS = 3
"""Most times a failed step's growth and steering are split in two halves."""
MAX_HALVINGS = 6
"""Most times a solve's curvature change is halved when its result fails the swept check."""


class Continuation:
    """``settle()`` for an analytic vine (module docstring).

    A model using it holds ``_s`` (length, m), ``_kt`` (target), ``_kappas`` (the
    equilibrium's field, None on the free arc), ``_warm`` (the grown start of the next
    solve, or None), ``_solved`` (the ``(length, target)`` of ``_kappas``), ``vine``,
    ``tol``, ``_swept_tol`` and ``_jump_tol`` (m), provides
    ``_ends_at(length, target, kappas, new_length)`` (the equilibrium's points at a
    vine of ``new_length``'s segment ends within ``length``), and the hooks below.
    """

    _s: float
    _kt: Any
    _kappas: NDArray | None
    _warm: NDArray | None
    _solved: tuple
    vine: VineConfig
    tol: Tolerances
    _swept_tol: float
    _jump_tol: float

    # --- hooks -------------------------------------------------------------------------
    def _free_everywhere(self) -> bool:
        """Whether every shape is the free arc (nothing to touch)."""
        raise NotImplementedError

    def _uniform(self, kt: Any, n: int) -> NDArray:
        """The free arc's field of ``n`` arcs at target ``kt``."""
        raise NotImplementedError

    def _model(self, s: float, n: int) -> Any:
        """The interaction model (laid layout, ``ends`` form) at length ``s`` with ``n`` arcs."""
        raise NotImplementedError

    def _swing(self, kt_from: Any, kt: Any) -> float:
        """The size of the change of target ``|kt - kt_from|`` (1/m)."""
        raise NotImplementedError

    def _paths(self, before: NDArray, after: NDArray) -> tuple[float, float]:
        """The swept depth and the largest move of a segment end (m).

        From ``before`` to ``after``, the segment ends past the base.
        """
        raise NotImplementedError

    def _ends_of(self, model: Any, kappas: NDArray, m: int) -> NDArray:
        """The first ``m`` segment ends past the base of ``model``'s shape ``kappas``."""
        raise NotImplementedError

    def _keep(self, kappas: NDArray | None, contacts: list[dict]) -> None:
        """Store an equilibrium's field (None: the free arc) and its contact records."""
        raise NotImplementedError

    def _field_of(self, res: Any) -> NDArray:
        """The field of a solver result."""
        raise NotImplementedError

    def _flow(self, s: float, kt: Any, x0: NDArray, before: NDArray) -> bool:
        """Settle ``(s, kt)`` along a clear path from ``x0`` when the halvings failed.

        ``before``: the previous equilibrium's segment ends at the new ends. True: the
        equilibrium reached is kept (``_keep``). The default (the planar vine) has none.
        """
        return False

    # --- the laid layout and growth ----------------------------------------------------
    def _n(self, length: float) -> int:
        """Arcs of the laid layout at ``length`` (m)."""
        return segments_for_length(length, self.vine.segment_length)

    def _deltas(self, length: float) -> NDArray[np.float64]:
        """The arc lengths of the laid layout at ``length``: whole segments, a shorter tip."""
        return edge_lengths(length, self.vine.segment_length)

    def _field(self) -> NDArray[np.float64]:
        """The field of the current (possibly unsolved) shape."""
        if self._warm is not None:
            return self._warm
        if self._kappas is not None:
            return self._kappas
        return self._uniform(self._kt, self._n(self._s))

    def grow(self, ds: float) -> None:
        """Lengthen by ``ds`` (m) at the tip (no solve).

        The laid arcs keep their curvatures (the tip arc lengthens with its own); the
        new arcs are laid at the target curvature.
        """
        if ds <= 0.0:
            return
        if self._warm is None and self._kappas is None:
            self._s += ds  # the free arc stays the free arc
            return
        old = self._field()
        self._s += ds
        self._warm = self._uniform(self._kt, self._n(self._s))
        self._warm[: old.shape[0]] = old

    # --- the settle --------------------------------------------------------------------
    def settle(self) -> SettleInfo:
        """Solve for the equilibrium at the current length and target (module docstring)."""
        return SettleInfo(0, self._settle(MAX_SPLITS))

    def _settle(self, splits: int) -> bool:
        s, kt = self._s, self._kt
        warm = self._warm
        self._warm = None
        if self._free_everywhere():
            self._keep(None, [])
            self._solved = (s, kt)
            return True
        (s0, kt0), k0 = self._solved, self._kappas
        x0 = warm if warm is not None else self._kappas
        if x0 is None:  # from the free arc
            x0 = self._uniform(kt0, self._n(s))
        before = self._ends_at(s0, kt0, k0, s)
        ok = self._solve_to(s, kt0, kt, x0, before, MAX_HALVINGS, s - s0)
        ok = ok or self._flow(s, kt, x0, before)
        if not ok and splits > 0 and s - s0 > self.tol.length_eps:
            self._s, self._kt, self._kappas, self._warm = s0, kt0, k0, None
            ok = True
            for frac in (0.5, 1.0):
                self.grow(s0 + frac * (s - s0) - self._s)
                self._kt = kt0 + frac * (kt - kt0)
                if frac == 1.0:
                    self._s, self._kt = s, kt  # exactly the step's end
                ok = self._settle(splits - 1) and ok
            return ok
        self._solved = (s, kt)
        return ok

    def _solve_to(
        self,
        s: float,
        kt_from: Any,
        kt: Any,
        x0: NDArray,
        before: NDArray,
        halvings: int,
        grown: float,
    ) -> bool:
        """Solve at ``(s, kt)`` from ``x0``, leaving the result in ``_kappas``.

        On a failed swept check or a jump, go through the midpoint target first.
        ``grown``: length grown since ``before``.
        """
        n = x0.shape[0]
        model = self._model(s, n)
        swing = self._swing(kt_from, kt)
        allowed = 0.5 * swing * s * s + grown + self._jump_tol
        for shortcut in (True, False):
            res = model.solve(kt, x0=x0, free_shortcut=shortcut)
            free = not res.contacts and res.iterations == 0
            after = res.points[1 : before.shape[0] + 1]
            depth, moved = self._paths(before, after)
            jumped = moved > allowed
            if not (free and (jumped or depth > self._swept_tol)):
                break  # a free arc across an obstacle from the warm start: iterate instead
        # A release: iterated from the warm start, the vine left every contact (a snap off
        # a fold of the equilibrium path). Its free arc is the global minimum, and the
        # swept check has cleared the way there: a snap, not a jump.
        jumped = jumped and not (not res.contacts and res.iterations > 0)
        if (depth > self._swept_tol or jumped) and halvings > 0 and swing > 0.0:
            mid = 0.5 * (kt_from + kt)
            ok = self._solve_to(s, kt_from, mid, x0, before, halvings - 1, grown)
            k_mid = self._kappas if self._kappas is not None else self._uniform(mid, n)
            mid_ends = self._ends_of(model, k_mid, before.shape[0])
            return self._solve_to(s, mid, kt, k_mid, mid_ends, halvings - 1, 0.0) and ok
        self._keep(None if free else self._field_of(res), res.contacts)
        # A snap: without growth, a move beyond the bound that survives halving the
        # change of target curvature MAX_HALVINGS times is a fold of the equilibrium
        # path, where the vine snaps to another contact configuration (MuJoCo's settle
        # makes the same move); the swept check has cleared the way there. (With growth
        # the halvings do not shrink the step: growth into an obstacle from a warm start
        # can land across a channel, with a clear swept check, and is retried shorter.)
        snap = jumped and halvings == 0 and swing > 0.0 and grown == 0.0
        if snap and self._flow(s, kt, x0, before):
            return True  # the model's own path through the fold (the spatial vine's)
        return res.success and depth <= self._swept_tol and (snap or not jumped)


__all__ = ["MAX_HALVINGS", "MAX_SPLITS", "Continuation"]
