"""What planners, baselines and checks ask of the env beside the Gymnasium API.

:class:`PlannerHooks` is mixed into :class:`~vine_mujoco.envs.nav.VineNavEnv`: the
breadth-first planner (:mod:`vine_mujoco.rl.planning`) branches with :meth:`save_state`,
:meth:`load_state` and :meth:`successor` and reads :attr:`length`,
:attr:`target_curvature`, :attr:`tip` and :attr:`goal`; the greedy baseline looks one step
ahead with :meth:`peek_distance`; datasets of visited states recompute observations with
:meth:`observe` and :meth:`observe_toward`; the stress and bench checks read :meth:`backbone`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.obstacles import BasePose
from vine_mujoco.config.task import NavConfig
from vine_mujoco.core.frames import to_world
from vine_mujoco.envs.actions import Action
from vine_mujoco.envs.backends import Backend
from vine_mujoco.envs.observations import observe


class PlannerHooks:
    """The vine's state, snapshots, successors and a one-step look-ahead.

    The env it is mixed into holds the state these read: ``_backend``
    (:data:`~vine_mujoco.envs.backends.Backend`), ``_s`` (m), ``_kappa`` (1/m), ``_rates``
    (``(ds/dt, dkappa/dt)``), ``_goal`` (None before the first reset), ``_zones``,
    ``config``, and provides ``_require_reset(what)``, ``_check_action(action)``,
    ``_action_deltas(a, s, kappa)``, ``_goal_in_vine(goal)`` and ``_distance()``.
    """

    _backend: Backend
    _base: BasePose
    _s: float
    _kappa: float
    _rates: tuple[float, float]
    _goal: NDArray[np.float64] | None

    def backbone(self) -> NDArray[np.float64]:
        """The segment ends, base first, tip last: shape (N + 1, 2), on both backends (m).

        In the world frame (the base at ``NavConfig.base``).
        """
        self._require_reset("backbone")
        return to_world(self._backend.backbone(), self._base)

    @property
    def length(self) -> float:
        """Current length s (m)."""
        return self._s

    @property
    def target_curvature(self) -> float:
        """Current target curvature kappa (1/m)."""
        return self._kappa

    @property
    def tip(self) -> NDArray[np.float64]:
        """The tip (x, y) in metres, in the world frame (a copy): ``info["tip"]`` of the state.

        Raises:
            gymnasium.error.ResetNeeded: Before the first ``reset``.
        """
        self._require_reset("tip")
        return to_world(self._backend.tip.copy(), self._base)

    def observe(self) -> Any:
        """The observation of the current state and goal, as ``step`` would return it here.

        After :meth:`load_state` it is the observation of the saved state (its rates
        included) toward the current goal.

        Raises:
            gymnasium.error.ResetNeeded: Before the first ``reset``.
        """
        self._require_reset("observe")
        return self._observation(self._distance())

    def observe_toward(self, goal: Any, task: NavConfig | None = None) -> Any:
        """The observation of the current state toward ``goal``, in ``task``'s observation.

        The same, bit for bit, as :meth:`observe` in an env of ``task`` reset toward
        ``goal`` with this state loaded; the env's goal stays. One state observed toward
        many goals, in several observations, costs one :meth:`load_state`.

        Args:
            goal: The goal (x, y) in metres, in the world frame.
            task: Whose ``observation``, ``rays``, ``ray_range`` and ``surfaces`` to use
                (default this env's); the scene and the vine stay this env's.

        Raises:
            gymnasium.error.ResetNeeded: Before the first ``reset``.
            ValueError: For a goal beyond the observation's bounds.
        """
        self._require_reset("observe_toward")
        gv = self._goal_in_vine(np.asarray(goal, dtype=float))
        (x, y), (gx, gy) = self._backend.tip.tolist(), gv.tolist()
        d = math.hypot(x - gx, y - gy)
        c = self.config if task is None else task
        return observe(c, self._backend, self._zones, self._s, self._kappa, self._rates, gv, d)

    @property
    def goal(self) -> NDArray[np.float64]:
        """The current goal (x, y) in metres, in the world frame (a copy)."""
        self._require_reset("goal")
        return self._goal.copy()

    def peek_distance(self, action: Any) -> float:
        """Tip-goal distance (m) after ``action`` from the current state; the state is kept.

        A one-step look-ahead for baselines and planners (goal changes not sampled).

        Raises:
            gymnasium.error.ResetNeeded: Before the first ``reset``.
            ValueError: For an action outside the action space.
        """
        self._require_reset("peek_distance")
        ds, dk = self._action_deltas(self._check_action(action))
        b = self._backend
        snap, last = b.snapshot(), (b.substeps, b.settled, b.blocked)
        b.step(ds, dk)
        d = self._distance()
        b.substeps, b.settled, b.blocked = last
        self._backend.restore(snap)
        return d

    def save_state(self) -> tuple:
        """A snapshot of the vine (shape, s, kappa, rates) for :meth:`load_state`.

        The goal, the tip trail and the random generator are not part of it: planners
        branch from a state without disturbing the episode's goal sequence.
        """
        return (self._backend.snapshot(), self._s, self._kappa, self._rates)

    def load_state(self, state: tuple) -> None:
        """Return the vine to a snapshot taken by :meth:`save_state` of this env."""
        snap, self._s, self._kappa, self._rates = state
        self._backend.restore(snap)

    def successor(self, state: tuple, action: int) -> tuple[float, float]:
        """The (s, kappa) that ``action`` leads to from the :meth:`save_state` ``state``.

        Exactly what ``step`` gives unless its growth is blocked (then s is less);
        nothing is simulated.

        Raises:
            ValueError: For an action outside the action space.
        """
        _, s, kappa, _ = state
        ds, dk = self._action_deltas(self._check_action(action), s, kappa)
        return s + ds, kappa + dk

    # --- provided by the env ---------------------------------------------------------------
    def _require_reset(self, what: str) -> None:
        raise NotImplementedError

    def _check_action(self, action: Any) -> Action:
        raise NotImplementedError

    def _action_deltas(
        self, a: Action, s: float | None = None, kappa: float | None = None
    ) -> tuple[float, float]:
        raise NotImplementedError

    def _distance(self) -> float:
        raise NotImplementedError

    def _observation(self, d: float) -> Any:
        raise NotImplementedError


__all__ = ["PlannerHooks"]
