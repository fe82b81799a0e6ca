"""Scale-free physics: a scene scaled by any factor gives the same shape, scaled.

A trial-like scene in units (a vine of radius 2 units, segments of 6.4 units, growing
unsteered 2 units a step into a slanted wall it slides along, toward a corner that
stalls it), simulated at 1/50 to 1/300 m per unit: ``VineConfig.scaled`` of the vine at
1/80 (``gamma2 = 0.01 J m^3`` there, a declared length scale of 0.5), the walls scaled
alike. Every length tolerance of growth, settling and contact follows the declared
``VineConfig.length_scale``, which ``scaled`` multiplies, so both backends give
the same lengths, stalls and shapes in units at every scale (to 1e-6 of the length; the
tolerances at a fixed millimetre stalled the tip at 176.75 units at 1/80 and below, at
176.81 at 1/50).
"""

from __future__ import annotations

import numpy as np
import pytest

from vine_mujoco.config import SimConfig, VineConfig
from vine_mujoco.config.obstacles import Wall
from vine_mujoco.core.growth import ACCEPT_DEPTH, CONTACT_TOL, Tolerances
from vine_mujoco.physics.sim import VineSim
from vine_mujoco.reference.vine import AnalyticVine

UNIT_VINE = VineConfig(
    robot_radius=2.0 / 80,
    segment_length=6.4 / 80,
    max_length=260 / 80,
    growth_increment=0.05,
    length_scale=0.5,
)
"""The trial-like vine at 1/80 m per unit (radius 2 units, segments 6.4 units; the
tolerances of a scene half the default vine's)."""
SLIDE = (80.0, -20.0, 180.0, 20.0, 1.0)
"""The wall the vine meets at x = 130 units and slides along (units)."""
CORNER = (180.0, 20.0, 150.0, 60.0, 1.0)
"""The wall that closes a corner with :data:`SLIDE` (units)."""
OPEN = (180.0, 20.0, 200.0, 60.0, 1.0)
"""A wall past :data:`SLIDE`'s end that the sliding tip passes (units)."""


def grow_scene(
    cls: type, scale: float, second: tuple, start: float, steps: int, ds: float = 2.0
) -> tuple:
    """Grow the scene at ``scale`` m per unit, ``ds`` units a step.

    Returns ``(length, blocked steps, points)`` in units.
    """
    vine = UNIT_VINE.scaled(80 * scale)
    walls = [Wall(*[c * scale for c in w[:4]], w[4] * scale) for w in (SLIDE, second)]
    sim = cls(vine=vine, obstacles=walls, length=start * scale)
    blocked = 0
    for _ in range(steps):
        blocked += sim.step(ds=ds * scale, dkappa=0.0).blocked
    return sim.length / scale, blocked, sim.points() / scale


def test_tolerances_are_the_constants_at_the_declared_scale_1_whatever_the_radius():
    for vine in (VineConfig(), VineConfig(robot_radius=0.02, segment_length=0.2)):
        assert vine.length_scale == 1.0
        assert Tolerances.of(vine) == Tolerances()
        assert Tolerances.of(vine).accept_depth == ACCEPT_DEPTH  # bit-equal
        assert SimConfig().penetration_for(vine) == SimConfig().max_penetration
    tol = Tolerances.of(VineConfig().scaled(0.25))
    assert tol.contact == pytest.approx(0.25 * CONTACT_TOL, rel=1e-15)
    assert tol.accept_depth == pytest.approx(0.25 * ACCEPT_DEPTH, rel=1e-15)
    assert SimConfig().penetration_for(VineConfig(length_scale=2.0)) == pytest.approx(6e-4)
    with pytest.raises(ValueError, match="length_scale must be > 0"):
        VineConfig(length_scale=0.0)


def test_scaled_vine_keeps_every_ratio():
    v = VineConfig().scaled(0.02)
    assert v.robot_radius / v.segment_length == pytest.approx(0.05 / 0.08)
    assert v.gamma2 / v.gamma1 / v.segment_length**2 == pytest.approx(0.01 / 0.08**2)
    assert v.max_length == pytest.approx(0.1) and v.tip_friction == 0.3
    assert v.length_scale == pytest.approx(0.02)
    assert VineConfig(tension_length=0.5).scaled(0.1).tension_length == pytest.approx(0.05)
    with pytest.raises(ValueError, match="factor"):
        VineConfig().scaled(0.0)


@pytest.mark.parametrize("second", [CORNER, OPEN], ids=["corner", "open"])
def test_mujoco_scene_gives_the_same_shape_at_every_scale(second):
    runs = [grow_scene(VineSim, s, second, 10.0, 120) for s in (1 / 50, 1 / 80, 1 / 150, 1 / 300)]
    length, blocked, points = runs[1]
    if second is CORNER:  # stalled in the corner, at every scale alike
        assert length == pytest.approx(176.807, abs=1e-3) and blocked == 37
    else:  # slid along the wall and past it: the whole growth at every scale
        assert length == pytest.approx(250.0) and blocked == 0
        assert points[-1] == pytest.approx([234.339, 80.132], abs=1e-3)
    for run_length, run_blocked, run_points in runs:
        assert run_blocked == blocked
        assert abs(run_length - length) <= 1e-6 * length
        assert run_points.shape == points.shape
        assert np.max(np.hypot(*(run_points - points).T)) <= 1e-6 * length


def test_analytic_scene_gives_the_same_shape_at_every_scale():
    # the slide along the wall only (the optimiser takes about 0.4 s a sliding step)
    runs = [grow_scene(AnalyticVine, s, CORNER, 120.0, 5, 4.0) for s in (1 / 50, 1 / 300)]
    (length, blocked, points), (other, other_blocked, other_points) = runs
    assert length == pytest.approx(140.0) and blocked == other_blocked == 0
    assert points[-1, 1] > 5.0  # the tip slid up along the wall (it crosses y = 0 at x = 130)
    # SLSQP runs on curvatures times the length scale: 8e-10 of the length apart here
    # (its absolute tolerances on the metres and 1/m of each scale: 2.6e-8)
    assert abs(other - length) <= 5e-9 * length
    assert np.max(np.hypot(*(other_points - points).T)) <= 5e-9 * length
