"""The analytic vine as a growing, steered body: ``AnalyticVine``.

The paper's models give a shape for a length and a target curvature: the closed-form
arc (Eq. 1-2) when it is clear of every obstacle, else the interaction optimiser (Eq.
3-4, :class:`~vine_mujoco.reference.interaction.InteractionModel`, the paper's
``"ends"`` form). ``AnalyticVine`` follows them along a control sequence with the same
tip-growth rule as the MuJoCo vine (:func:`vine_mujoco.core.growth.grow_step`) and
with continuation, so that it never lands on the far side of an obstacle:

* **Growth at the tip.** The optimiser's sub-segments are laid as the MuJoCo chain's
  segments (the ``"laid"`` layout of
  :class:`~vine_mujoco.reference.interaction.InteractionModel`: arcs of
  ``VineConfig.segment_length`` from the base and a shorter tip arc), so a grown vine's
  warm start keeps every laid arc's curvature, the tip arc lengthening with its own, and
  lays the new arcs at the target curvature. Both backends thus constrain the same
  points of the body (Eq. 4 at the segment ends).
* **Warm starts.** Each solve starts from the previous equilibrium.
* **Swept check and sub-steps.** A solve is accepted only if no segment end's straight
  path (nor a chord point's, with long segments:
  :func:`~vine_mujoco.core.zones.chord_points`) from the previous equilibrium passes
  through an obstacle
  (:func:`~vine_mujoco.core.zones.swept_depth`); otherwise the change of target
  curvature is split in two and each half solved in turn (up to
  :data:`~vine_mujoco.reference.continuation.MAX_HALVINGS` times), as MuJoCo's settle
  cuts back a substep that would tunnel. The settle is
  :class:`~vine_mujoco.reference.continuation.Continuation`, shared with the spatial
  vine.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import (
    Obstacle,
    VineConfig,
    check_finite,
    check_length,
    check_nonnegative,
)
from vine_mujoco.config.obstacles import BasePose, as_base, check_obstacles
from vine_mujoco.config.physical import check_paper_model, check_self_contact
from vine_mujoco.core.frames import Posed, obstacles_to_vine
from vine_mujoco.core.growth import GrowthStep, SafeZones, SettleInfo, Tolerances, grow_step
from vine_mujoco.core.zones import (
    check_start_clear,
    chord_points,
    collision_points,
    safe_zones,
    self_swept_depth,
    swept_depth,
)
from vine_mujoco.reference.arcs import backbone_at, segment_ends
from vine_mujoco.reference.continuation import Continuation
from vine_mujoco.reference.interaction import InteractionModel, InteractionResult
from vine_mujoco.reference.kinematics import planar_tip

SWEPT_TOL = 1e-3
"""A path may enter an obstacle by this much beyond a slide's sagitta (m, for the default
vine: times ``VineConfig.length_scale``)."""
PATH_STEP = 0.01
"""Longest chord of :meth:`AnalyticVine.growth_path` (m, for the default vine: times
``VineConfig.length_scale``)."""
JUMP_TOL = 0.03
"""A solve may move a segment end by this much (m, for the default vine: times
``VineConfig.length_scale``) more than a free vine's swing under
the same change of target curvature (``|dkappa| s^2 / 2``) plus the length grown; more
is a jump to another local minimum: the change is halved, or the solve reported
unconverged (a growth increment is then retried shorter, see
:func:`vine_mujoco.core.growth.grow_step`), unless it is a snap (without growth, a move
that survives :data:`~vine_mujoco.reference.continuation.MAX_HALVINGS` halvings of a
change of target curvature: a fold of the equilibrium path)."""


@dataclass(frozen=True)
class AnalyticState:
    """A restorable state of :class:`AnalyticVine`."""

    length: float
    kappa_target: float
    kappas: NDArray[np.float64] | None
    contacts: tuple


class AnalyticVine(Continuation, SafeZones, Posed):
    """The paper's vine, grown and steered step by step (see the module docstring).

    Args:
        vine: Physical parameters.
        obstacles: Circular obstacles as :class:`Obstacle` or ``(x, y, r)`` triples.
        length: Initial length (m).
        kappa: Initial target curvature (1/m).
        self_contact: The vine's own body is an obstacle for the rest of it (segment
            ends :data:`~vine_mujoco.core.zones.SELF_SKIP` or more apart keep
            ``2 r_r``; :class:`InteractionModel`'s ``self_contact``). Off by default, as
            in the paper's model.
        base: Where the base stands in the world (:class:`BasePose` or ``(x, y,
            heading)``; default the origin, heading +x). ``obstacles`` are given in the
            world and mapped into the vine's frame, where every position and heading this
            model reports lies (:attr:`obstacles` too); ``world_points()``,
            ``world_tip()`` and ``world_tip_heading()`` map them back.
    """

    def __init__(
        self,
        vine: VineConfig | None = None,
        obstacles: Sequence[Obstacle | Sequence[float]] = (),
        length: float = 1.0,
        kappa: float = 0.0,
        self_contact: bool = False,
        base: BasePose | tuple[float, float, float] | None = None,
    ) -> None:
        self.vine = check_paper_model(vine if vine is not None else VineConfig())
        self.self_contact = check_self_contact(self_contact, "ends", self.vine)
        self.base = as_base(base)
        world = check_obstacles(obstacles, self.vine.robot_radius, self.base)
        self.obstacles = obstacles_to_vine(world, self.base)  # the physics' frame
        self._axes, self._reach = safe_zones(self.obstacles, self.vine.robot_radius)
        self.tol = Tolerances.of(self.vine)
        self.chord_points = chord_points(self.vine.segment_length, self.vine.robot_radius)
        scale = self.vine.length_scale
        self._swept_tol, self._jump_tol = SWEPT_TOL * scale, JUMP_TOL * scale
        self._path_step = PATH_STEP * scale
        self.reset(length, kappa)

    # --- state -------------------------------------------------------------------------
    def reset(self, length: float, kappa: float = 0.0) -> SettleInfo:
        """Place the vine on its free arc (``length``, target ``kappa``), then settle."""
        self._s, self._kt = self._check_length("length", length), check_finite("kappa", kappa)
        self._kappas: NDArray | None = None  # None: the free arc
        self._warm: NDArray | None = None  # the grown / steered start of the next solve
        self._solved = (self._s, self._kt)  # where _kappas is the equilibrium
        self.contacts: list[dict] = []
        check_start_clear(  # as VineSim
            self.points(),
            self._axes,
            self._reach,
            self.vine.robot_radius,
            self.self_contact,
            self._s,
            self._kt,
        )
        return self.settle()

    def get_state(self) -> AnalyticState:
        """A state to :meth:`set_state`."""
        k = None if self._kappas is None else self._kappas.copy()
        return AnalyticState(self._s, self._kt, k, tuple(self.contacts))

    def set_state(self, state: AnalyticState) -> None:
        """Return to a :meth:`get_state` (an equilibrium)."""
        self._s, self._kt = state.length, state.kappa_target
        self._kappas = None if state.kappas is None else state.kappas.copy()
        self._warm = None
        self._solved = (self._s, self._kt)
        self.contacts = list(state.contacts)

    @property
    def length(self) -> float:
        """Current length s (m)."""
        return self._s

    @property
    def target_curvature(self) -> float:
        """Current target curvature kappa_t (1/m)."""
        return self._kt

    @property
    def kappas(self) -> NDArray[np.float64] | None:
        """The optimiser's sub-segment curvatures (1/m), or None on the free arc."""
        return self._kappas

    def points(self) -> NDArray[np.float64]:
        """Segment ends, base first, tip last: shape (N + 1, 2) (m)."""
        return segment_ends(self._field(), self._deltas(self._s))[0]

    def tip(self) -> NDArray[np.float64]:
        """Tip position (x, y) in metres."""
        if not self.obstacles and not self.self_contact:  # the closed form (Eq. 2)
            return planar_tip(self._s, self._kt)
        return self.points()[-1]  # the optimiser's shape: its segment ends (Eq. 3-4)

    def tip_heading(self) -> float:
        """Heading of the tip (rad from +x toward +y)."""
        return float(np.dot(self._field(), self._deltas(self._s)))

    def push_heading(self) -> float:
        """Heading the growing tip pushes along (``GrowthModel.push_heading``): the tip's."""
        return self.tip_heading()

    # --- actions -----------------------------------------------------------------------
    def growth_path(self, ds: float) -> NDArray[np.float64]:
        """The points the tip passes growing ``ds`` with the body as it is.

        The arc of the target curvature from the tip, as chords of at most
        :data:`PATH_STEP` (1 cm for the default vine).
        """
        pieces = max(1, int(np.ceil(ds / self._path_step)))
        local = planar_tip(np.linspace(0.0, ds, pieces + 1), self._kt)
        h = self.tip_heading()
        c, s = np.cos(h), np.sin(h)
        rot = np.array([[c, -s], [s, c]])
        return self.tip()[None, :] + local @ rot.T

    def steer(self, dkappa: float) -> None:
        """Change the target curvature by ``dkappa`` (no solve)."""
        self._kt += dkappa

    def step(self, ds: float = 0.0, dkappa: float = 0.0) -> GrowthStep:
        """One control step: grow by up to ``ds``, steer by ``dkappa``, solve.

        The tip-growth rule of :mod:`vine_mujoco.core.growth`.

        Raises:
            ValueError: If ``ds`` is negative or not finite, the vine would exceed
                ``max_length``, or ``dkappa`` is not finite.
        """
        ds = check_nonnegative("ds", ds)
        self._check_length("length + ds", self._s + ds)
        dkappa = check_finite("dkappa", dkappa)
        return grow_step(self, ds, dkappa, self.vine.tip_friction, self.vine.growth_increment)

    def _check_length(self, name: str, length: float) -> float:
        return check_length(name, length, self.vine.max_length)

    # --- helpers -----------------------------------------------------------------------
    def _ends_at(
        self, length: float, kt: float, kappas: NDArray | None, new_length: float
    ) -> NDArray:
        """Points of the equilibrium ``(length, kt, kappas)`` at new segment ends.

        The arc positions of the segment ends of a vine of ``new_length``, those within
        ``length``.
        """
        arcs = np.cumsum(self._deltas(new_length))
        arcs = arcs[arcs <= length + 1e-12]
        return backbone_at(arcs, kt, kappas, length, self._deltas(length))

    # --- the hooks of Continuation -------------------------------------------------------
    def _free_everywhere(self) -> bool:
        return not self.obstacles and not self.self_contact

    def _uniform(self, kt: float, n: int) -> NDArray:
        return np.full(n, kt)

    def _model(self, s: float, n: int) -> InteractionModel:
        return InteractionModel(
            s,
            n,
            self.obstacles,
            self.vine,
            contact="ends",
            self_contact=self.self_contact,
            layout="laid",
        )

    def _swing(self, kt_from: float, kt: float) -> float:
        return abs(kt - kt_from)

    def _paths(self, before: NDArray, after: NDArray) -> tuple[float, float]:
        p0, p1 = before, after
        if self.chord_points:  # the chord points' paths too (ends form, long segments)
            base = np.zeros((1, 2))
            p0 = collision_points(np.vstack([base, before]), self.chord_points)
            p1 = collision_points(np.vstack([base, after]), self.chord_points)
        depth = swept_depth(  # strict: a swing over a small post is sub-stepped
            p0, p1, self._axes, self._reach, self.vine.robot_radius, strict=True
        )
        if self.self_contact:  # the body through itself (the base row is not compared)
            base = np.zeros((1, 2))
            depth = max(
                depth,
                self_swept_depth(
                    np.vstack([base, before]), np.vstack([base, after]), self.vine.robot_radius
                ),
            )
        moved = float(np.max(np.hypot(*(after - before).T))) if before.shape[0] else 0.0
        return depth, moved

    def _ends_of(self, model: InteractionModel, kappas: NDArray, m: int) -> NDArray:
        return segment_ends(kappas, model.deltas)[0][1 : m + 1]

    def _keep(self, kappas: NDArray | None, contacts: list[dict]) -> None:
        self._kappas, self.contacts = kappas, contacts

    def _field_of(self, res: InteractionResult) -> NDArray:
        return res.kappas
