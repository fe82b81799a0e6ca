"""Walls: straight capsule obstacles in both models, the growth rule and the env."""

import math

import gymnasium as gym
import numpy as np
import pytest

from vine_mujoco.config import PAPER_OBSTACLE, Obstacle, VineConfig, Wall, as_obstacles
from vine_mujoco.config.obstacles import check_obstacles
from vine_mujoco.config.scene import Scene, write_scene
from vine_mujoco.config.task import NavConfig
from vine_mujoco.core.geometry import axis_distance, segment_distance
from vine_mujoco.core.sliding import slide_path
from vine_mujoco.core.zones import (
    chord_crossings,
    chord_points,
    collision_points,
    first_touch,
    safe_zones,
    swept_depth,
)
from vine_mujoco.envs import VineNavEnv
from vine_mujoco.physics.sim import VineSim
from vine_mujoco.reference.vine import AnalyticVine
from vine_mujoco.validation.stress import run_stress

BACKENDS = ("mujoco", "analytic")
ZONE = np.array([[1.0, 0.0, 2.0, 0.0]])
"""A wall's centre line from (1, 0) to (2, 0); with reach 0.1 its safe zone."""
REACH = np.array([0.1])
WALL_GAP = [Wall(2.5, 0.07, 2.5, 2.0, 0.05), Wall(2.5, -0.07, 2.5, -2.0, 0.05)]
"""Two walls leaving a 4 cm gap; the vine is 10 cm wide."""


def _deepest(points, obstacles, rr=0.05):
    axes, reach = safe_zones(as_obstacles(obstacles), rr)
    return float(np.max(reach[None, :] - axis_distance(points[1:], axes)))


def test_first_touch_of_a_wall_along_its_side_and_round_end():
    # across the side: enters where it comes within 0.1 of the centre line
    assert first_touch(np.array([[1.5, 1.0], [1.5, -1.0]]), ZONE, REACH) == pytest.approx(0.9)
    # along it, offset by 5 cm: enters the round end at x = 1 - sqrt(0.1^2 - 0.05^2)
    path = np.array([[0.0, 0.05], [3.0, 0.05]])
    assert first_touch(path, ZONE, REACH) == pytest.approx(1.0 - math.sqrt(0.01 - 0.0025))
    # a start inside: 0 when heading in, never when heading out
    assert first_touch(np.array([[1.5, 0.05], [1.5, -1.0]]), ZONE, REACH) == 0.0
    assert first_touch(np.array([[1.5, 0.05], [1.5, 1.0]]), ZONE, REACH) == math.inf
    assert first_touch(np.array([[0.0, 0.5], [3.0, 0.5]]), ZONE, REACH) == math.inf


def test_segment_distance_is_zero_across_and_the_gap_beside():
    a = np.array([[1.5, 1.0], [0.0, 0.3], [2.5, 0.0]])
    b = np.array([[1.5, -1.0], [3.0, 0.3], [3.0, 0.4]])
    assert segment_distance(a, b, ZONE[0]) == pytest.approx([0.0, 0.3, 0.5])


def test_the_tip_slides_along_a_wall_and_round_its_end():
    # on the wall's +y side heading 30 degrees into it: straight along the side
    end = slide_path(np.array([1.5, 0.1]), -math.radians(30), ZONE, REACH, (0,), 0.05)[-1]
    assert end == pytest.approx([1.55, 0.1])
    end = slide_path(np.array([1.5, -0.1]), math.radians(150), ZONE, REACH, (0,), 0.05)[-1]
    assert end == pytest.approx([1.45, -0.1])
    # from the side's end a quarter turn round the round end
    end = slide_path(np.array([2.0, 0.1]), 0.0, ZONE, REACH, (0,), 0.5 * math.pi * 0.1)[-1]
    assert end == pytest.approx([2.1, 0.0], abs=1e-12)


