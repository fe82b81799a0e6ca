"""A saved env state as one row of numbers, and back: for datasets of visited states.

:meth:`~vine_mujoco.envs.hooks.PlannerHooks.save_state` of the MuJoCo backend is a tuple
``((VineState(length, kappa_target, qpos), tip), s, kappa, (ds/dt, dkappa/dt))``;
:func:`pack_state` lays it out as a float64 row ``[s, kappa, ds/dt, dkappa/dt, tip_x,
tip_y, length, kappa_target, n, q_0, ..., q_{n-1}]`` (``tip`` in the vine's frame, ``n``
the joint angles held) and :func:`unpack_state` rebuilds the same tuple, every number to
the bit, so an env loaded from it observes, steps and plans as from the saved state.
:func:`stack_states` pads rows of several lengths with NaN into one array.

The analytic backend's state holds its contact records, which have no such row: packing
it is a ``ValueError``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.physics.sim import VineState

STATE_HEAD = 9
"""Entries of a packed state before its joint angles."""


def pack_state(state: tuple) -> NDArray[np.float64]:
    """The MuJoCo env state ``state`` (a ``save_state()``) as a float64 row (module docstring).

    Raises:
        ValueError: For a state that is not a MuJoCo env's ``save_state()``.
    """
    try:
        (vine, tip), s, kappa, (rate_s, rate_k) = state
    except (TypeError, ValueError):
        raise ValueError("state must be an env's save_state() tuple") from None
    if not isinstance(vine, VineState):
        raise ValueError(
            "state: only the MuJoCo backend's states pack into arrays (the analytic "
            "backend's hold contact records); use backend 'mujoco'"
        )
    q = np.asarray(vine.qpos, dtype=np.float64).ravel()
    head = [s, kappa, rate_s, rate_k, tip[0], tip[1], vine.length, vine.kappa_target, q.size]
    return np.concatenate([np.array(head, dtype=np.float64), q])


def unpack_state(row: NDArray[np.float64]) -> tuple:
    """The ``save_state()`` tuple of a row of :func:`pack_state` (NaN padding ignored).

    Raises:
        ValueError: For a row too short for its joint count or with a bad count.
    """
    row = np.asarray(row, dtype=np.float64).ravel()
    if row.size < STATE_HEAD:
        raise ValueError(f"state row must hold at least {STATE_HEAD} numbers, got {row.size}")
    n = row[8]
    if not (np.isfinite(n) and n == int(n) and 0 <= n <= row.size - STATE_HEAD):
        raise ValueError(f"state row: bad joint count {n!r} for a row of {row.size}")
    n = int(n)
    vine = VineState(float(row[6]), float(row[7]), row[STATE_HEAD : STATE_HEAD + n].copy())
    tip = row[4:6].copy()
    return ((vine, tip), float(row[0]), float(row[1]), (float(row[2]), float(row[3])))


def stack_states(rows: Sequence[NDArray[np.float64]], width: int = 0) -> NDArray[np.float64]:
    """Packed rows as one (len(rows), W) array, NaN-padded; W = max(width, longest row)."""
    w = max([width, STATE_HEAD, *(np.size(r) for r in rows)])
    out = np.full((len(rows), w), np.nan)
    for i, r in enumerate(rows):
        out[i, : np.size(r)] = r
    return out


__all__ = ["STATE_HEAD", "pack_state", "stack_states", "unpack_state"]
