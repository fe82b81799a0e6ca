"""Growth that can be blocked: the tip-growth rule both models follow.

The paper's interaction model (Eq. 3-4) gives the vine's shape at a given length; it has
no answer for growth into a blocked space. A tip-everting vine grows at its tip only: the
tip advances along its heading, and the laid body does not move with it. When the
growing tip meets an obstacle it either slides along the surface (the body deflects as
the equilibrium dictates) or stalls (it cannot advance; the body does not pass through
and does not buckle). This module is that rule, in one place, for both models
(:class:`vine_mujoco.physics.sim.VineSim` and :class:`vine_mujoco.reference.vine.AnalyticVine`
implement :class:`GrowthModel`):

1. **Free growth to first touch.** The tip's growth path (the tip segment lengthened
   along its heading, new segments at the target curvature) is followed until it would
   first touch a safe circle (radius ``r_o + r_r``, Eq. 4); the vine grows that far
   exactly, then steers and settles (the whole step, when nothing is touched).
2. **Sliding or stalling.** With the tip in contact (within ``Tolerances.contact`` of one or
   more safe circles), the growth direction is projected onto the cone of directions
   that do not enter any of them (frictionless unilateral contacts). The tip stalls when
   that projection is no longer than ``sin(atan(mu))``, ``mu`` =
   :attr:`VineConfig.tip_friction`: for one contact, when the heading lies within the
   friction cone (``tan(theta) <= mu``, theta the angle between the heading and the
   inward normal); a gap narrower than the vine always stalls it, since no direction
   that advances along the heading enters neither circle. Otherwise it slides: the
   vine grows by at most :func:`increment` more and settles, and this repeats.
3. **No growth past a jam.** A sliding increment that leaves the tip wedged (touching
   two or more zones and stalled there, :func:`jammed`) is cut to the least growth that
   jams it: past that the tip cannot advance, and the growth would go into the body.
4. The length actually grown is the state; ``blocked`` says that growth was cut short.

What the tip must not grow into are *safe zones*: capsules given by a centre line
``(x1, y1, x2, y2)`` and a safe radius (``axes`` (K, 4) and ``reach`` (K,), see
:func:`vine_mujoco.core.zones.safe_zones`). A circle's centre line is its centre
twice (a zone of zero length, handled by the circle's exact formulas); a wall's is its
centre line. Distances are to the centre line, less the safe radius.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numba import njit
from numpy.typing import NDArray

from vine_mujoco.config.physical import VineConfig
from vine_mujoco.core.geometry import axis_distance, deepest_kernel, nearest_gap, point_segment
from vine_mujoco.core.sliding import normals_at, slide_arc, slide_kernel, stall_bound, stalled
from vine_mujoco.core.zones import (
    body_circles,
    collision_points,
    first_touch_kernel,
    self_depth,
)

CONTACT_TOL = 1e-3
"""A tip within this distance (m, for the default vine; :class:`Tolerances`) of a safe
circle touches it (resting contacts sit within about 0.2 mm of the surface on MuJoCo, at
it on the analytic model)."""


LENGTH_EPS = 1e-9
"""Growth shorter than this (m, for the default vine; :class:`Tolerances`) is none."""


class GrowthModel(Protocol):
    """What the growth rule needs of a model (both backends provide it)."""

    tol: Tolerances
    """The growth rule's length tolerances for the model's vine (``Tolerances.of``)."""

    @property
    def length(self) -> float:
        """Current length (m)."""

    def tip(self) -> NDArray[np.float64]:
        """Tip position (x, y), m."""

    def tip_heading(self) -> float:
        """Heading of the tip (rad from +x)."""

    def push_heading(self) -> float:
        """Heading the growing tip pushes along, for the stall and the slide (rad from +x).

        The continuum's tangent at the tip, on both models.
        """

    def growth_path(self, ds: float) -> NDArray[np.float64]:
        """Points the tip passes growing ``ds`` with the body as it is (a polyline).

        From the tip on, of arc length ``ds``.
        """

    def grow(self, ds: float) -> None:
        """Lengthen by ``ds`` at the tip (no settle)."""

    def steer(self, dkappa: float) -> None:
        """Change the target curvature (no settle)."""

    def settle(self) -> SettleInfo:
        """Reach the equilibrium."""

    def points(self) -> NDArray[np.float64]:
        """Segment ends, base first (m)."""

    def circles(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """What the tip must not grow into: safe zones' centre lines (K, 4), safe radii (K,)."""

    def tip_gap(self, axes: NDArray[np.float64], reach: NDArray[np.float64]) -> float:
        """The least distance from the tip to a zone's surface (m; ``inf``: none)."""

    def penetration(self) -> float:
        """The deepest a collision point lies inside what it must not enter (m; <= 0: none).

        The segment ends; in the ``ends`` form with long segments, the points inside the
        chords too.
        """

    def plan_round(
        self,
        left: float,
        axes: NDArray[np.float64],
        reach: NDArray[np.float64],
        friction: float,
        growth_increment: float,
        last: bool,
    ) -> tuple[bool, float, bool]:
        """One round's plan of the growth rule: ``(near, u, blocked)`` (:class:`SafeZones`)."""

    def advance(
        self, u: float, dkappa: float, steer: bool, measure: bool
    ) -> tuple[SettleInfo, float]:
        """Grow by ``u``, steer, settle; and the depth reached (:class:`SafeZones`)."""

    def get_state(self) -> object:
        """A state to :meth:`set_state`."""

    def set_state(self, state: object) -> None:
        """Return to a :meth:`get_state`."""