def test_the_swept_check_sees_a_path_through_a_wall():
    through = swept_depth(np.array([[1.5, 0.3]]), np.array([[1.5, -0.3]]), ZONE, REACH, 0.05)
    along = swept_depth(np.array([[1.2, 0.1]]), np.array([[1.8, 0.1]]), ZONE, REACH, 0.05)
    assert through == pytest.approx(0.05) and along <= 1e-12
    # strict: a path longer than the zone is wide is no slide, its whole depth counts
    strict = swept_depth(
        np.array([[1.5, 0.3]]), np.array([[1.5, -0.3]]), ZONE, REACH, 0.05, strict=True
    )
    assert strict == pytest.approx(REACH[0])


@pytest.mark.parametrize("sim_cls", [VineSim, AnalyticVine])
def test_a_head_on_wall_stops_the_tip_where_it_touches(sim_cls):
    wall = Wall(2.5, -1.0, 2.5, 1.0, 0.05)
    sim = sim_cls(obstacles=[wall], length=1.0)
    for _ in range(25):
        step = sim.step(0.1, 0.0)
    assert step.blocked and step.converged
    assert sim.tip()[0] == pytest.approx(2.4, abs=1e-3) and sim.length == pytest.approx(2.4)
    assert sim.penetration() <= 1e-3


@pytest.mark.parametrize("backend", BACKENDS)
def test_the_vine_stalls_before_a_gap_between_walls_narrower_than_itself(backend):
    env = VineNavEnv(backend=backend, obstacles=WALL_GAP, goal=(9.0, 9.0), kappa0=0.0)
    env.reset(seed=0)
    for _ in range(30):
        info = env.step(3)[4]
        assert _deepest(env.backbone(), WALL_GAP) <= 1e-3 and info["settled"]
    assert info["blocked"] and info["tip"][0] < 2.5
    # the wedge between the two walls' round ends
    assert info["tip"][0] == pytest.approx(2.5 - math.sqrt(0.1**2 - 0.07**2), abs=2e-3)


def test_both_backends_slide_alike_along_an_oblique_wall():
    wall = [Wall(1.5, -1.0, 3.5, 1.0, 0.05)]  # met 45 degrees off its normal
    tips = []
    for backend in BACKENDS:
        env = VineNavEnv(backend=backend, obstacles=wall, goal=(9.0, 9.0), kappa0=0.0)
        env.reset(seed=0)
        prev = env.backbone()
        for _ in range(30):
            info = env.step(3)[4]
            pts = env.backbone()
            assert not info["blocked"] and info["settled"]
            assert _deepest(pts, wall) <= 1e-3
            n = min(len(prev), len(pts))
            axes, reach = safe_zones(as_obstacles(wall), 0.05)
            assert swept_depth(prev[1:n], pts[1:n], axes, reach, 0.05) <= 1e-3
            prev = pts
        assert info["contacts"] and env.length == pytest.approx(4.0)
        tips.append(info["tip"])
    assert tips[0][1] > 0.5  # deflected along the wall, to +y
    assert np.hypot(*(tips[0] - tips[1])) < 5e-3


def test_a_wall_contact_names_its_index_and_lies_on_its_surface():
    scene = [Obstacle(1.0, -2.0, 0.3), Wall(0.5, 1.0, 3.5, 1.0, 0.05)]
    sim = VineSim(obstacles=scene, length=3.0, kappa=0.0)
    sim.ramp_target_curvature(1.0)
    assert sim.model.geom("wall_1").id >= 0 and sim.model.geom("obstacle_0").id >= 0
    ref = AnalyticVine(obstacles=scene, length=3.0, kappa=0.0)
    for _ in range(20):
        ref.step(0.0, 0.05)
    for contacts in (sim.contacts(), ref.contacts):
        assert contacts and all(c["obstacle"] == 1 for c in contacts)
        assert all(c["point"][1] == pytest.approx(0.95, abs=1e-3) for c in contacts)
    assert np.hypot(*(sim.tip() - ref.tip())) < 2e-3


