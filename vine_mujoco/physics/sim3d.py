"""The growing spatial vine in MuJoCo: :class:`VineSim3D`.

A chain of capsules on two hinges per joint (:mod:`~vine_mujoco.physics.mjcf3d`), steered
by a target curvature vector ``k = (k1, k2) = kappa (cos phi, sin phi)`` (paper Eq. 1-2
with its bending plane; :mod:`vine_mujoco.reference.kinematics3d`'s frames), grown at the
tip from a preallocated pool (growth writes segment lengths and constants into the
compiled model, as the planar pool does) and settled to the quasi-static equilibrium of
the strain energy (Eq. 3) among spheres, cylinders and boxes (Eq. 4;
:mod:`~vine_mujoco.physics.settle3d`). A control step follows the planar tip-growth rule
(:func:`vine_mujoco.core.growth.grow_step`) with its spatial pieces
(:mod:`vine_mujoco.core.growth3d`): free growth to first touch, sliding along a surface or
stalling in the friction cone, no growth past a jam, increments undone when a settle leaves
a point inside; self-contact as an option (the body's own capsules). Not in 3D yet: the
``chords`` form, body tension and wrinkling.

Positions are in the world frame (the base pose places the chain). Units: m, 1/m, rad,
N. Invalid arguments raise a one-line ``ValueError`` before any work.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace

import mujoco
import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import SimConfig, VineConfig, check_finite
from vine_mujoco.config.checks import check_kvec
from vine_mujoco.config.obstacles3d import BasePose3D, SceneObstacle3D
from vine_mujoco.config.physical import check_self_contact
from vine_mujoco.core.growth import GrowthStep, SettleInfo, grow_step
from vine_mujoco.physics.libmujoco import PYTHON, warn_python_loop
from vine_mujoco.physics.libmujoco import status as direct_status
from vine_mujoco.physics.pool3d import Pool3D
from vine_mujoco.physics.settle3d import SettleSpec3D, direct_args, settle3d
from vine_mujoco.physics.tip3d import TipRule3D, jammed3d


@dataclass(frozen=True)
class VineState3D:
    """A restorable snapshot of the spatial vine."""

    length: float
    """Length (m)."""
    k_target: tuple[float, float]
    """Target curvature vector (1/m)."""
    qpos: NDArray[np.float64]
    """The whole ``qpos`` of the stage that holds ``length``."""


DEFAULT_WEIGHT_PER_M = 0.14
"""The weight of ``gravity=True`` (N/m): a thin polyethylene tube of the default vine's
radius (0.05 m, a 50 um wall, 920 kg/m^3: 14.5 g/m) under 9.81 m/s^2, air inside. An estimate
for a light vine, not a measurement; pass a number for another."""


def check_gravity(gravity: object) -> float:
    """The weight per metre (N/m) that ``gravity`` asks for: ``False`` 0, ``True`` the default.

    Raises:
        ValueError: Unless a bool or a finite number >= 0.
    """
    if gravity is True:
        return DEFAULT_WEIGHT_PER_M
    if gravity is False:
        return 0.0
    value = check_finite("gravity", gravity)
    if value < 0.0:
        raise ValueError(
            f"gravity must be True, False or a weight per metre >= 0 N/m, got {gravity!r}"
        )
    return value


class VineSim3D(TipRule3D, Pool3D):
    """A spatial growing vine robot simulated in MuJoCo.

    Args:
        obstacles: :class:`~vine_mujoco.config.obstacles3d.Sphere`, ``Cylinder`` and
            ``Box`` in the world frame (checked: one-line errors).
        vine: Physical parameters (segment length, gamma1, gamma2, r_r, max length,
            tip friction, growth increment). Body tension and wrinkling are refused.
        base: Where the base stands and heads (default the origin, heading +x).
        length: Initial length (m), in ``(0, vine.max_length]``.
        k: Initial target curvature vector ``(k1, k2)`` (1/m).
        sim: Numerical settings (timestep, tolerance, max_substeps, max_penetration).
        gravity: The vine's weight, pulling toward -z. ``False`` (default): none, as in
            the paper's model. ``True``: :data:`DEFAULT_WEIGHT_PER_M`. A number: the
            weight per metre of body (N/m, finite, >= 0), applied at each segment's middle.
            The energy is then no longer quadratic, so settles take more substeps.
        self_contact: The vine's own body is an obstacle for the rest of it (off by
            default, as in the paper's model): segments
            :data:`~vine_mujoco.core.zones.SELF_SKIP` (3) or more apart keep their axes
            ``2 r_r`` apart (their capsules collide in MuJoCo; the settle's tunnelling check
            and the growth rule's zones cover them). Needs ``segment_length >=
            robot_radius``.

    The vine starts on its free arc and settles (a no-op unless the arc meets an
    obstacle; one that cuts the arc raises).

    Example:
        >>> sim = VineSim3D(length=1.0, k=(0.5, 0.5))
        >>> sim.step(0.1, (0.0, 0.1))
    """

    def __init__(
        self,
        obstacles: Iterable[SceneObstacle3D] = (),
        vine: VineConfig | None = None,
        base: BasePose3D | None = None,
        length: float = 1.0,
        k: Sequence[float] = (0.0, 0.0),
        sim: SimConfig | None = None,
        gravity: bool | float = False,
        self_contact: bool = False,
    ) -> None:
        self._place(vine, obstacles, base)
        self.self_contact = check_self_contact(self_contact, "ends", self.vine)
        if self.vine.tension_length is not None or self.vine.kink_radius is not None:
            raise ValueError(
                "vine: body tension (tension_length) and wrinkling (kink_radius) are not "
                "modelled in 3D; leave them None"
            )
        self.sim_config = sim if sim is not None else SimConfig()
        if not isinstance(self.sim_config, SimConfig):
            raise ValueError(f"sim must be a SimConfig, got {self.sim_config!r}")
        self.weight_per_m = check_gravity(gravity)
        self._loop = direct_status()  # VINE_MUJOCO_DIRECT is read here, when the sim is built
        self._direct_args: dict[int, tuple] = {}  # per pool stage's data (they live on)
        self.substep_log: list | None = None
        """When a list, every settle appends its substeps' starts and its end to it
        (:class:`~vine_mujoco.physics.settle3d.SubstepEntry`); None (default): nothing."""
        self._k = (0.0, 0.0)
        self.reset(length, k)

    # --- state -----------------------------------------------------------------------
    def reset(self, length: float, k: Sequence[float] = (0.0, 0.0)) -> SettleInfo:
        """Place the vine on its free arc (``length``, target ``k``), then settle.

        Raises:
            ValueError: For a bad length or curvature vector, or a free arc that cuts
                into an obstacle.
        """
        length = self._check_length("length", length)
        k = check_kvec("k", k, self.vine.max_curvature)
        self._use_stage(self._stage_size(length))
        mujoco.mj_resetData(self.model, self.data)
        self._k = k
        self._apply(length)
        self.data.qpos[self._qadr[: self._n]] = self._rest
        mujoco.mj_kinematics(self.model, self.data)
        depth = self.penetration()
        if depth > 0.0:
            raise ValueError(
                f"the free arc (length {length} m, k {k}) cuts {depth:.4g} m into an "
                "obstacle; start shorter or elsewhere"
            )
        return self.settle()

    def get_state(self) -> VineState3D:
        """A snapshot to restore with :meth:`set_state`."""
        return VineState3D(self._length, self._k, self.data.qpos.copy())

    def set_state(self, state: VineState3D) -> None:
        """Restore a snapshot taken by :meth:`get_state` (velocities zero)."""
        if not isinstance(state, VineState3D) or state.qpos.shape != (
            2 * self._stage_size(state.length),
        ):
            raise ValueError(f"state must be a VineState3D of this sim, got {state!r}")
        self._k = state.k_target
        self._apply(state.length)
        self.data.qpos[:] = state.qpos
        self.data.qvel[:] = 0.0
        mujoco.mj_kinematics(self.model, self.data)

    # --- actions ---------------------------------------------------------------------
    def steer(self, dk: Sequence[float]) -> None:
        """Change the target curvature vector by ``dk`` (1/m; does not settle)."""
        dk = check_kvec("dk", dk, math.inf)
        if dk != (0.0, 0.0):
            self.set_target_curvature((self._k[0] + dk[0], self._k[1] + dk[1]))

    def set_target_curvature(self, k: Sequence[float]) -> None:
        """Set the target curvature vector of the whole body (1/m; does not settle)."""
        self._k = check_kvec("k", k, self.vine.max_curvature)
        self._write_rest()

    def step(self, ds: float = 0.0, dk: Sequence[float] = (0.0, 0.0)) -> GrowthStep:
        """One control step: grow by up to ``ds``, steer by ``dk``, settle.

        The tip-growth rule (:func:`vine_mujoco.core.growth.grow_step`): free growth to
        the first touch, then sliding increments with a settle after each, or a stall
        (``blocked``) when the tip's slide direction lies within the friction cone.
        """
        ds = self._check_ds(ds)
        dk = check_kvec("dk", dk, math.inf)
        check_kvec("k + dk", (self._k[0] + dk[0], self._k[1] + dk[1]), self.vine.max_curvature)
        v = self.vine
        return grow_step(self, ds, dk, v.tip_friction, v.growth_increment, jam=jammed3d)

    def ramp_target_curvature(self, k: Sequence[float], steps: int = 20) -> list[SettleInfo]:
        """Quasi-static continuation: ramp the target to ``k`` in ``steps`` equal increments.

        Each increment settles: the paper's protocol.
        """
        k = check_kvec("k", k, self.vine.max_curvature)
        if isinstance(steps, bool) or int(steps) != steps or steps < 1:
            raise ValueError(f"steps must be an integer >= 1, got {steps!r}")
        k0 = self._k
        infos = []
        for i in range(1, int(steps) + 1):
            f = i / steps
            self.set_target_curvature((k0[0] + (k[0] - k0[0]) * f, k0[1] + (k[1] - k0[1]) * f))
            infos.append(self.settle())
        return infos

    @property
    def settle_loop(self) -> tuple[str, str]:
        """Which loop :meth:`settle` runs, ``"compiled"`` or ``"python"``, and why.

        The compiled loop (:func:`~vine_mujoco.physics.settle3d_loop.settle_substeps3d`)
        runs where the direct calls can be trusted (:func:`vine_mujoco.physics.libmujoco.status`,
        read when the sim is built); a settle that logs substeps (``substep_log``) and
        every settle with self-contact run the Python loop (the same trajectory).
        """
        if self.self_contact:
            return PYTHON, "self-contact runs the Python loop"
        return self._loop.loop, self._loop.reason

    def _stage_direct_args(self) -> tuple | None:
        """The compiled settle's direct calls for the current stage (built once per stage)."""
        lib = self._loop.direct
        if lib is None:
            return None
        key = id(self.data)
        if key not in self._direct_args:
            self._direct_args[key] = direct_args(lib, self.model, self.data)
        return self._direct_args[key]

    def settle(self) -> SettleInfo:
        """Step MuJoCo from rest to the quasi-static equilibrium (:func:`settle3d`)."""
        n = self._n
        colliders = self._colliders[:n].ravel()
        spec = SettleSpec3D(
            self.model,
            self.data,
            colliders,
            self.obstacles,
            self.vine.robot_radius,
            self.sim_config.penetration_for(self.vine),
            self.sim_config.tolerance / self.model.opt.timestep,
            self.sim_config.max_substeps * self.substep_budget,
            rows=self._rows,
            quadratic=self.weight_per_m == 0.0,
            log=None if self.substep_log is None else [],
            self_base=self.base.position if self.self_contact else None,
            self_stride=self._colliders.shape[1],
            direct=self._loop.direct,
            direct_args=self._stage_direct_args(),
        )
        if spec.log is None and not self.self_contact and self._loop.direct is None:
            warn_python_loop(self._loop.reason)
        k, converged = settle3d(spec)
        self._contacts_current = converged
        if spec.log is not None:
            self.substep_log += [replace(e, length=self._length, k=self._k) for e in spec.log]
        return SettleInfo(k, converged)

    def advance(
        self, u: float, dk: Sequence[float], steer: bool, measure: bool
    ) -> tuple[SettleInfo, float]:
        """One settle of the growth rule, continued (:meth:`TipRule3D.advance`)."""
        return TipRule3D.advance(self, u, dk, steer, measure)


__all__ = ["DEFAULT_WEIGHT_PER_M", "VineSim3D", "VineState3D", "check_gravity", "check_kvec"]
