"""The env's actions: their spaces, their checks and what one step of each asks of the vine.

Discrete: the paper's six actions (:data:`ACTIONS`); continuous (``action_space=
"continuous"``): ``(steer, grow)`` in ``[-1, 1]^2``, within the same limits.
:class:`~vine_mujoco.envs.nav.VineNavEnv`'s docstring holds the tables.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from vine_mujoco.config.task import NavConfig

ACTIONS = ((1.0, 0.0), (1.0, 1.0), (0.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (-1.0, 1.0))
"""The paper's actions in its order: (steering, growth) as fractions of
``NavConfig.curvature_rate`` and ``NavConfig.growth_rate``."""

Action = int | tuple[float, float]
"""A checked action: a discrete action's index, or a continuous action's (steer, grow)."""


def action_space(c: NavConfig) -> spaces.Discrete | spaces.Box:
    """``Discrete(6)``, or ``Box(-1, 1, (2,))`` float32 for ``action_space="continuous"``."""
    if c.action_space == "continuous":
        return spaces.Box(-1.0, 1.0, (2,), dtype=np.float32)
    return spaces.Discrete(6)


def action_rates(c: NavConfig) -> list[tuple[float, float]]:
    """The discrete actions' ``(dkappa/dt in 1/m/s, growth as a fraction of growth_rate)``."""
    rate = c.curvature_rate
    return [(steer * rate if steer else 0.0, grow) for steer, grow in ACTIONS]


def check_action(action: Any, continuous: bool) -> Action:
    """``action`` as an :data:`Action`.

    Args:
        action: An integer in 0..5 (a Python or numpy integer, or a one-element integer
            array), or with ``continuous`` two finite numbers in ``[-1, 1]``.
        continuous: Whether the env's actions are continuous.

    Raises:
        ValueError: For anything else (one line naming the value).
    """
    if continuous:
        return _check_box_action(action)
    if type(action) is int or type(action) is np.int64:  # the common case, checked fast
        if 0 <= action <= 5:
            return int(action)
        raise ValueError(f"action must be an integer in 0..5, got {action}")
    arr = np.asarray(action)
    if arr.shape not in ((), (1,)) or not np.issubdtype(arr.dtype, np.integer):
        raise ValueError(f"action must be an integer in 0..5, got {action!r}")
    a = int(arr.reshape(()))
    if not 0 <= a <= 5:
        raise ValueError(f"action must be an integer in 0..5, got {a}")
    return a


def _check_box_action(action: Any) -> tuple[float, float]:
    try:
        arr = np.asarray(action, dtype=float)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.shape != (2,):
        raise ValueError(f"action must be 2 numbers (steer, grow) in [-1, 1], got {action!r}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"action must be finite, got {arr.tolist()}")
    if np.any(np.abs(arr) > 1.0):
        raise ValueError(f"action must lie in [-1, 1] x [-1, 1], got {arr.tolist()}")
    return (float(arr[0]), float(arr[1]))


def action_deltas(
    c: NavConfig,
    rates: list[tuple[float, float]] | None,
    a: Action,
    s: float,
    kappa: float,
) -> tuple[float, float]:
    """``(ds, dkappa)`` of the checked action ``a`` over one step ``c.dt``, within the limits.

    Args:
        c: The task (its rates, ``dt``, ``s_max`` and ``kappa_max``).
        rates: :func:`action_rates` of ``c`` for discrete actions; None for continuous ones.
        a: The action (:func:`check_action`).
        s: The length it acts from (m).
        kappa: The target curvature it acts from (1/m).

    Returns:
        The growth ``ds`` (m, at most ``s_max - s``: no material beyond it) and the change
        of target curvature (1/m, keeping it within ``+-kappa_max``).
    """
    if rates is None:
        dk_rate, grow = a[0] * c.curvature_rate, 0.5 * (a[1] + 1.0)
    else:
        dk_rate, grow = rates[a]
    ds = min(grow * c.growth_rate * c.dt, c.s_max - s)
    new_kappa = min(max(kappa + dk_rate * c.dt, -c.kappa_max), c.kappa_max)
    return ds, new_kappa - kappa


__all__ = ["ACTIONS", "Action", "action_deltas", "action_rates", "action_space", "check_action"]
