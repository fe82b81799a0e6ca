"""The spatial interaction model's settle flow: an equilibrium reached along a clear path.

Where a change of target carries the equilibrium over a fold (a snap-through), a solve
from the last equilibrium lands wherever SLSQP's iterates go, and its straight path from
the start may cross an obstacle. :func:`proximal_flow` reaches the new equilibrium along
the energy's proximal flow instead: solve ``j + 1`` minimises Eq. 3 plus ``w`` times Eq.
3's own quadratic form ``Q`` of the change from solve ``j``, subject to Eq. 4 (an implicit
Euler step of the gradient flow in the energy's metric, like a damped settle). Eq. 3 is
``Q(x - T)`` with ``T`` the uniform target field, so that objective is ``(1 + w) Q(x -
(T + w x_j) / (1 + w))`` plus a constant: Eq. 3 with the target field
``(T + w x_j) / (1 + w)`` (``InteractionModel3D.solve(field=)``). Each step must pass the
caller's check (a swept check, a bound on the ends' moves); the weight doubles until it
does, halves while the steps move less than :data:`FLOW_CREEP` of the caller's bound, and
below :data:`FLOW_WEIGHTS`'s low end the next step is the equilibrium itself (``w = 0``).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.reference.interaction3d import InteractionModel3D, InteractionResult3D

FLOW_WEIGHT = 64.0
"""The flow's first proximal weight ``w``."""
FLOW_WEIGHTS = (1.0 / 64.0, 4096.0)
"""The flow's weights: below the first its next step is the equilibrium itself (``w =
0``); a step that needs more than the second fails the flow."""
FLOW_STEPS = 400
"""Most proximal solves of one flow."""
FLOW_CREEP = 0.5
"""A flow step whose largest move is less than this share of the caller's bound halves
the weight: the steps stay between this share and the whole bound until the flow nears
its rest."""


def proximal_flow(
    model: InteractionModel3D,
    k_target: NDArray,
    x0: NDArray,
    check: Callable[[InteractionResult3D, int], float | None],
    bound: float,
) -> InteractionResult3D | None:
    """The equilibrium of ``model`` at ``k_target`` (2,) reached by the flow from ``x0`` (N, 2).

    Args:
        model: The interaction model (its arcs, obstacles, layout).
        k_target: The target curvature vector (1/m).
        x0: The start's curvature vectors (N, 2) (1/m), the previous equilibrium grown.
        check: ``check(result, j)``: the largest move (m) of solve ``j``'s result from the
            last accepted point, or None when the step is refused (the caller's swept
            check); it is called on every solve, accepted steps in order.
        bound: The most a step may move (m, > 0).

    Returns:
        The equilibrium (``w = 0``) when every step was accepted within
        :data:`FLOW_STEPS` solves, else None.
    """
    aim = np.tile(np.asarray(k_target, dtype=float), (x0.shape[0], 1))
    x = np.array(x0, dtype=float)
    w, (low, high), accepted = FLOW_WEIGHT, FLOW_WEIGHTS, 0
    for _ in range(FLOW_STEPS):
        res = model.solve(k_target, x0=x, field=(aim + w * x) / (1.0 + w))
        moved = check(res, accepted) if res.success else None
        if moved is None or moved > bound:
            w = max(2.0 * w, low)
            if w > high:
                return None
            continue
        x, accepted = res.kvecs, accepted + 1
        if w == 0.0:
            return res
        if moved < FLOW_CREEP * bound:
            w = 0.5 * w if w >= 2.0 * low else 0.0
    return None


__all__ = ["FLOW_CREEP", "FLOW_STEPS", "FLOW_WEIGHT", "FLOW_WEIGHTS", "proximal_flow"]
