"""The analytic spatial vine, grown and steered step by step: ``AnalyticVine3D``.

The planar :class:`~vine_mujoco.reference.vine.AnalyticVine` in 3D. The paper's models
give a shape for a length and a target curvature vector ``k_t = kappa (cos phi, sin
phi)``: the closed-form arc (Eq. 1-2) when it is clear of every obstacle, else the
spatial interaction optimiser (Eq. 3-4,
:class:`~vine_mujoco.reference.interaction3d.InteractionModel3D`, the ``"ends"`` form,
the ``"laid"`` layout). ``AnalyticVine3D`` follows them along a control sequence with the
MuJoCo vine's tip-growth rule (:func:`vine_mujoco.core.growth.grow_step` with the spatial
pieces of :mod:`vine_mujoco.core.growth3d`):

* **Growth at the tip.** The arcs are laid as the MuJoCo chain's segments (arcs of
  ``VineConfig.segment_length`` from the base and a shorter tip arc): a grown vine's warm
  start keeps every laid arc's curvature vector, the tip arc lengthening with its own,
  and lays the new arcs at the target.
* **Warm starts.** Each solve starts from the previous equilibrium.
* **Swept check and sub-steps.** A solve is accepted only if no segment end's straight
  path (nor a chord point's, with long segments) from the previous equilibrium passes
  through a safe zone (:func:`~vine_mujoco.core.growth3d.swept_depth3d`), and no end moves
  by more than a free vine's swing plus the growth plus :data:`JUMP_TOL`; otherwise the
  change of target is split in two and each half solved in turn, and a failed step with
  growth is redone in two halves of growth and steering: the planar vine's settle,
  :class:`~vine_mujoco.reference.continuation.Continuation`.
* **The settle flow.** Where the halvings fail (a fold whose landing lies across an
  obstacle from the start, by a straight path), the step's equilibrium is reached along
  the energy's proximal flow from the start
  (:func:`~vine_mujoco.reference.flow3d.proximal_flow`: implicit Euler steps of a
  gradient flow subject to Eq. 4, each Eq. 3 with the target field ``(k_t + w k_last) /
  (1 + w)``), each step passing the swept check and moving no end more than
  ``JUMP_TOL``, down to ``w = 0``: the equilibrium. The path is continuous, like the
  MuJoCo vine's damped settle, and the step lands where it leads.

Positions are in the world frame (the base pose places the chain), as
:class:`~vine_mujoco.physics.sim3d.VineSim3D`'s. Units: m, 1/m. Invalid arguments raise a
one-line ``ValueError`` before any work.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import VineConfig, check_length, check_nonnegative
from vine_mujoco.config.checks import check_kvec
from vine_mujoco.config.obstacles3d import BasePose3D, SceneObstacle3D
from vine_mujoco.config.physical import check_paper_model
from vine_mujoco.config.task3d import NO_ANALYTIC_SELF_CONTACT
from vine_mujoco.core.geometry3d import signed_distances
from vine_mujoco.core.growth import GrowthStep, SafeZones, SettleInfo, grow_step
from vine_mujoco.core.growth3d import TipZones3D, jammed3d, swept_depth3d
from vine_mujoco.core.zones import chord_points
from vine_mujoco.reference.chain3d import chain_backbone, chain_frames
from vine_mujoco.reference.continuation import Continuation
from vine_mujoco.reference.flow3d import proximal_flow
from vine_mujoco.reference.interaction3d import InteractionModel3D, InteractionResult3D
from vine_mujoco.reference.kinematics3d import arc_points
from vine_mujoco.reference.vine import JUMP_TOL, PATH_STEP, SWEPT_TOL


@dataclass(frozen=True)
class AnalyticState3D:
    """A restorable state of :class:`AnalyticVine3D` (an equilibrium)."""

    length: float
    """Length (m)."""
    k_target: tuple[float, float]
    """Target curvature vector (1/m)."""
    kvecs: NDArray[np.float64] | None
    """The optimiser's curvature vectors (N, 2) (1/m), or None on the free arc."""
    contacts: tuple
    """The contact records."""