def test_walls_are_validated_where_they_enter():
    assert as_obstacles([(0.5, 1.0, 3.5, 1.0, 0.05)]) == (Wall(0.5, 1.0, 3.5, 1.0, 0.05),)
    assert as_obstacles([{"wall": [0.5, 1.0, 3.5, 1.0, 0.05]}])[0].length == pytest.approx(3.0)
    with pytest.raises(ValueError, match=r"obstacles\[0\].*half_thickness must be > 0"):
        as_obstacles([(0.5, 1.0, 3.5, 1.0, 0.0)])
    with pytest.raises(ValueError, match=r"obstacles\[1\] must be"):
        as_obstacles([(1.0, 2.0, 0.5), (1.0, 2.0, 3.0, 0.5)])
    with pytest.raises(ValueError, match="ends must differ"):
        Wall(1.0, 1.0, 1.0, 1.0, 0.05)
    with pytest.raises(ValueError, match=r"obstacles\[0\] covers the base.*half_thickness"):
        check_obstacles([Wall(-1.0, 0.05, 1.0, 0.05, 0.02)], 0.05)
    with pytest.raises(ValueError, match=r"obstacles\[0\] ends must lie within"):
        check_obstacles([Wall(1.0, 1.0, 11.0, 1.0, 0.05)], 0.05)
    with pytest.raises(ValueError, match=r"goal .* inside obstacles\[0\]'s safe zone"):
        NavConfig(goal=(2.0, 1.05), obstacles=[Wall(1.0, 1.0, 3.0, 1.0, 0.05)])
    with pytest.raises(ValueError, match="intersects it"):
        VineSim(obstacles=[Wall(0.5, -1.0, 0.5, 1.0, 0.05)], length=1.0)


def test_the_env_takes_a_scene_and_steps_it_as_the_same_obstacles(tmp_path):
    a = gym.make("vine_mujoco/VineNav-v2", scene="paper")
    b = gym.make("vine_mujoco/VineNav-v2", obstacles=[PAPER_OBSTACLE])
    oa, ob = a.reset(seed=3)[0], b.reset(seed=3)[0]
    for action in [3] * 10 + [1] * 25:
        assert np.array_equal(oa, ob)
        oa, ob = a.step(action)[0], b.step(action)[0]
    path = write_scene(tmp_path / "s.yaml", Scene((Wall(0.5, 1.0, 3.5, 1.0, 0.05),)))
    env = gym.make("vine_mujoco/VineNav-v2", scene=str(path), kappa0=0.0)
    obs = env.reset(seed=0)[0]
    assert obs[6:8] == pytest.approx([1.0, 1.0])  # the centre line's point nearest the tip
    with pytest.raises(ValueError, match="scene, obstacles or random_scene"):
        VineNavEnv(scene="paper", obstacles=[(1.0, 2.0, 0.5)])


def test_stress_among_circles_and_walls_keeps_the_invariants():
    report = run_stress(episodes=3, obstacles=1, walls=2, seed=4, progress=False)
    assert report["walls"] == 2
    for backend in BACKENDS:
        rec = report[backend]
        assert rec["steps"] > 100
        assert rec["worst_penetration_m"] <= 1e-3
        assert rec["unconverged_settles"] == 0 and rec["nonfinite_steps"] == 0
        assert rec["pass_throughs"] == 0 and rec["mujoco_warnings"] == 0


def test_a_chord_across_a_wall_end_counts_as_a_crossing_and_one_beside_it_not():
    # a thin wall ending 1 cm below the x axis: a chord along the axis passes 1 cm from
    # its end, inside its 2 cm half-thickness, with both its ends 0.15 m from the wall
    wall = np.array([[0.625, -1.0, 0.625, -0.01]])
    across = np.array([[0.0, 0.0], [0.475, 0.0], [0.775, 0.0]])
    assert chord_crossings(across, wall, np.array([0.02])) == 1
    assert chord_crossings(across + [0.0, 0.05], wall, np.array([0.02])) == 0
    # a circle's disc: the chord through it, not the one beside it
    circle = np.array([[0.3, 0.1, 0.3, 0.1]])
    assert chord_crossings(across, circle, np.array([0.11])) == 1
    assert chord_crossings(across, circle, np.array([0.09])) == 0


