"""The env's two backends behind one interface: the paper's analytic models and MuJoCo.

:class:`~vine_mujoco.envs.nav.VineNavEnv` steps either through the same members:
``reset(s, kappa)``, ``step(ds, dkappa)`` (returns the length actually grown, m),
``backbone()``, ``heading()``, ``contact_list()``, ``snapshot()``/``restore(snap)``, and
the attributes ``tip``, ``substeps``, ``settled`` and ``blocked``.

``tip`` is the tip (x, y) in m after the last reset, step or restore: a new array each
time, never written to afterwards (the env keeps them as its trail); it is not set before
the first reset.
"""

from __future__ import annotations

from numpy.typing import NDArray

from vine_mujoco.config.obstacles import SceneObstacle
from vine_mujoco.config.task import NavConfig
from vine_mujoco.physics.sim import VineSim
from vine_mujoco.reference.vine import AnalyticVine


class AnalyticBackend:
    """The paper's models (:class:`AnalyticVine`): closed form, the optimiser in contact.

    Args:
        cfg: The task (its vine, start ``s0``/``kappa0`` and ``self_contact``).
        obstacles: The episode's obstacles.

    Raises:
        ValueError: If the start vine crosses an obstacle or itself (as :class:`AnalyticVine`).
    """

    tip: NDArray

    def __init__(self, cfg: NavConfig, obstacles: tuple[SceneObstacle, ...]) -> None:
        self.vine = AnalyticVine(
            cfg.vine, obstacles, length=cfg.s0, kappa=cfg.kappa0, self_contact=cfg.self_contact
        )
        self.substeps = 0  # no physics substeps: closed form or optimisations
        self.settled = True  # whether the last step's solves converged
        self.blocked = False  # whether the last step's growth was cut short

    @property
    def kappas(self) -> NDArray | None:
        """The optimiser's per-arc curvatures in contact (1/m), None on the free arc."""
        return self.vine.kappas

    def reset(self, s: float, kappa: float) -> None:
        """Lay the vine at length ``s`` (m) and target curvature ``kappa`` (1/m)."""
        self.settled = self.vine.reset(s, kappa).converged
        self.blocked = False
        self.tip = self.vine.tip()

    def step(self, ds: float, dkappa: float) -> float:
        """Grow by ``ds`` (m) and steer by ``dkappa`` (1/m); the length actually grown (m)."""
        info = self.vine.step(ds, dkappa)
        self.settled, self.blocked = info.converged, info.blocked
        self.tip = self.vine.tip()
        return info.grown

    def backbone(self) -> NDArray:
        """The segment ends, base first, tip last: shape (N + 1, 2) (m)."""
        return self.vine.points()

    def heading(self) -> float:
        """The tangent's angle at the tip (rad)."""
        return self.vine.push_heading()

    def contact_list(self) -> list[dict]:
        """The contact records of the current state."""
        return list(self.vine.contacts)

    def snapshot(self) -> tuple:
        """The vine's state and tip, for :meth:`restore`."""
        return (self.vine.get_state(), self.tip.copy())

    def restore(self, snap: tuple) -> None:
        """Return to a :meth:`snapshot` of this backend."""
        self.vine.set_state(snap[0])
        self.tip = snap[1].copy()


class MujocoBackend:
    """The MuJoCo vine (:class:`VineSim`); the members as :class:`AnalyticBackend`'s.

    Args:
        cfg: The task (its vine, start, ``sim`` settings and ``self_contact``).
        obstacles: The episode's obstacles.

    Raises:
        ValueError: If the start vine crosses an obstacle or itself (as :class:`VineSim`).
    """

    tip: NDArray

    def __init__(self, cfg: NavConfig, obstacles: tuple[SceneObstacle, ...]) -> None:
        self.sim = VineSim(
            cfg.vine,
            obstacles,
            length=cfg.s0,
            kappa=cfg.kappa0,
            sim=cfg.sim,
            self_contact=cfg.self_contact,
        )
        self.substeps = 0  # MuJoCo substeps of the last step's settles
        self.settled = True  # whether they converged within SimConfig.max_substeps
        self.blocked = False  # whether the last step's growth was cut short

    def reset(self, s: float, kappa: float) -> None:
        """Lay the vine at length ``s`` (m) and target curvature ``kappa`` (1/m)."""
        self.settled = self.sim.reset(s, kappa).converged
        self.blocked = False
        self.tip = self.sim.tip()

    def step(self, ds: float, dkappa: float) -> float:
        """Grow by ``ds`` (m) and steer by ``dkappa`` (1/m); the length actually grown (m)."""
        info = self.sim.step(ds=ds, dkappa=dkappa)
        self.substeps, self.settled = info.substeps, info.converged
        self.blocked = info.blocked
        self.tip = self.sim.tip()
        return info.grown

    def backbone(self) -> NDArray:
        """The segment ends, base first, tip last: shape (N + 1, 2) (m)."""
        return self.sim.points()

    def heading(self) -> float:
        """The tangent's angle at the tip (rad)."""
        return self.sim.push_heading()

    def contact_list(self) -> list[dict]:
        """The contact records of the current state."""
        return self.sim.contacts()

    def snapshot(self) -> tuple:
        """The simulator's state and tip, for :meth:`restore`."""
        return (self.sim.get_state(), self.tip.copy())

    def restore(self, snap: tuple) -> None:
        """Return to a :meth:`snapshot` of this backend."""
        self.sim.set_state(snap[0])
        self.tip = snap[1].copy()


Backend = AnalyticBackend | MujocoBackend
"""Either backend."""


def make_backend(cfg: NavConfig, obstacles: tuple[SceneObstacle, ...]) -> Backend:
    """The backend ``cfg.backend`` names (``"mujoco"`` or ``"analytic"``) among ``obstacles``.

    Raises:
        ValueError: If the start vine crosses an obstacle or itself.
    """
    if cfg.backend == "mujoco":
        return MujocoBackend(cfg, obstacles)
    return AnalyticBackend(cfg, obstacles)


__all__ = ["AnalyticBackend", "Backend", "MujocoBackend", "make_backend"]
