"""Where the two backends part, and where their growth decisions sit on a knife edge.

Used by :mod:`vine_mujoco.validation.stress` (``episodes_parted``, ``parted``,
``knife_edges``) and :mod:`~vine_mujoco.validation.stress3d` (``knife_edges``): the same
episode on both backends parts where their tips are more than :data:`PARTED_GAP` apart; a
state is on a knife edge of the growth rule (:mod:`vine_mujoco.core.growth`) where a small
difference between the two models' states could turn its next decision (touch or not,
stall or slide). Lengths in m, angles in rad.
"""

from __future__ import annotations

import math

import numpy as np

from vine_mujoco.core.geometry import axis_distance
from vine_mujoco.core.growth import CONTACT_TOL
from vine_mujoco.core.growth3d import clearances, slide_direction, touching
from vine_mujoco.core.sliding import normals_at, slide_kernel

EDGE_GAP = 2e-4
"""A tip gap (m) within this of ``CONTACT_TOL`` is a knife edge of the touch decision
(MuJoCo's resting contacts sit up to about 0.2 mm from where the analytic model's do)."""
EDGE_ANGLE = math.radians(0.5)
"""A push within this angle (rad) of the friction cone's boundary is a knife edge of the
stall decision: the slide direction's length ``sin(a)`` with ``|a - atan(mu)|`` below it."""
PARTED_GAP = 0.05
"""Tips more than this apart (m) at any step part an episode (``episodes_parted``)."""


def knife_edge(
    tip: np.ndarray, heading: float, circles: tuple, friction: float
) -> tuple[bool, bool]:
    """Whether the tip sits on a knife edge of the growth rule's decisions: (touch, stall).

    Touch: its least gap to a safe zone lies within :data:`EDGE_GAP` of ``CONTACT_TOL``.
    Stall: touching (to ``CONTACT_TOL``), the slide of its push ``heading`` over the zones
    it touches (:func:`vine_mujoco.core.sliding.slide`) has length ``sin(a)`` with ``a``
    within :data:`EDGE_ANGLE` of ``atan(friction)``, the friction cone's boundary.
    """
    axes, reach = circles[0], circles[1]
    if axes.shape[0] == 0:
        return False, False
    gaps = axis_distance(tip[None, :], axes)[0] - reach
    touch = bool(abs(float(gaps.min()) - CONTACT_TOL) <= EDGE_GAP)
    touching = tuple(np.flatnonzero(gaps <= CONTACT_TOL).tolist())
    if not touching:
        return touch, False
    normals = normals_at(float(tip[0]), float(tip[1]), axes, np.array(touching, dtype=np.int64))
    moved = math.hypot(*slide_kernel(math.cos(heading), math.sin(heading), normals))
    angle = math.asin(min(moved, 1.0))
    return touch, abs(angle - math.atan(friction)) <= EDGE_ANGLE


def knife_edge3d(
    tip: np.ndarray, heading: np.ndarray, obstacles: tuple, robot_radius: float, friction: float
) -> tuple[bool, bool]:
    """:func:`knife_edge` among 3D obstacles: (touch, stall).

    ``heading`` is the tip's push direction (unit, 3D); the slide is the projection onto
    the cone of directions entering no touched zone
    (:func:`vine_mujoco.core.growth3d.slide_direction`).
    """
    if not obstacles:
        return False, False
    gaps = clearances(np.asarray(tip, dtype=float)[None], obstacles, robot_radius)[0][:, 0]
    touch = bool(abs(float(gaps.min()) - CONTACT_TOL) <= EDGE_GAP)
    _, normals = touching(tip, obstacles, robot_radius, CONTACT_TOL)
    if normals.shape[0] == 0:
        return touch, False
    moved = float(np.linalg.norm(slide_direction(heading, normals)))
    angle = math.asin(min(moved, 1.0))
    return touch, abs(angle - math.atan(friction)) <= EDGE_ANGLE


def parting(gaps: list[float], limit: float = PARTED_GAP) -> tuple[int, float] | None:
    """Where an episode's tips part: ``(first step more than limit apart, largest gap)``.

    Args:
        gaps: The tip gap (m) after each step both backends ran, step 0 first.
        limit: The gap (m) beyond which the tips have parted.

    Returns:
        None if no gap exceeds ``limit``.
    """
    for t, g in enumerate(gaps):
        if g > limit:
            return t, max(gaps)
    return None


__all__ = ["EDGE_ANGLE", "EDGE_GAP", "PARTED_GAP", "knife_edge", "parting"]