def test_segments_at_most_two_radii_long_keep_every_chord_out_of_the_bodies():
    # Ends at least r_o + r_r from a centre line bring a chord of length e no nearer than
    # sqrt((r_o + r_r)^2 - e^2 / 4), which is >= r_o when e <= 2 sqrt(r_r (r_r + 2 r_o)):
    # the default vine's 8 cm segments (r_r = 5 cm) can never cross a body.
    rr, e = VineConfig().robot_radius, VineConfig().segment_length
    for r_o in (1e-4, 0.03, 0.5):
        worst = math.sqrt((r_o + rr) ** 2 - 0.25 * e * e)  # both ends on the safe circle
        assert worst >= r_o
        ends = np.array([[-0.5 * e, worst], [0.5 * e, worst]])
        assert chord_crossings(ends, np.array([[0.0, 0.0, 0.0, 0.0]]), np.array([r_o])) == 0
    # a chord longer than 2 sqrt(r_r (r_r + 2 r_o)) can: a 0.3 m segment, r_r = 2 cm
    ends = np.array([[-0.15, 0.0], [0.15, 0.0]])
    assert math.hypot(0.15, 0.01) > 0.02 + 0.01  # both ends clear of the safe zone
    assert chord_crossings(ends, np.array([[0.0, -1.0, 0.0, -0.005]]), np.array([0.01])) == 1


def test_chord_points_space_a_long_segment_so_no_chord_enters_a_body():
    # none at the default (8 cm segments, r_r 5 cm: at most 1.8 r_r), none up to 9 cm
    assert chord_points(0.08, 0.05) == 0 and chord_points(0.09, 0.05) == 0
    assert chord_points(0.0901, 0.05) == 1 and chord_points(0.3, 0.05) == 3
    # points e' = 2 (r_r - delta) apart, at R = r_o + r_r - delta (delta = 0.1 r_r) from a
    # centre line, hold the chord between them r_o or more from it, whatever r_o
    rr = 0.05
    spacing = 0.3 / (chord_points(0.3, rr) + 1)
    assert spacing <= 2.0 * (rr - 0.1 * rr)
    for r_o in (1e-4, 0.01, 0.5):
        lowest = math.sqrt((r_o + 0.9 * rr) ** 2 - 0.25 * spacing**2)
        assert lowest >= r_o
    pts = collision_points(np.array([[0.0, 0.0], [0.3, 0.0], [0.3, 0.2]]), 3)
    assert pts[:2].tolist() == [[0.3, 0.0], [0.3, 0.2]]  # the ends, then the chords' points
    np.testing.assert_allclose(pts[2:5, 0], [0.075, 0.15, 0.225])
    np.testing.assert_allclose(pts[5:, 1], [0.05, 0.1, 0.15])


@pytest.mark.parametrize("cls", [VineSim, AnalyticVine], ids=BACKENDS)
def test_a_chord_that_would_cross_a_wall_end_is_kept_out(cls):
    # A straight vine of 0.3 m segments (r_r 5 cm) beside a thin wall's end (h 1 cm), the
    # end between two segment ends, 8 cm off the body; steered toward it. On the segment
    # ends alone (Eq. 4) the chord sweeps across the wall end (and through the wall, its
    # ends clear on either side: 18 of 30 steps crossed on both backends); the chord
    # points hold it against the wall end instead.
    wall = Wall(0.45, 0.08, 0.45, 1.0, 0.01)
    vine = cls(vine=VineConfig(segment_length=0.3), obstacles=[wall], length=1.2)
    assert vine.chord_points == 3
    axes, radius = np.array([wall.axis]), np.array([wall.radius])
    for _ in range(15):
        step = vine.step(ds=0.0, dkappa=0.1)
        assert step.converged
        assert chord_crossings(vine.points(), axes, radius) == 0
    p = vine.points()
    least = segment_distance(p[:-1], p[1:], axes[0])
    # resting on the wall end: the chord within the points' sagitta of the safe distance
    assert 0.055 < least.min() < 0.0601 and least.argmin() == 1
    assert vine.penetration() <= 5e-4
    assert p[-1, 1] > 0.4  # bent round the wall end, well up its side
