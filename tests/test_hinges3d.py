"""The spatial chain's hinges, and the growth rule's 3D pieces: pure geometry."""

import math

import numpy as np
import pytest

from vine_mujoco.config.obstacles3d import Box, Cylinder, Sphere
from vine_mujoco.core.geometry3d import (
    pack_obstacles,
    path_clearances,
    signed_distances,
    surface_distances,
)
from vine_mujoco.core.growth3d import first_touch, slide_direction, stalls, touching
from vine_mujoco.physics.hinges3d import (
    curvature_vectors,
    free_chords,
    hinge_rotation,
    k1_first,
    rest_angles3d,
)
from vine_mujoco.reference.kinematics3d import arc_points

MIXED = (
    Sphere(0.5, 0.2, 0.1, 0.3),
    Cylinder(0, 0, -1, 0.3, 0.2, 1, 0.2),
    Box(0, 0.5, 0, 0.2, 0.3, 0.4, 0.7),
)
"""A sphere, a slanted cylinder and a turned box."""


def _chain(angles: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Segment ends of the two-hinge chain with these hinge angles (base at the origin, +x)."""
    rot, p, out = np.eye(3), np.zeros(3), [np.zeros(3)]
    for i, (a, b) in enumerate(angles):
        rot = rot @ hinge_rotation(a, b, k1_first(i))
        p = p + edges[i] * rot[:, 0]
        out.append(p.copy())
    return np.array(out)


@pytest.mark.parametrize("phi", [0.0, math.pi / 4, math.pi / 2, math.pi, -math.pi / 3])
def test_rest_angles_lay_every_chord_along_the_free_arcs_chord(phi):
    k = 1.3 * np.array([math.cos(phi), math.sin(phi)])
    edges = np.array([0.08] * 30 + [0.05])  # a grown vine: whole segments, a shorter tip
    ends = _chain(rest_angles3d(k, edges), edges)
    s = np.concatenate([[0.0], np.cumsum(edges)])
    arc = arc_points(s, k)
    along = (arc[1:] - arc[:-1]) / np.linalg.norm(arc[1:] - arc[:-1], axis=1)[:, None]
    chords = (ends[1:] - ends[:-1]) / edges[:, None]
    assert np.abs(chords - along).max() < 1e-12
    # ... so the chain is the planar chain (phi = 0) turned by phi about the heading
    planar = _chain(rest_angles3d((1.3, 0.0), edges), edges)
    c, sn = math.cos(phi), math.sin(phi)
    turn = np.array([[1.0, 0.0, 0.0], [0.0, c, -sn], [0.0, sn, c]])
    assert np.abs(ends - planar @ turn.T).max() < 1e-12


def test_with_k2_zero_the_rest_angles_are_the_planar_kappa_w():
    edges = np.full(20, 0.08)
    rest = rest_angles3d((0.9, 0.0), edges)
    w = np.full(20, 0.08)
    w[0] = 0.04
    assert np.abs(rest[:, 0] - 0.9 * w).max() < 1e-14
    assert np.all(rest[:, 1] == 0.0)


def test_rest_angles_are_the_target_per_axis_to_first_order():
    # the hinges' twist turns the target by O(k1 k2 delta s): small, not zero
    rest = rest_angles3d((0.8, 0.6), np.full(40, 0.08))
    w = 0.08
    assert np.abs(rest[1:] / w - [0.8, 0.6]).max() < 0.02
    assert np.abs(rest[1:] / w - [0.8, 0.6]).max() > 1e-6


def test_free_chords_are_unit_and_straight_at_zero_curvature():
    chords = free_chords((0.0, 0.0), np.full(5, 0.1))
    assert np.array_equal(chords, np.tile([1.0, 0.0, 0.0], (5, 1)))
    assert np.allclose(np.linalg.norm(free_chords((2.0, -1.0), np.full(9, 0.1)), axis=1), 1.0)


@pytest.mark.parametrize("k", [(1.3, 0.0), (0.4, -1.1), (0.0, 0.0), (-0.7, 0.7)])
def test_curvature_vectors_read_the_target_off_the_free_arc(k):
    edges = np.array([0.08] * 25 + [0.03])
    ends = _chain(rest_angles3d(k, edges), edges)
    w = np.concatenate([[edges[0] / 2], 0.5 * (edges[:-1] + edges[1:])])
    got = curvature_vectors(ends, np.eye(3), w)
    assert np.abs(got - np.array(k)).max() < 1e-9


def test_curvature_vectors_turn_with_the_base_frame():
    edges = np.full(10, 0.1)
    ends = _chain(rest_angles3d((0.5, 0.5), edges), edges)
    c, s = math.cos(0.7), math.sin(0.7)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    w = np.full(10, 0.1)
    w[0] = 0.05
    assert np.allclose(curvature_vectors(ends @ rot.T, rot, w), [0.5, 0.5], atol=1e-9)


def test_the_slide_direction_drops_the_inward_normal_component():
    h = np.array([1.0, 0.0, 0.0])
    n = np.array([[-math.cos(0.3), math.sin(0.3), 0.0]])  # a surface met 0.3 rad off the normal
    d = slide_direction(h, n)
    assert d @ n[0] == pytest.approx(0.0, abs=1e-12)
    assert np.linalg.norm(d) == pytest.approx(math.sin(0.3))
    assert np.array_equal(slide_direction(h, -n), h)  # a surface behind the tip: no change


def test_a_wedge_of_two_surfaces_leaves_only_the_edge_direction():
    h = np.array([1.0, 0.0, 0.0])
    n = np.array([[-1.0, 1.0, 0.0], [-1.0, -1.0, 0.0]]) / math.sqrt(2.0)
    assert np.linalg.norm(slide_direction(h, n)) < 1e-12
    # tilted out of the wedge's plane, the tip slides along its edge (+z)
    d = slide_direction(np.array([1.0, 0.0, 0.5]) / math.sqrt(1.25), n)
    assert np.allclose(d / np.linalg.norm(d), [0.0, 0.0, 1.0])


def test_the_tip_stalls_within_the_friction_cone_only():
    h = np.array([1.0, 0.0, 0.0])
    steep = np.array([[-math.cos(0.2), 0.0, math.sin(0.2)]])  # tan 0.2 < 0.3: stalls
    slanted = np.array([[-math.cos(0.4), 0.0, math.sin(0.4)]])  # tan 0.4 > 0.3: slides
    assert stalls(h, steep, 0.3)
    assert not stalls(h, slanted, 0.3)


def test_first_touch_finds_where_a_path_meets_a_safe_zone():
    path = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]])
    sphere = (Sphere(1.5, 0.0, 0.0, 0.3),)
    assert first_touch(path, sphere, 0.05) == pytest.approx(1.15, abs=1e-12)
    box = (Box(1.5, 0.0, 0.0, 0.2, 1.0, 1.0),)
    assert first_touch(path, box, 0.05) == pytest.approx(1.25, abs=1e-12)
    assert math.isinf(first_touch(path, (Sphere(1.0, 2.0, 0.0, 0.3),), 0.05))


def test_touching_reports_the_zones_and_outward_normals():
    obs = (Sphere(1.0, 0.0, 0.0, 0.3), Cylinder(0.0, 1.0, -1.0, 0.0, 1.0, 1.0, 0.2))
    idx, normals = touching(np.array([0.65, 0.0, 0.0]), obs, 0.05, 1e-3)
    assert idx.tolist() == [0]
    assert np.allclose(normals, [[-1.0, 0.0, 0.0]])


def test_path_clearances_are_the_closest_approach_of_each_path():
    rng = np.random.default_rng(3)
    obs = MIXED
    a, b = rng.normal(size=(20, 3)), rng.normal(size=(20, 3))
    got = path_clearances(a, b, obs)
    t = np.linspace(0.0, 1.0, 4001)
    for i in range(20):
        pts = a[i] + t[:, None] * (b[i] - a[i])
        sampled = surface_distances(pts, obs)[0].min(axis=1)
        assert np.all(got[:, i] <= sampled + 1e-12)
        assert np.allclose(got[:, i], sampled, atol=2e-6)


def test_compiled_signed_distances_are_the_surface_distances():
    rng = np.random.default_rng(7)
    obs = MIXED
    pts = rng.normal(size=(50, 3))
    got = signed_distances(pts, pack_obstacles(obs))
    assert np.allclose(got, surface_distances(pts, obs)[0], rtol=0, atol=1e-14)