class AnalyticVine3D(Continuation, TipZones3D):
    """The paper's spatial vine, grown and steered step by step (module docstring).

    Args:
        obstacles: :class:`~vine_mujoco.config.obstacles3d.Sphere`, ``Cylinder`` and
            ``Box`` in the world frame (checked: one-line errors).
        vine: Physical parameters, the paper's model only (no body tension, no wrinkling).
        base: Where the base stands and heads (default the origin, heading +x).
        length: Initial length (m), in ``(0, vine.max_length]``.
        k: Initial target curvature vector ``(k1, k2)`` (1/m), ``|k| <= max_curvature``.
        self_contact: Only ``False``: this model has no self-contact (``True`` raises a
            one-line ``ValueError``; ``VineSim3D`` has it).

    The vine starts on its free arc and settles (a free arc that cuts a safe zone raises).

    Example:
        >>> vine = AnalyticVine3D(length=1.0, k=(0.5, 0.5))
        >>> vine.step(0.1, (0.0, 0.1))
    """

    def __init__(
        self,
        obstacles: Iterable[SceneObstacle3D] = (),
        vine: VineConfig | None = None,
        base: BasePose3D | None = None,
        length: float = 1.0,
        k: Sequence[float] = (0.0, 0.0),
        self_contact: bool = False,
    ) -> None:
        if self_contact is not False:
            raise ValueError(NO_ANALYTIC_SELF_CONTACT)
        self._place(vine, obstacles, base)
        check_paper_model(self.vine)
        self._origin, self._rotation = self.base.position, self.base.rotation
        r = self.vine.robot_radius
        self.chord_points = chord_points(self.vine.segment_length, r)
        self._fractions = (np.arange(self.chord_points) + 1.0) / (self.chord_points + 1.0)
        scale = self.vine.length_scale
        self._swept_tol, self._jump_tol = SWEPT_TOL * scale, JUMP_TOL * scale
        self._path_step = PATH_STEP * scale
        self.reset(length, k)

    # --- state -------------------------------------------------------------------------
    def reset(self, length: float, k: Sequence[float] = (0.0, 0.0)) -> SettleInfo:
        """Place the vine on its free arc (``length``, target ``k``), then settle.

        Raises:
            ValueError: For a bad length or curvature vector, or a free arc that cuts
                into a safe zone.
        """
        self._s = check_length("length", length, self.vine.max_length)
        self._kt = np.array(check_kvec("k", k, self.vine.max_curvature))
        self._kappas: NDArray | None = None  # None: the free arc; else (N, 2)
        self._warm: NDArray | None = None  # the grown start of the next solve
        self._solved = (self._s, self._kt)  # where _kappas is the equilibrium
        self._contacts: list[dict] = []
        depth = self.penetration()
        if depth > 0.0:
            raise ValueError(
                f"the free arc (length {length} m, k {self.target_curvature}) cuts "
                f"{depth:.4g} m into an obstacle; start shorter or elsewhere"
            )
        return self.settle()

    def get_state(self) -> AnalyticState3D:
        """A state to :meth:`set_state`."""
        k = None if self._kappas is None else self._kappas.copy()
        return AnalyticState3D(self._s, self.target_curvature, k, tuple(self._contacts))

    def set_state(self, state: AnalyticState3D) -> None:
        """Return to a :meth:`get_state` (an equilibrium)."""
        if not isinstance(state, AnalyticState3D):
            raise ValueError(f"state must be an AnalyticState3D, got {state!r}")
        self._s, self._kt = state.length, np.array(state.k_target)
        self._kappas = None if state.kvecs is None else state.kvecs.copy()
        self._warm = None
        self._solved = (self._s, self._kt)
        self._contacts = list(state.contacts)

    @property
    def length(self) -> float:
        """Current length (m)."""
        return self._s

    @property
    def target_curvature(self) -> tuple[float, float]:
        """Target curvature vector ``(k1, k2)`` (1/m)."""
        return float(self._kt[0]), float(self._kt[1])

    @property
    def n_segments(self) -> int:
        """Arcs of the laid layout at the current length."""
        return self._n(self._s)

    # --- read-outs ---------------------------------------------------------------------
    def _frames(self) -> tuple[NDArray, NDArray]:
        return chain_frames(self._field(), self._deltas(self._s), *self._base_frame())

    def _base_frame(self) -> tuple[NDArray, NDArray]:
        return self._origin, self._rotation

    def points(self) -> NDArray[np.float64]:
        """Segment ends (N + 1, 3) in the world, base first, tip last (m)."""
        return self._frames()[0]

    def tip(self) -> NDArray[np.float64]:
        """Tip position (3,) in the world (m): the closed form (Eq. 2) without obstacles."""
        if not self.obstacles:
            origin, rot = self._base_frame()
            return origin + rot @ arc_points(self._s, self._kt)
        return self.points()[-1]

    def push_heading(self) -> NDArray[np.float64]:
        """The direction the growing tip pushes along: the tangent at the tip (unit, world)."""
        return self._frames()[1][-1][:, 0].copy()

    def curvatures(self) -> NDArray[np.float64]:
        """Curvature vectors (N, 2) of the arcs, base first (1/m; the target when free)."""
        return self._field().copy()

    def contacts(self) -> list[dict]:
        """The optimiser's active constraints (the records of ``InteractionResult3D``)."""
        return list(self._contacts)

    def collision_points(self) -> NDArray[np.float64]:
        """The constrained points (M, 3): the segment ends past the base, then chord points."""
        return self._collision(self.points())

    def _collision(self, points: NDArray) -> NDArray[np.float64]:
        if not self.chord_points:
            return points[1:]
        a, ab = points[:-1], np.diff(points, axis=0)
        inner = a[:, None, :] + self._fractions[None, :, None] * ab[:, None, :]
        return np.vstack([points[1:], inner.reshape(-1, 3)])

    def penetration(self) -> float:
        """The deepest a constrained point lies inside a safe zone (m; <= 0: none)."""
        if not self.obstacles:
            return -math.inf
        gap = signed_distances(self.collision_points(), self._rows) - self.vine.robot_radius
        return float(-gap.min())

    # --- actions -----------------------------------------------------------------------
    def growth_path(self, ds: float) -> NDArray[np.float64]:
        """The points the tip passes growing ``ds`` with the body as it is (from the tip).

        The arc of the target curvature vector from the tip's frame, as chords of at most
        :data:`~vine_mujoco.reference.vine.PATH_STEP` (1 cm for the default vine).
        """
        pieces = max(1, int(np.ceil(ds / self._path_step)))
        points, frames = self._frames()
        local = arc_points(np.linspace(0.0, ds, pieces + 1), self._kt)
        return points[-1][None, :] + local @ frames[-1].T

    def steer(self, dk: Sequence[float]) -> None:
        """Change the target curvature vector by ``dk`` (1/m; no solve)."""
        self._kt = self._kt + np.array([float(dk[0]), float(dk[1])])

    def step(self, ds: float = 0.0, dk: Sequence[float] = (0.0, 0.0)) -> GrowthStep:
        """One control step: grow by up to ``ds``, steer by ``dk``, solve (the growth rule).

        Raises:
            ValueError: If ``ds`` is negative or not finite, the vine would exceed
                ``max_length``, or ``k + dk`` is not a curvature vector within
                ``max_curvature``.
        """
        ds = check_nonnegative("ds", ds)
        check_length("length + ds", self._s + ds, self.vine.max_length)
        dk = check_kvec("dk", dk, math.inf)
        check_kvec("k + dk", (self._kt[0] + dk[0], self._kt[1] + dk[1]), self.vine.max_curvature)
        v = self.vine
        return grow_step(self, ds, dk, v.tip_friction, v.growth_increment, jam=jammed3d)

    def advance(
        self, u: float, dk: Sequence[float], steer: bool, measure: bool
    ) -> tuple[SettleInfo, float]:
        """:meth:`SafeZones.advance <vine_mujoco.core.growth.SafeZones.advance>` in 3D."""
        return SafeZones.advance(self, u, dk, steer, measure)

    # --- helpers -----------------------------------------------------------------------
    def _ends_at(
        self, length: float, kt: NDArray, kvecs: NDArray | None, new_length: float
    ) -> NDArray:
        """Points of the equilibrium ``(length, kt, kvecs)`` at new segment ends.

        The arc positions of the segment ends of a vine of ``new_length``, those within
        ``length``.
        """
        arcs = np.cumsum(self._deltas(new_length))
        arcs = arcs[arcs <= length + 1e-12]
        deltas = self._deltas(length)
        k = self._uniform(kt, deltas.size) if kvecs is None else kvecs
        return chain_backbone(arcs, k, deltas, *self._base_frame())

    # --- the hooks of Continuation -------------------------------------------------------
    def _free_everywhere(self) -> bool:
        return not self.obstacles

    def _uniform(self, kt: NDArray, n: int) -> NDArray:
        return np.tile(np.asarray(kt, dtype=float), (n, 1))

    def _model(self, s: float, n: int) -> InteractionModel3D:
        return InteractionModel3D(
            s, n, self.obstacles, self.vine, base=self.base, layout="laid", contact="ends"
        )

    def _swing(self, kt_from: NDArray, kt: NDArray) -> float:
        return float(np.linalg.norm(kt - kt_from))

    def _paths(self, before: NDArray, after: NDArray) -> tuple[float, float]:
        base = self._origin[None, :]
        p0 = self._collision(np.vstack([base, before]))
        p1 = self._collision(np.vstack([base, after]))
        depth = swept_depth3d(p0, p1, self.obstacles, self.vine.robot_radius)
        moved = float(np.max(np.linalg.norm(after - before, axis=1))) if len(before) else 0.0
        return depth, moved

    def _ends_of(self, model: InteractionModel3D, kappas: NDArray, m: int) -> NDArray:
        return model.points(kappas.ravel())[1 : m + 1]

    def _keep(self, kappas: NDArray | None, contacts: list[dict]) -> None:
        self._kappas, self._contacts = kappas, contacts

    def _field_of(self, res: InteractionResult3D) -> NDArray:
        return res.kvecs

    def _flow(self, s: float, kt: NDArray, x0: NDArray, before: NDArray) -> bool:
        """Settle ``(s, kt)`` along the proximal flow from ``x0`` (module docstring).

        ``before``: the previous equilibrium's segment ends (the first step's swept
        check). Each step must pass the swept check and move no end more than
        :data:`~vine_mujoco.reference.vine.JUMP_TOL`. True when the flow reached an
        equilibrium of ``(s, kt)`` (:func:`~vine_mujoco.reference.flow3d.proximal_flow`);
        it is kept. False leaves the vine as it was.
        """
        last = [before]

        def check(res: InteractionResult3D, _: int) -> float | None:
            depth, moved = self._paths(last[0], res.points[1 : last[0].shape[0] + 1])
            if depth > self._swept_tol:
                return None
            if moved <= self._jump_tol:
                last[0] = res.points[1:]
            return moved

        res = proximal_flow(self._model(s, x0.shape[0]), kt, x0, check, self._jump_tol)
        if res is None:
            return False
        self._keep(res.kvecs, res.contacts)
        return True


__all__ = ["AnalyticState3D", "AnalyticVine3D"]
