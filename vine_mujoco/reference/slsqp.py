"""SLSQP on the interaction problem's scaled variables: the one solver call of both references.

SLSQP works on the curvatures times the length scale, ``u = sc kappa``, with the
objective times ``sc^2`` and the constraints (m) over ``sc``: the same numbers for a scene
scaled by any factor, so that its tolerances act alike (``sc = 1``: as is). The
constraints and their Jacobian are evaluated once per iterate (SLSQP asks for both
separately). Used by :class:`~vine_mujoco.reference.interaction.InteractionModel` (planar)
and :mod:`~vine_mujoco.reference.interaction3d`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize
from threadpoolctl import ThreadpoolController

_BLAS: list[ThreadpoolController] = []


def one_blas_thread():
    """A context limiting the BLAS libraries numpy and scipy loaded to one thread.

    SLSQP's small dense solves gain nothing from threads, and a BLAS waiting for a
    second core on a busy machine slows them down. The controller is made once, after
    numpy and scipy loaded their BLAS.
    """
    if not _BLAS:
        _BLAS.append(ThreadpoolController())
    return _BLAS[0].limit(limits=1, user_api="blas")


class ScaledSLSQP:
    """SLSQP on ``u = sc x`` for an objective and inequality constraints given in ``x``.

    Args:
        objective: ``x -> (f, grad f)`` (the scaled strain energy and its gradient).
        values_and_jacobian: ``x -> (g, dg/dx)``, constraints ``g >= 0`` in m.
        sc: The length scale (> 0).
        maxiter: SLSQP's iteration limit.
        ftol: SLSQP's tolerance on the objective.
    """

    def __init__(
        self,
        objective: Callable[[NDArray], tuple[float, NDArray]],
        values_and_jacobian: Callable[[NDArray], tuple[NDArray, NDArray]],
        sc: float,
        maxiter: int,
        ftol: float,
    ) -> None:
        self._objective, self._values = objective, values_and_jacobian
        self.sc, self.maxiter, self.ftol = sc, maxiter, ftol
        self._cache: dict[str, tuple[NDArray, NDArray, NDArray]] = {}
        self.constraints = [
            {"type": "ineq", "fun": lambda u: self.pair(u)[0], "jac": lambda u: self.pair(u)[1]}
        ]

    def fun(self, u: NDArray) -> tuple[float, NDArray]:
        """The objective times ``sc^2`` and its gradient in ``u``."""
        sc = self.sc
        f, g = self._objective(u / sc)
        return f * sc * sc, g * sc

    def pair(self, u: NDArray) -> tuple[NDArray, NDArray]:
        """The constraints over ``sc`` and their Jacobian in ``u`` (cached for the last ``u``)."""
        sc = self.sc
        hit = self._cache.get("last")
        if hit is None or not np.array_equal(hit[0], u):
            v, j = self._values(u / sc)
            self._cache["last"] = (u.copy(), v / sc, j / sc / sc)
            hit = self._cache["last"]
        return hit[1], hit[2]

    def run(self, start: NDArray, constrained: bool, callback: Callable | None = None) -> object:
        """SLSQP from ``start`` (in ``x``) with a fresh constraint cache.

        Args:
            start: The starting point, unscaled.
            constrained: Whether to pass the constraints (False: none to enforce).
            callback: SLSQP's per-iterate callback, given ``u`` (it may raise
                ``StopIteration`` to end the solve there).

        Returns:
            scipy's ``OptimizeResult``, its ``x`` unscaled.
        """
        self._cache.clear()
        kwargs = {} if callback is None else {"callback": callback}
        with one_blas_thread():
            res = minimize(
                self.fun,
                start * self.sc,
                jac=True,
                method="SLSQP",
                constraints=self.constraints if constrained else [],
                options={"maxiter": self.maxiter, "ftol": self.ftol},
                **kwargs,
            )
        res.x = res.x / self.sc
        return res
