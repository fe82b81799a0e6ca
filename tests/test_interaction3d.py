"""The spatial interaction model (Eq. 3-4): gradients, the planar reduction, 3D contacts."""

import math

import numpy as np
import pytest

from vine_mujoco.config import Obstacle, ShapeQuery, VineConfig
from vine_mujoco.config.obstacles3d import BasePose3D, Box, Cylinder, Sphere
from vine_mujoco.config.shape3d import ShapeQuery3D
from vine_mujoco.reference.interaction import quasi_static_shape
from vine_mujoco.reference.interaction3d import InteractionModel3D, quasi_static_shape3d
from vine_mujoco.reference.kinematics3d import curvature_vector, tip3d
from vine_mujoco.reference.problem3d import InteractionProblem3D
from vine_mujoco.validation.fidelity import contact_cases, wall_cases

MIXED = (
    Sphere(1.0, 1.2, 0.6, 0.4),
    Cylinder(0.6, 2.0, -1.5, 1.6, 1.6, 1.5, 0.3),
    Box(2.0, -0.5, 0.4, 0.5, 0.3, 0.2, 0.6),
)


def _shape(*args, **kwargs):
    """The 3D quasi-static protocol on ``ShapeQuery3D(*args, **kwargs)``."""
    return quasi_static_shape3d(ShapeQuery3D(*args, **kwargs))


def _fd_jacobian(fun, x: np.ndarray, h: float = 1e-6) -> np.ndarray:
    cols = []
    for v in range(x.size):
        e = np.zeros_like(x)
        e[v] = h
        cols.append((fun(x + e) - fun(x - e)) / (2 * h))
    return np.stack(cols, axis=-1)


@pytest.mark.parametrize("layout, length", [("equal", 3.0), ("laid", 2.9)])
def test_the_energy_gradient_matches_finite_differences(layout, length):
    vine = VineConfig(segment_length=0.25)
    n = math.ceil(length / vine.segment_length)
    problem = InteractionProblem3D(length, n, (), vine, layout=layout)
    x = np.random.default_rng(2).normal(size=2 * n)
    kt = curvature_vector(0.8, 0.4)
    num = _fd_jacobian(lambda y: np.array(problem.energy(y, kt)), x)
    np.testing.assert_allclose(problem.energy_gradient(x, kt), num, atol=1e-7)
    # the paper's weights with equal arcs: g1 = gamma1 delta, g2 = gamma2 / delta
    if layout == "equal":
        g1, g2 = vine.paper_weights(length / n)
        np.testing.assert_allclose(problem.g1, g1)
        np.testing.assert_allclose(problem.g2, g2)


@pytest.mark.parametrize("segment_length", [0.08, 0.2])  # 0.2 m: points inside each chord too
def test_the_constraint_jacobian_matches_finite_differences(segment_length):
    vine = VineConfig(segment_length=segment_length)
    base = BasePose3D(0.0, 0.0, 0.1, heading=(1.0, 0.2, 0.1))
    n = math.ceil(3.0 / segment_length)
    problem = InteractionProblem3D(3.0, n, MIXED, vine, base=base)
    assert problem.chord_points == (0 if segment_length < 0.09 else 2)
    x = np.tile(curvature_vector(0.9, 0.5), n) + np.random.default_rng(5).normal(0, 0.1, 2 * n)
    vals, jac = problem.constraints_and_jacobian(x)
    np.testing.assert_allclose(vals, problem.constraint_values(x), atol=1e-15)
    num = _fd_jacobian(problem.constraint_values, x)
    np.testing.assert_allclose(jac, num, atol=1e-6)
    assert jac.shape == (len(MIXED) * (n + n * problem.chord_points), 2 * n)