@dataclass(frozen=True)
class SettleInfo:
    """What one quasi-static settle did."""

    substeps: int
    """Settling substeps taken (MuJoCo steps; 0 on the analytic model)."""
    converged: bool
    """Whether it converged: MuJoCo within ``SimConfig.max_substeps``, the optimiser by
    its own test."""


@dataclass(frozen=True)
class GrowthStep:
    """What one control step's growth did."""

    grown: float
    """Length actually grown (m), at most the requested ``ds``."""
    blocked: bool
    """Whether growth was cut short (the tip stalled against an obstacle)."""
    substeps: int
    """Settling substeps spent, over every settle of the step (MuJoCo; 0 analytic)."""
    converged: bool
    """Whether every settle of the step converged."""
    settles: int
    """Settles the step took (1 when the tip touched nothing)."""


@njit(cache=True)
def increment(growth_increment: float, reach: NDArray[np.float64]) -> float:
    """Most length grown between two settles while the tip slides on an obstacle (m).

    ``growth_increment``, and at most a quarter of the smallest safe radius ``reach`` of
    the zones the tip slides on: the tip then never goes past the near half of a circle
    (or of a wall's round end) it slides on before the settle; the zones it does not
    touch bound the increment by its first touch of them instead.
    """
    if reach.size == 0:
        return growth_increment
    return min(growth_increment, 0.25 * np.min(reach))


@njit(cache=True)
def plan_round_kernel(
    x: float,
    y: float,
    heading: float,
    path: NDArray,
    axes: NDArray,
    reach: NDArray,
    left: float,
    friction: float,
    growth_increment: float,
    last: bool,
    contact_tol: float,
    length_eps: float,
) -> tuple[float, bool]:
    """One round of :func:`grow_step` with the tip at ``(x, y)`` near a zone (compiled).

    ``path``: the tip's growth path over ``left``; ``last``: the round limit is reached;
    ``contact_tol`` and ``length_eps``: :attr:`Tolerances.contact` and
    :attr:`Tolerances.length_eps`. Returns ``(u, blocked)``: the length to grow (0 when
    blocked) and whether the tip stalls.
    """
    n = axes.shape[0]
    use = np.ones(n, dtype=np.bool_)
    count = 0
    for k in range(n):
        gap = point_segment(x, y, axes[k, 0], axes[k, 1], axes[k, 2], axes[k, 3]) - reach[k]
        if gap <= contact_tol:
            use[k] = False
            count += 1
    touching = np.empty(count, dtype=np.int64)
    j = 0
    for k in range(n):
        if not use[k]:
            touching[j] = k
            j += 1
    dx = dy = 0.0
    normals = np.empty((0, 2))
    if count:
        normals = normals_at(x, y, axes, touching)
        dx, dy = slide_kernel(math.cos(heading), math.sin(heading), normals)
        if math.hypot(dx, dy) <= stall_bound(friction):
            return 0.0, True
    if last:
        return 0.0, True
    u = left
    if path.shape[0] >= 2:
        u = min(u, first_touch_kernel(path, axes, reach, use))
    if count:  # sliding: a bounded increment, to where it meets another
        u = min(u, increment(growth_increment, reach[touching]))
        arc = slide_arc(x, y, axes, reach, touching, normals, dx, dy, u)
        if arc.shape[0] >= 2:
            u = min(u, first_touch_kernel(arc, axes, reach, use))
    if u <= length_eps:
        return 0.0, True
    return u, False


