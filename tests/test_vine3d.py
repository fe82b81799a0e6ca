"""AnalyticVine3D: the free arc, growth into contact, the stall, the swept check, states, errors."""

import math

import numpy as np
import pytest

from vine_mujoco.config import VineConfig
from vine_mujoco.config.obstacles3d import BasePose3D, Box, Cylinder, Sphere
from vine_mujoco.physics.sim3d import VineSim3D
from vine_mujoco.reference.kinematics3d import arc_frame, arc_points
from vine_mujoco.reference.vine3d import AnalyticState3D, AnalyticVine3D

POST = Cylinder(1.5, 0.4, -1.0, 1.5, 0.4, 1.0, 0.2)
STEPS = [(0.1, (0.02, 0.01))] * 20
"""Grow and bend toward +y and +z: onto POST from the fifth step on, then along it."""


def test_a_free_vine_is_the_closed_form_arc_after_any_steps():
    vine = AnalyticVine3D(length=1.0, k=(0.5, 0.5))
    rng = np.random.default_rng(3)
    for _ in range(15):
        vine.step(float(rng.uniform(0.0, 0.1)), tuple(rng.uniform(-0.05, 0.05, 2)))
    s, k = vine.length, vine.target_curvature
    np.testing.assert_allclose(vine.tip(), arc_points(s, k), rtol=0, atol=1e-12)
    arcs = np.minimum(np.arange(vine.n_segments + 1) * vine.vine.segment_length, s)
    np.testing.assert_allclose(vine.points(), arc_points(arcs, k), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(vine.curvatures(), np.tile(k, (vine.n_segments, 1)))
    assert vine.contacts() == [] and vine.penetration() == -math.inf


def test_a_turned_and_moved_base_carries_the_arc():
    base = BasePose3D(1.0, -2.0, 0.5, heading=(0.0, 1.0, 1.0))
    vine = AnalyticVine3D(base=base, length=2.0, k=(0.7, -0.3))
    expected = base.position + base.rotation @ arc_points(2.0, (0.7, -0.3))
    np.testing.assert_allclose(vine.tip(), expected, rtol=0, atol=1e-12)
    tangent = base.rotation @ arc_frame(2.0, (0.7, -0.3))[:, 0]  # the arc's tangent at the tip
    np.testing.assert_allclose(vine.push_heading(), tangent, rtol=0, atol=1e-12)


def test_growth_onto_a_post_rests_on_it_and_follows_the_mujoco_vine_within_a_millimetre():
    ana = AnalyticVine3D((POST,), length=1.0, k=(0.01, 0.0))
    sim = VineSim3D((POST,), length=1.0, k=(0.01, 0.0))
    gaps, touched = [], []
    for ds, dk in STEPS:
        a, m = ana.step(ds, dk), sim.step(ds, dk)
        assert a.converged and not a.blocked and a.grown == pytest.approx(ds)
        assert (a.grown, a.blocked) == pytest.approx((m.grown, m.blocked))
        assert ana.penetration() <= 1e-6  # exact constraints: on the safe surface
        gaps.append(float(np.linalg.norm(ana.tip() - sim.tip())))
        touched.append(len(ana.contacts()))
    assert touched[:5] == [0] * 5 and all(n == 1 for n in touched[5:])
    rec = ana.contacts()[0]
    assert rec["obstacle"] == 0 and POST.surface_distance(np.array(rec["point"])) < 1e-9
    assert max(gaps) < 1e-3  # 0.83 mm at the last step (measured)
    free = arc_points(ana.length, ana.target_curvature)
    assert np.linalg.norm(ana.tip() - free) > 0.1  # deflected by the post


def test_growth_head_on_into_a_box_face_stalls_at_the_face():
    wall = Box(2.0, 0.0, 0.0, 0.2, 1.0, 1.0)
    vine = AnalyticVine3D((wall,), length=1.0)
    for _ in range(10):
        step = vine.step(0.1)
    assert step.blocked and step.grown < 0.1
    # the tip stops r_r before the face (x = 1.8), within the contact tolerance
    assert vine.tip()[0] == pytest.approx(1.8 - vine.vine.robot_radius, abs=1e-3)
    assert vine.penetration() <= 5e-4


def test_a_large_steer_past_a_small_sphere_does_not_tunnel_through_it():
    ball = Sphere(1.5, 0.35, 0.0, 0.05)
    vine = AnalyticVine3D((ball,), length=2.0)
    # in one step the free arc at k1 = 0.5 would lie beyond the ball (its tip swings ~1 m)
    assert ball.surface_distance(arc_points(1.5, (0.5, 0.0))) > 0.1
    step = vine.step(0.0, (0.5, 0.0))
    assert step.converged and vine.contacts()
    assert vine.penetration() <= 1e-6
    near = vine.points()[np.argmin(np.abs(vine.points()[:, 0] - 1.5))]
    assert near[1] < 0.35  # held on the near side of the ball


def test_a_restored_state_gives_the_same_steps():
    vine = AnalyticVine3D((POST,), length=1.0, k=(0.01, 0.0))
    for ds, dk in STEPS[:8]:
        vine.step(ds, dk)
    state = vine.get_state()
    assert isinstance(state, AnalyticState3D)
    first = [vine.step(0.1, (0.0, 0.05)) and vine.points() for _ in range(3)]
    vine.set_state(state)
    again = [vine.step(0.1, (0.0, 0.05)) and vine.points() for _ in range(3)]
    for x, y in zip(first, again, strict=True):
        np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: AnalyticVine3D(length=-1.0), "length must be"),
        (lambda: AnalyticVine3D(k=(50.0, 0.0)), "k must have"),
        (lambda: AnalyticVine3D(k=(1.0,)), "k must be a curvature vector"),
        (lambda: AnalyticVine3D(vine=VineConfig(tension_length=0.5)), "tension_length"),
        (lambda: AnalyticVine3D(base=(0, 0, 0)), "base must be a BasePose3D"),
        (lambda: AnalyticVine3D((Sphere(0.8, 0.0, 0.0, 0.1),)), "cuts"),
        (lambda: AnalyticVine3D().step(-0.1), "ds must be"),
        (lambda: AnalyticVine3D().step(0.0, (math.nan, 0.0)), "dk"),
        (lambda: AnalyticVine3D().step(0.0, (50.0, 0.0)), "k \\+ dk must have"),
        (lambda: AnalyticVine3D().step(10.0), "length \\+ ds"),
        (lambda: AnalyticVine3D().set_state("x"), "state must be"),
    ],
)
def test_bad_arguments_are_one_line_errors(make, message):
    with pytest.raises(ValueError, match=message) as err:
        make()
    assert "\n" not in str(err.value)