def test_the_chords_constraint_jacobian_matches_finite_differences():
    n = 30
    problem = InteractionProblem3D(3.0, n, MIXED, contact="chords")
    x = np.tile(curvature_vector(0.9, 0.5), n) + np.random.default_rng(6).normal(0, 0.1, 2 * n)
    vals, jac = problem.constraints_and_jacobian(x)
    np.testing.assert_allclose(vals, problem.constraint_values(x), atol=1e-15)
    np.testing.assert_allclose(jac, _fd_jacobian(problem.constraint_values, x), atol=1e-6)
    ends = InteractionProblem3D(3.0, n, MIXED).constraint_values(x)
    assert np.all(vals.reshape(3, n) <= ends.reshape(3, -1)[:, :n] + 1e-12)  # nearer than its end


@pytest.mark.parametrize("name", ["paper heavy (-y)", "slanted wall heavy (+y)"])
def test_phi_zero_with_chords_gives_the_planar_chords_shape(name):
    case = next(c for c in contact_cases() + wall_cases() if c.name == name)
    planar, _ = quasi_static_shape(ShapeQuery(case.length, case.kappa, case.obstacles))
    obstacles = tuple(_to_3d(o, as_box=False) for o in case.obstacles)
    query = ShapeQuery3D(case.length, case.kappa, 0.0, obstacles)
    spatial, _ = quasi_static_shape3d(query, contact="chords")
    assert planar.contacts and np.max(np.abs(spatial.points[:, 2])) < 1e-12
    assert np.max(np.linalg.norm(spatial.points[:, :2] - planar.points, axis=1)) < 1e-4


def test_a_free_vine_is_the_closed_form_arc_without_iterating():
    res, path = _shape(3.0, 1.1, 0.9, ramp_steps=3)
    assert res.iterations == 0 and len(path) == 3
    np.testing.assert_allclose(res.tip, tip3d(3.0, 1.1, 0.9), atol=1e-14)
    np.testing.assert_allclose(res.kvecs, np.tile(curvature_vector(1.1, 0.9), (38, 1)))


def _to_3d(ob, as_box: bool):
    """A planar obstacle standing across the plane: a vertical post, a box or an in-plane rod."""
    if isinstance(ob, Obstacle):
        return Cylinder(ob.x, ob.y, -2.0, ob.x, ob.y, 2.0, ob.radius)
    if not as_box:  # the wall's stadium is the section of this capsule by z = 0
        return Cylinder(ob.x1, ob.y1, 0.0, ob.x2, ob.y2, 0.0, ob.half_thickness)
    yaw = math.atan2(ob.y2 - ob.y1, ob.x2 - ob.x1)
    mid = ((ob.x1 + ob.x2) / 2, (ob.y1 + ob.y2) / 2, 0.0)
    return Box(*mid, ob.length / 2, ob.half_thickness, 2.0, yaw)


REDUCTION = [
    ("paper medium (+y)", False),
    ("two medium (-y)", False),
    ("both heavy (+y)", False),
    ("wall heavy (+y)", True),  # resting on the wall's flat side: a box is the same
    ("wall end (-y)", False),  # resting on its round end: the in-plane capsule
]


@pytest.mark.parametrize("name, as_box", REDUCTION)
def test_phi_zero_among_obstacles_across_the_plane_gives_the_planar_shape(name, as_box):
    case = next(c for c in contact_cases() + wall_cases() if c.name == name)
    planar, _ = quasi_static_shape(
        ShapeQuery(case.length, case.kappa, case.obstacles), contact="ends"
    )
    obstacles = tuple(_to_3d(o, as_box) for o in case.obstacles)
    spatial, _ = _shape(case.length, case.kappa, 0.0, obstacles)  # 20 steps too
    assert planar.contacts and spatial.success
    assert np.max(np.abs(spatial.points[:, 2])) < 1e-12
    assert np.max(np.linalg.norm(spatial.points[:, :2] - planar.points, axis=1)) < 1e-4
    assert len(spatial.contacts) == len(planar.contacts)


