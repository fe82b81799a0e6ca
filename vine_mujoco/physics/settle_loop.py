"""The settle loop: MuJoCo substeps from rest to the vine's quasi-static equilibrium.

:func:`settle_substeps` is the whole loop compiled with numba, calling libmujoco's
``mj_step`` and ``mj_kinematics`` directly (:mod:`vine_mujoco.physics.libmujoco`);
:func:`python_settle` is the same loop through the bindings (the same trajectory, tested),
for settles that log substeps and wherever the direct calls are off. Between substeps both
run :func:`vine_mujoco.physics.substep.after_substep` on the arguments
:func:`settle_arguments` builds once per chain and stage (:class:`SettleArguments`).

Units: joint angles in rad, velocities in rad/s, lengths in m. A MuJoCo error stops the
compiled loop, which says so (``failed``: the caller raises ``mujoco.FatalError``); the
bindings raise it in the Python loop.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic
from numpy.typing import NDArray

from vine_mujoco.config import SimConfig
from vine_mujoco.core.zones import SELF_SKIP
from vine_mujoco.physics.stage import Chain, Stage
from vine_mujoco.physics.substep import SETTLED, STUCK, after_substep


@dataclass(frozen=True, eq=False)
class SettleArguments:
    """The arguments of the settles of one chain in one stage (:func:`settle_arguments`)."""

    stage: Stage
    """The stage they belong to."""
    tol: float
    """Convergence tolerance on joint velocities (rad/s)."""
    max_substeps: int
    """Most substeps a settle takes."""
    check: tuple
    """:func:`~vine_mujoco.physics.substep.after_substep`'s arguments after the state
    (``q_start, qpos, qvel, ncon, tol_velocity``): ``q0, edges, s_joint, s_end, axes,
    reach, max_penetration, chords, inner, self_reach, self_skip, w0, w1, valid, q_prev``, and
    ``quadratic`` (False with body tension or wrinkling) only where it is not the default."""
    loop: tuple | None
    """:func:`settle_substeps`' arguments, or None without trusted direct calls."""


_VALID = 13
"""Where ``valid`` (the workspace's flags and counters) sits in :attr:`SettleArguments.check`."""


def settle_arguments(
    stage: Stage,
    chain: Chain,
    sim: SimConfig,
    chords: bool,
    self_reach: float,
    max_penetration: float,
    inner: int | None = None,
) -> SettleArguments:
    """The arguments of a settle of ``chain`` in ``stage``, for both loops.

    Args:
        stage: The pool stage the chain is written into.
        chain: The chain's constants.
        sim: Numerical settings (``tolerance``, ``max_substeps``).
        chords: Whether chord midpoints are collision points too (``contact="chords"``).
        self_reach: Self-contact distance ``2 r_r`` (m), 0 without self-contact.
        max_penetration: The deepest new penetration a substep may make (m; the vine's
            ``SimConfig.penetration_for``).
        inner: Collision points inside each chord; default 1 with ``chords`` (the
            midpoints), else the stage's chord points (``Stage.chord_points``).
    """
    if inner is None:
        inner = 1 if chords else stage.chord_points
    tol = sim.tolerance / stage.model.opt.timestep
    check = (
        stage.q0,
        chain.edges,
        chain.s_joint,
        chain.s_end,
        stage.oaxes,
        stage.oreach,
        max_penetration,
        chords,
        inner,
        self_reach,
        SELF_SKIP,
        *stage.work,
    )
    if not stage.quadratic:  # tension, wrinkling: no settle ends on the quadratic energy's rule
        check = (*check, False)
    loop = None
    if stage.direct is not None:
        loop = (*stage.direct, stage.qpos, stage.qvel, tol, sim.max_substeps, check)
    return SettleArguments(stage, tol, sim.max_substeps, check, loop)


@intrinsic
def _guarded(typingctx, guard, fn, model, data):  # noqa: ARG001 (numba's signature)
    """``guard(fn, model, data)`` through the addresses (ints) of a C function and its args.

    ``guard`` is the address of ``int vine_guarded_call(void* fn, const mjModel*,
    mjData*)``; an address, not a ctypes object, so that a call converts no Python object
    and the compiled code caches across processes. Returns the guard's int32 status.
    """
    sig = types.int32(types.intp, types.intp, types.intp, types.intp)

    def codegen(context, builder, signature, args):  # noqa: ARG001
        ptr = ir.IntType(8).as_pointer()
        fnty = ir.FunctionType(ir.IntType(32), [ptr, ptr, ptr])
        callee = builder.inttoptr(args[0], fnty.as_pointer())
        return builder.call(callee, [builder.inttoptr(a, ptr) for a in args[1:]])

    return sig, codegen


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
    check: tuple,
) -> tuple[int, bool, bool]:
    """The whole settle of :meth:`vine_mujoco.physics.sim.VineSim.settle` in compiled code.

    Steps MuJoCo from rest (``mj_step`` of libmujoco), with
    :func:`~vine_mujoco.physics.substep.after_substep` between substeps, until it returns
    ``SETTLED`` or ``STUCK`` or ``max_substeps`` were taken, then computes the positions of
    the final state (``mj_kinematics``): :func:`python_settle` without a Python call per
    substep. Each MuJoCo call goes through ``guard``, which catches a MuJoCo error: the
    loop then stops there and says so (the caller raises it).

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
        check: :attr:`SettleArguments.check`, the chain's arguments of
            :func:`~vine_mujoco.physics.substep.after_substep` (its workspace's flags
            are reset here).

    Returns:
        ``(substeps, converged, failed)``: ``failed`` after a MuJoCo error (the state is
        then that of the failed call).
    """
    q_start = qpos.copy()
    qvel[:] = 0.0
    check[_VALID][:] = 0  # no points handed on into the first substep, no stuck substep
    k = 0
    converged = False
    while k < max_substeps:
        k += 1
        # leaves xpos (and ncon) at the start of the substep
        if _guarded(guard, mj_step, model, data) != 0:
            return k, False, True
        status = after_substep(q_start, qpos, qvel, int(ncon[0]), tol_velocity, *check)
        if status == SETTLED:
            converged = True
            break
        if status == STUCK:
            break
    if _guarded(guard, mj_kinematics, model, data) != 0:
        return k, False, True
    return k, converged, False


def python_settle(
    args: SettleArguments,
    log: list[tuple[float, float, NDArray, NDArray]] | None,
    length: float,
    kappa: float,
) -> tuple[int, bool]:
    """The loop of :func:`settle_substeps` through the bindings: ``(substeps, converged)``.

    With ``log`` a list, appends ``(length, kappa, qpos, qacc_warmstart)`` at the start of
    every substep (the warm start is the solver's starting point: a step is reproduced
    only with it).

    Raises:
        mujoco.FatalError: MuJoCo failed in a step.
    """
    st = args.stage
    m, d = st.model, st.data
    qpos, qvel = st.qpos, st.qvel
    check, tol = args.check, args.tol
    q_start = qpos.copy()
    qvel[:] = 0.0
    check[_VALID][:] = 0  # no points handed on into the first substep, no stuck substep
    converged = False
    k = 0
    for k in range(1, args.max_substeps + 1):  # noqa: B007
        if log is not None:
            log.append((length, kappa, qpos.copy(), d.qacc_warmstart.copy()))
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
    return k, converged