class SafeZones:
    """``GrowthModel.circles`` and ``GrowthModel.penetration``, once for both models.

    A model using it holds ``_axes`` and ``_reach`` (its obstacles' safe zones,
    :func:`vine_mujoco.core.zones.safe_zones`), ``vine`` (its ``VineConfig``), ``tol``
    (``Tolerances.of(vine)``), ``self_contact`` and ``chord_points`` (the collision points
    inside each chord, :func:`vine_mujoco.core.zones.chord_points`; 0 but in the ``ends``
    form with long segments), and provides ``points()`` and ``push_heading()``.
    """

    _axes: NDArray[np.float64]
    _reach: NDArray[np.float64]
    tol: Tolerances
    chord_points: int

    def circles(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """What the tip must not grow into: centre lines (K, 4) and safe radii (K,).

        The obstacles' safe zones, and with self-contact the body's own circles after
        them (:func:`body_circles`).
        """
        if not self.self_contact:
            return self._axes, self._reach
        c, r = body_circles(self.points(), self.push_heading(), self.vine.robot_radius)
        return np.vstack([self._axes, c]), np.concatenate([self._reach, r])

    def tip_gap(self, axes: NDArray[np.float64], reach: NDArray[np.float64]) -> float:
        """The least distance from the tip to a zone's surface (:func:`nearest_gap`)."""
        x, y = self.tip().tolist()
        return nearest_gap(x, y, axes, reach)

    def penetration(self) -> float:
        """The deepest a segment end lies in an obstacle (m; <= 0: none).

        The points inside the chords too, where there are any (``chord_points``,
        :func:`collision_points`). With self-contact, or in the sphere of another point
        of the chain (the base's included; :func:`self_depth`).
        """
        points = self.points()
        depth = -math.inf
        if self._reach.size:
            inner = self.chord_points
            pts = points[1:] if inner == 0 else collision_points(points, inner)
            depth = deepest_kernel(pts, self._axes, self._reach)
        if self.self_contact:
            depth = max(depth, self_depth(points, self.vine.robot_radius))
        return depth

    def plan_round(
        self,
        left: float,
        axes: NDArray[np.float64],
        reach: NDArray[np.float64],
        friction: float,
        growth_increment: float,
        last: bool,
    ) -> tuple[bool, float, bool]:
        """One round's plan of :func:`grow_step` for growing by ``left`` among ``axes``.

        ``near`` is whether the growth may meet a zone (the tip lies within ``left`` of
        one, to ``tol.contact``); then ``(u, blocked)`` are those of
        :func:`plan_round_kernel` on the tip, its push heading and its growth path, else
        ``(left, False)``. (The MuJoCo model runs the same in one compiled call.)
        """
        x, y = self.tip().tolist()
        tol = self.tol
        if nearest_gap(x, y, axes, reach) > left + tol.contact:
            return False, left, False
        heading, path = self.push_heading(), self.growth_path(left)
        u, blocked = plan_round_kernel(
            x,
            y,
            heading,
            path,
            axes,
            reach,
            left,
            friction,
            growth_increment,
            last,
            tol.contact,
            tol.length_eps,
        )
        return True, u, blocked

    def advance(
        self, u: float, dkappa: float, steer: bool, measure: bool
    ) -> tuple[SettleInfo, float]:
        """One settle of :func:`grow_step`: grow by ``u``, steer by ``dkappa``, settle.

        Grows only when ``u`` is above ``tol.length_eps``, steers only when ``steer``.
        Returns the settle's :class:`SettleInfo` and, when ``measure`` and the settle
        converged, :meth:`penetration` (else NaN). (The MuJoCo model runs the same in one
        compiled call.)
        """
        if u > self.tol.length_eps:
            self.grow(u)
        if steer:
            self.steer(dkappa)
        info = self.settle()
        return info, self.penetration() if measure and info.converged else math.nan


ACCEPT_DEPTH = 5e-4
"""A sliding increment whose settle leaves a segment end deeper than this inside an
obstacle (m, for the default vine; :class:`Tolerances`), or does not converge, is undone
and tried at half the length."""


SLIDE_TRIES = 4
"""Tries of a sliding increment (each half the last) before the tip counts as stalled."""


JAM_TOL = 1e-5
"""A tip this close to two or more zones (m, for the default vine; or inside them) that
stalls there is jammed (:func:`jammed`)."""


JAM_LENGTH = 2e-6
"""How closely (m, for the default vine) :func:`grow_step` finds the least growth that jams
the tip."""


@dataclass(frozen=True)
class Tolerances:
    """The growth rule's length tolerances for one vine (m): :meth:`of`.

    Each is the module constant of the same name (its value for the default vine) times
    the vine's declared :attr:`VineConfig.length_scale`, so that a scene scaled by any
    factor follows the same rule, scaled (the factor is 1.0 by default).
    """

    contact: float = CONTACT_TOL
    """:data:`CONTACT_TOL`: a tip this near a safe zone touches it."""
    accept_depth: float = ACCEPT_DEPTH
    """:data:`ACCEPT_DEPTH`: the deepest a settle may leave a segment end."""
    jam: float = JAM_TOL
    """:data:`JAM_TOL`: a tip this near two zones that stalls is jammed."""
    jam_length: float = JAM_LENGTH
    """:data:`JAM_LENGTH`: the resolution of the least jamming growth."""
    length_eps: float = LENGTH_EPS
    """:data:`LENGTH_EPS`: growth shorter than this is none."""

    @classmethod
    def of(cls, vine: VineConfig) -> Tolerances:
        """The tolerances of ``vine``: the default vine's times its length scale."""
        s = vine.length_scale
        return cls(CONTACT_TOL * s, ACCEPT_DEPTH * s, JAM_TOL * s, JAM_LENGTH * s, LENGTH_EPS * s)


def jammed(model: GrowthModel, friction: float) -> bool:
    """Whether the tip is wedged: touching two or more zones (to ``model.tol.jam``), stalled.

    In a wedge (a gap narrower than the vine, a circle against a wall) the tip cannot
    advance whatever the length grown: growth past the point where it first jams would
    go into the body (the analytic model, whose constraints are exact, bows it; MuJoCo's
    soft contacts squeeze it into the zones).
    """
    axes, reach = model.circles()
    if reach.size < 2:  # one zone never jams the tip (the paper's scenes: no cost)
        return False
    tip = model.tip()
    jam = model.tol.jam
    touching = tuple(np.flatnonzero(axis_distance(tip[None], axes)[0] - reach <= jam).tolist())
    if len(touching) < 2:
        return False
    return stalled(tip, model.push_heading(), axes, friction, touching)


def grow_step(
    model: GrowthModel,
    ds: float,
    dkappa: float,
    friction: float,
    growth_increment: float,
    jam: Callable[[GrowthModel, float], bool] = jammed,
) -> GrowthStep:
    """One control step of ``model``: grow by up to ``ds``, steer by ``dkappa``, settle.

    Implements the rule of the module docstring: what the tip must not grow into is
    :meth:`GrowthModel.circles`, asked again after every settle; ``friction`` is the
    tip's friction coefficient; ``growth_increment`` the most length grown between
    settles while the tip slides (capped by :func:`increment`). Its length tolerances
    are ``model.tol`` (:class:`Tolerances`). ``jam(model, friction)`` is the jam test
    (:func:`jammed`, the planar one; the spatial model passes its own). ``dkappa`` is
    handed to ``model.advance`` as it is (the spatial model's is a vector).
    """
    tol = model.tol
    eps, accept = tol.length_eps, tol.accept_depth
    start = model.length
    target = start + ds
    axes, reach = model.circles()
    if ds <= eps or model.tip_gap(axes, reach) > ds + tol.contact:
        # the growth cannot meet an obstacle: one grow, steer and settle
        info = model.advance(ds, dkappa, True, False)[0]
        return GrowthStep(ds, False, info.substeps, info.converged, 1)
    limit = 8 + 4 * math.ceil(ds / increment(growth_increment, reach))
    substeps, converged, settles, blocked = 0, True, 0, False

    def run(u: float, steer: bool, measure: bool = False) -> tuple[SettleInfo, float]:
        """Grow by ``u``, steer (the step's first settle only), settle; count it."""
        nonlocal substeps, settles
        info, depth = model.advance(u, dkappa, steer, measure)
        settles += 1
        substeps += info.substeps
        return info, depth

    for rounds in range(limit + 1):
        first = rounds == 0
        left = target - model.length
        if not first and (blocked or left <= eps):
            break
        u, state = left, None
        if left > eps:
            if not first:
                axes, reach = model.circles()
            near, u, blocked = model.plan_round(
                left, axes, reach, friction, growth_increment, rounds == limit
            )
            if near:  # the growth may meet a zone
                if not blocked:
                    state = model.get_state()
                if blocked and not first:
                    break
        if state is None:  # no growth, or none that can meet an obstacle: one settle
            converged = run(u, first)[0].converged and converged
            continue
        # Growth among obstacles: accepted only if the settle resolves it (converged, no
        # segment end inside an obstacle); else undone and tried at half the length.
        for _ in range(SLIDE_TRIES):
            info, depth = run(u, first, True)
            if info.converged and depth <= accept:
                break
            model.set_state(state)
            u *= 0.5
        else:  # the tip stalls where it was; the step's steering still happens
            blocked = True
            if first:
                converged = run(0.0, True)[0].converged and converged
            continue
        if u > tol.jam_length and jam(model, friction):
            # wedged: grow only as far as the tip first jams (halving to jam_length)
            lo, hi = 0.0, u
            while hi - lo > tol.jam_length:
                mid = 0.5 * (lo + hi)
                model.set_state(state)
                info, depth = run(mid, first, True)
                if info.converged and depth <= accept and jam(model, friction):
                    hi = mid
                else:
                    lo = mid
            model.set_state(state)
            run(hi, first, True)
    grown = model.length - start if blocked else ds  # ds itself when all of it grew
    return GrowthStep(grown, blocked, substeps, converged, settles)