def _check_equilibrium(length, kappa, phi, obstacles, touched):
    res, _ = _shape(length, kappa, phi, obstacles, ramp_steps=10)
    model = InteractionModel3D(length, res.kvecs.shape[0], obstacles)
    assert res.success
    assert model.constraint_values(res.kvecs).min() > -1e-7  # Eq. 4 holds, to 0.1 um
    assert model.kkt_residual(res.kvecs, res.k_target) < 1e-5  # a stationary point
    assert {c["obstacle"] for c in res.contacts} == touched
    free = np.linalg.norm(res.tip - tip3d(length, kappa, phi))
    assert free > 0.05  # the obstacles moved the tip
    for c in res.contacts:  # the contact point lies on the touched obstacle's surface
        assert abs(obstacles[c["obstacle"]].surface_distance(c["point"])) < 1e-9
        assert abs(c["distance_m"]) < 1e-6
    return res


def test_a_sphere_beside_the_bending_plane_holds_the_vine_and_its_mirror_image_mirrors_it():
    a = math.pi / 3
    side = np.array([0.0, -math.sin(a), math.cos(a)])  # normal to the bending plane
    on_arc = tip3d(2.0, 1.2, a)  # the free arc passes through the sphere's centre, nearly
    near = _check_equilibrium(3.0, 1.2, a, (Sphere(*(on_arc + 0.1 * side), 0.4),), {0})
    far, _ = _shape(3.0, 1.2, a, (Sphere(*(on_arc - 0.1 * side), 0.4),), ramp_steps=10)
    mirror = np.eye(3) - 2.0 * np.outer(side, side)
    np.testing.assert_allclose(far.points, near.points @ mirror.T, atol=1e-6)
    assert abs(near.tip @ side) > 0.1  # pushed out of its bending plane


def test_the_answer_turns_with_the_scene_about_the_base_heading():
    a = 1.0
    turn = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    flat = _check_equilibrium(3.0, 1.2, 0.0, (Cylinder(1.0, 2.0, -2.0, 1.0, 2.0, 2.0, 0.5),), {0})
    ends = (turn @ [1.0, 2.0, -2.0], turn @ [1.0, 2.0, 2.0])
    tilted = _check_equilibrium(3.0, 1.2, a, (Cylinder(*ends[0], *ends[1], 0.5),), {0})
    np.testing.assert_allclose(tilted.points, flat.points @ turn.T, atol=1e-6)
    # body-frame components: the base frame turned by a, so the curvature vectors turn by a
    np.testing.assert_allclose(tilted.kvecs, flat.kvecs @ turn[1:, 1:].T, atol=1e-5)


def test_a_slanted_post_holds_the_vine_out_of_its_plane():
    res = _check_equilibrium(3.0, 1.2, 0.3, (Cylinder(0.6, 2.0, -1.5, 1.6, 1.6, 1.5, 0.3),), {0})
    phis = np.arctan2(res.kvecs[:, 1], res.kvecs[:, 0])
    assert np.ptp(phis) > 0.05  # the bending plane turns along the body: a spatial shape


def test_a_turned_box_holds_the_vine_at_its_safe_distance():
    box = Box(1.2, 1.0, 1.4, 0.8, 0.5, 0.2, 0.4)
    res = _check_equilibrium(3.0, 1.2, 1.0, (box,), {0})
    gaps = [box.surface_distance(p) for p in res.points]
    assert min(gaps) == pytest.approx(0.05, abs=1e-7)  # r_r from the surface, r_o = 0


def test_a_post_and_a_sphere_hold_the_vine_at_once():
    obstacles = (Cylinder(1.8, 0.9, -2.0, 1.8, 0.9, 2.0, 0.3), Sphere(1.4, 1.6, 1.6, 0.4))
    _check_equilibrium(4.0, 1.0, 0.6, obstacles, {0, 1})


