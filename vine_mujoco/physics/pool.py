"""The pool stages of a :class:`~vine_mujoco.physics.sim.VineSim` and its growth writes.

:class:`StagePool` is the part of ``VineSim`` that holds its state: the compiled pool
stages (:class:`~vine_mujoco.physics.stage.Stage`, the smallest that holds the vine is
stepped), the chain constants of each length (:class:`~vine_mujoco.physics.stage.Chain`,
cached), and what growth and steering write into the current stage's compiled model:
segment lengths, stiffnesses, armatures, tendon coefficients and collision switches
(:func:`~vine_mujoco.physics.stage.write_chain`), and the rest angles ``kappa_t w_i``
(paper Eq. 3). Lengths in m, curvatures in 1/m; invalid arguments raise ``ValueError``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import (
    SceneObstacle,
    SimConfig,
    VineConfig,
    check_finite,
    check_length,
    check_nonnegative,
    segments_for_length,
)
from vine_mujoco.physics.rounds import Round, make_round
from vine_mujoco.physics.settle_loop import SettleArguments, settle_arguments
from vine_mujoco.physics.stage import Chain, Stage, chain_constants, compile_stage, write_chain

CHAIN_CACHE_SIZE = 1024
"""Most chains (stage size, rounded length) kept before the caches are emptied."""


class StagePool:
    """The state of the MuJoCo vine, its stages and chains (a base of ``VineSim``)."""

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
    """For benchmarks: when a list, ``settle`` appends (length, kappa_t, qpos,
    qacc_warmstart) at the start of every substep (the warm start is the solver's
    starting point: a step is reproduced only with it)."""
    _axes: NDArray[np.float64]
    """The obstacles' safe zones' centre lines (K, 4; m)."""
    _reach: NDArray[np.float64]
    """Their safe radii (K,; m)."""
    _stages: dict[int, Stage]
    """The compiled pool stages by size (see :mod:`vine_mujoco.physics.stage`)."""
    _stage: Stage
    """The stage the vine is in."""
    _chains: dict[tuple[int, float], Chain]
    """Chain constants by (stage size, length rounded to 1e-9 m), a bounded cache."""
    _exact_chains: dict[tuple[int, float], Chain]
    """The same, by exact length."""
    _chain_now: Chain | None
    """The constants written into the current stage (None before the first reset)."""
    _round_now: Round | None
    """The :class:`~vine_mujoco.physics.rounds.Round` of ``_chain_now`` (None: no direct
    calls)."""
    _settle_args: dict[Chain, tuple[SettleArguments, Round | None]]
    """Each chain's settle arguments and round (:meth:`_settle_arguments`)."""
    _length: float
    """Current length (m)."""
    _kappa: float
    """Current target curvature (1/m)."""
    _contacts_current: bool
    """Whether ``data``'s contacts belong to the current state."""

    # --- stages and chains -----------------------------------------------------------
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
        chain = self._exact_chains.get(exact)  # a length seen before: no rounding
        if chain is None:
            key = (self._stage.n_pool, round(length, 9))
            chain = self._chains.get(key)
            if chain is None:
                if len(self._chains) >= CHAIN_CACHE_SIZE:
                    self._chains.clear()
                    self._exact_chains.clear()
                    self._settle_args.clear()
                chain = chain_constants(self._stage, length, self.vine, self.sim_config)
                self._chains[key] = chain
            if len(self._exact_chains) >= 4 * CHAIN_CACHE_SIZE:  # many lengths a key
                self._exact_chains.clear()
            self._exact_chains[exact] = chain  # the chain its rounded length maps to
        return chain

    def _settle_arguments(self, ch: Chain) -> tuple[SettleArguments, Round | None]:
        """The settle arguments of the chain ``ch`` and its round (cached).

        The round is None without trusted direct calls. Kept per chain, as the chains
        are (a chain belongs to one stage).
        """
        st = self._stage
        cached = self._settle_args.get(ch)
        if cached is None or cached[0].stage is not st:
            self_reach = 2.0 * self.vine.robot_radius if self.self_contact else 0.0
            pen = self.sim_config.penetration_for(self.vine)
            chords = self.contact == "chords"
            args = settle_arguments(st, ch, self.sim_config, chords, self_reach, pen)
            round_ = None
            if args.loop is not None:
                round_ = make_round(st, ch, self._axes, self._reach, args.loop, self.vine)
            cached = self._settle_args[ch] = (args, round_)
        return cached

    def _apply(self, chain: Chain) -> None:
        """Write the per-segment constants of ``chain`` into the compiled model.

        The rest angles follow the current target curvature (``kappa_t w_i``).
        """
        write_chain(chain.writes, self._stage.spring, chain.params.weights, self._kappa)
        self._chain_now = chain
        self._round_now = self._settle_arguments(chain)[1]

    def _move_to_stage(self, need: int) -> None:
        """Move the vine as it is into the smallest stage of ``need`` segments or more."""
        old_n = self._chain_now.n
        q = self._stage.joints[:old_n].copy()
        self._use_stage(self._stage_for(need))
        self._apply(self._chain(self._length))
        self._stage.data.qpos[self._stage.qadr[:old_n]] = q

    # --- growth writes ---------------------------------------------------------------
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
        old_n = self._chain_now.n
        need = segments_for_length(new_length, self.vine.segment_length)
        if need > self._stage.n_pool:
            self._move_to_stage(need)
        chain = self._chain(new_length)
        if chain.n > old_n:
            self._stage.joints[old_n : chain.n] = (
                self._kappa * chain.params.weights[old_n : chain.n]
            )
        self._apply(chain)
        self._length = new_length

    def set_target_curvature(self, kappa: float) -> None:
        """Set the target curvature kappa_t of the whole body (1/m; does not settle).

        Raises:
            ValueError: If ``kappa`` is not finite or beyond ``VineConfig.max_curvature``.
        """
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

    def _check_length(self, name: str, length: float) -> float:
        return check_length(name, length, self.vine.max_length)