def test_bad_arguments_get_one_line_errors():
    model = InteractionModel3D(2.0, 10, (Sphere(1.0, 1.0, 0.0, 0.3),))
    with pytest.raises(ValueError, match=r"k_target must be \(k1, k2\)"):
        model.solve([1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"k_target\[1\] must be a finite number"):
        model.solve([1.0, float("nan")])
    with pytest.raises(ValueError, match=r"x0 must hold 20 numbers, got 10"):
        model.solve([1.0, 0.0], x0=np.zeros(10))
    with pytest.raises(ValueError, match=r"n_segments must be an integer >= 1"):
        InteractionProblem3D(2.0, 0)
    with pytest.raises(ValueError, match=r"layout must be one of \('equal', 'laid'\)"):
        InteractionProblem3D(2.0, 10, layout="even")
    with pytest.raises(ValueError, match=r"n_segments must be 25 for the laid layout"):
        InteractionProblem3D(2.0, 10, layout="laid")
    with pytest.raises(ValueError, match=r"tension_length must be None on the analytic backend"):
        InteractionProblem3D(2.0, 10, vine=VineConfig(tension_length=1.0))
    with pytest.raises(ValueError, match=r"obstacles\[0\]: a circle is a planar entry"):
        InteractionProblem3D(2.0, 10, (Obstacle(1.0, 1.0, 0.3),))
    with pytest.raises(ValueError, match=r"obstacles\[1\]: the straight starting vine .* box"):
        _shape(3.0, 1.0, 0.0, (Sphere(1, 1, 1, 0.2), Box(2.0, 0.0, 0.0, 0.2, 1, 1)))
    with pytest.raises(ValueError, match=r"ramp_steps must be an integer >= 1"):
        _shape(3.0, 1.0, 0.0, ramp_steps=0)
    with pytest.raises(ValueError, match=r"query must be a ShapeQuery3D"):
        quasi_static_shape3d(ShapeQuery(3.0, 1.0))


def test_shape_queries_check_their_fields():
    query = ShapeQuery3D(3.0, 1.0, 0.5)
    assert query.n_segments == 38 and query.base == BasePose3D()
    with pytest.raises(ValueError, match=r"phi must be a finite number"):
        ShapeQuery3D(3.0, 1.0, float("nan"))
    with pytest.raises(ValueError, match=r"segments must be an integer in \[1, 120\]"):
        ShapeQuery3D(3.0, 1.0, segments=0)
    with pytest.raises(ValueError, match=r"length must be <= 120 segments of 0.08 m"):
        ShapeQuery3D(12.0, 1.0)
    with pytest.raises(ValueError, match=r"kappa must be in \[-3.142, 3.142\] 1/m for 3 segments"):
        ShapeQuery3D(3.0, 4.0, segments=3)
    with pytest.raises(ValueError, match=r"obstacles\[0\] covers the base"):
        ShapeQuery3D(3.0, 1.0, obstacles=(Sphere(0.0, 0.0, 0.3, 0.3),))
    with pytest.raises(ValueError, match=r"base must be a BasePose3D"):
        ShapeQuery3D(3.0, 1.0, base=(0.0, 0.0, 0.0))


def test_a_base_pose_moves_and_turns_the_answer_with_the_scene():
    base = BasePose3D(0.5, -1.0, 0.8, heading=(0.6, 0.3, 0.5))
    rot, pos = base.rotation, base.position
    ends = ((1.0, 2.0, -2.0), (1.0, 2.0, 2.0))  # a post in the vine's own frame
    local = _check_equilibrium(3.0, 1.2, 0.4, (Cylinder(*ends[0], *ends[1], 0.5),), {0})
    world_ends = [pos + rot @ np.array(e) for e in ends]
    post = Cylinder(*world_ends[0], *world_ends[1], 0.5)
    placed, _ = _shape(3.0, 1.2, 0.4, (post,), ramp_steps=10, base=base)
    np.testing.assert_allclose(placed.points, pos + local.points @ rot.T, atol=1e-6)
    np.testing.assert_allclose(placed.kvecs, local.kvecs, atol=1e-5)  # body-frame components
