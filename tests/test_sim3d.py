"""The spatial MuJoCo vine: free shape, the planar reduction, contact, growth, the model."""

import math
from dataclasses import replace

import mujoco
import numpy as np
import pytest

from vine_mujoco.config import Obstacle, SimConfig, VineConfig, Wall
from vine_mujoco.config.obstacles3d import BasePose3D, Box, Cylinder, Sphere
from vine_mujoco.config.shape3d import ShapeQuery3D
from vine_mujoco.physics.mjcf3d import HINGE_AXES, build_spec3d
from vine_mujoco.physics.sim import VineSim
from vine_mujoco.physics.sim3d import VineSim3D
from vine_mujoco.reference.interaction3d import quasi_static_shape3d
from vine_mujoco.reference.kinematics3d import curvature_vector, tip3d
from vine_mujoco.validation.fidelity import contact_cases


def _equal_vine(length: float, n: int | None = None) -> VineConfig:
    """The default vine cut into ``n`` equal segments (default: of about 8 cm) of ``length``."""
    n = n if n is not None else math.ceil(length / 0.08 - 1e-9)
    return replace(VineConfig(), segment_length=length / n, max_length=length)


def _shape(length, kappa, phi, obstacles=(), n=None, base=None):
    """The quasi-static protocol (20 ramp steps) on the MuJoCo 3D vine."""
    sim = VineSim3D(obstacles, vine=_equal_vine(length, n), base=base, length=length)
    infos = sim.ramp_target_curvature(curvature_vector(kappa, phi), 20)
    assert all(i.converged for i in infos)
    return sim


@pytest.mark.parametrize("phi", [0.0, math.pi / 4, math.pi / 2, math.pi, -math.pi / 3])
def test_the_free_tip_is_within_a_millimetre_of_eq_1_2(phi):
    sim = _shape(3.0, 1.3, phi)  # the planar sweep's worst 3 m case
    assert np.linalg.norm(sim.tip() - tip3d(3.0, 1.3, phi)) < 1e-3
    # and it is the planar MuJoCo vine's shape turned by phi about the heading
    planar = VineSim(_equal_vine(3.0), length=3.0)
    planar.ramp_target_curvature(1.3, 20)
    c, s = math.cos(phi), math.sin(phi)
    x, y = planar.points().T
    turned = np.column_stack([x, c * y, s * y])
    assert np.abs(sim.points() - turned).max() < 1e-7  # the Newton steps round apart
    assert np.allclose(sim.curvatures(), curvature_vector(1.3, phi), atol=1e-9)


def test_the_free_tip_error_falls_with_the_segment_count():
    errors = [
        np.linalg.norm(_shape(3.0, 1.3, 0.7, n=n).tip() - tip3d(3.0, 1.3, 0.7))
        for n in (10, 20, 40, 80)
    ]
    ratios = [errors[i] / errors[i + 1] for i in range(3)]
    assert all(3.5 < r < 4.5 for r in ratios), ratios  # second order
    assert errors[0] == pytest.approx(9.1e-3, rel=0.05)  # the planar figure at 10 segments


@pytest.mark.parametrize("name", ["paper light (+y)", "both medium (-y)"])
def test_phi_zero_among_vertical_posts_is_the_planar_vine(name):
    case = next(c for c in contact_cases() if c.name == name)
    vine = _equal_vine(case.length)
    planar = VineSim(vine, case.obstacles, length=case.length)
    planar.ramp_target_curvature(case.kappa, 20)
    posts = tuple(Cylinder(o.x, o.y, -2.0, o.x, o.y, 2.0, o.radius) for o in case.obstacles)
    sim = _shape(case.length, case.kappa, 0.0, posts)
    pts = sim.points()
    assert np.abs(pts[:, 2]).max() < 1e-12
    assert np.abs(pts[:, :2] - planar.points()).max() < 1e-4
    assert sorted(c["segment"] for c in sim.contacts()) == sorted(
        c["segment"] for c in planar.contacts()
    )


def test_the_vine_on_a_slanted_post_matches_the_optimiser():
    post = (Cylinder(0.6, 2.0, -1.5, 1.6, 1.6, 1.5, 0.3),)
    ref, _ = quasi_static_shape3d(ShapeQuery3D(3.0, 1.2, 0.3, post))
    sim = _shape(3.0, 1.2, 0.3, post)
    gap = np.linalg.norm(sim.points() - ref.points, axis=1)
    assert gap.max() < 2e-3
    assert np.median(gap) < 1e-3
    assert {c["segment"] for c in sim.contacts()} == {c["segment"] for c in ref.contacts}
    assert np.linalg.norm(sim.tip() - tip3d(3.0, 1.2, 0.3)) > 0.5  # a real deflection


def test_contact_records_carry_the_planar_keys_and_a_3d_point_on_the_surface():
    sphere = Sphere(*(tip3d(2.0, 1.2, math.pi / 3) + [0.0, -0.1 * math.sqrt(0.75), 0.05]), 0.4)
    sim = _shape(3.0, 1.2, math.pi / 3, (sphere,))
    records = sim.contacts()
    assert records
    for rec in records:
        assert set(rec) == {
            "segment",
            "obstacle",
            "with_segment",
            "distance_m",
            "point",
            "normal_force_N",
        }
        assert rec["obstacle"] == 0 and rec["with_segment"] is None
        assert len(rec["point"]) == 3 and rec["normal_force_N"] > 0.0
        assert -SimConfig().max_penetration <= rec["distance_m"] <= 0.0
        end = sim.points()[rec["segment"] + 1]  # segment i touches with its end
        assert np.linalg.norm(end - rec["point"]) == pytest.approx(0.05, abs=5e-4)


@pytest.mark.parametrize(
    "obstacle",
    [Box(1.5, 0.0, 0.0, 0.2, 0.5, 0.5), Sphere(1.5, 0.0, 0.0, 0.3)],
    ids=["box", "sphere"],
)
def test_growth_head_on_into_an_obstacle_stalls_at_its_safe_distance(obstacle):
    sim = VineSim3D((obstacle,), vine=VineConfig(max_length=2.0), length=0.5)
    steps = [sim.step(0.1) for _ in range(12)]
    assert steps[0].grown == pytest.approx(0.1) and not steps[0].blocked
    assert all(s.blocked and s.grown < 1e-9 for s in steps[-3:])
    assert obstacle.surface_distance(sim.tip()) == pytest.approx(0.05, abs=1e-6)
    assert sim.penetration() <= 1e-9


def test_growth_slides_along_a_turned_box_without_entering_it():
    box = Box(1.5, 0.0, 0.0, 0.1, 1.0, 1.0, 0.5)  # a face met 0.5 rad off its normal
    sim = VineSim3D((box,), vine=VineConfig(max_length=3.0), length=0.5)
    depth = -math.inf
    for _ in range(30):
        step = sim.step(0.05)
        assert not step.blocked and step.converged
        depth = max(depth, sim.penetration())
    assert sim.length == pytest.approx(2.0)
    assert depth <= VineConfig().length_scale * 5e-4  # the growth rule's accept depth
    assert sim.tip()[1] < -0.5  # slid along the face, toward -y
    assert abs(sim.tip()[2]) < 1e-9  # a symmetric face keeps the vine in its plane


def test_steering_up_into_a_slab_bends_the_vine_along_it():
    slab = Box(1.5, 0.0, 0.6, 1.0, 1.0, 0.1)
    sim = VineSim3D((slab,), vine=VineConfig(max_length=3.0), length=0.5)
    for _ in range(20):
        sim.step(0.05, (0.0, 0.05))
        assert sim.penetration() <= 5e-4
    assert sim.contacts()
    assert sim.points()[:, 2].max() <= 0.5 - 0.05 + 5e-4  # below the slab, r_r from it


def test_a_turned_base_turns_the_free_shape():
    base = BasePose3D(0.5, -0.2, 0.3, heading=(0.0, 1.0, 1.0))
    sim = _shape(2.0, 0.8, 0.4, base=base)
    free = _shape(2.0, 0.8, 0.4)
    assert np.abs(sim.points() - (free.points() @ base.rotation.T + base.position)).max() < 1e-9


def test_a_state_restores_the_shape():
    sim = VineSim3D((Sphere(1.2, 0.6, 1.2, 0.3),), vine=VineConfig(max_length=3.0), length=2.5)
    sim.ramp_target_curvature(curvature_vector(1.0, 1.0), 20)
    state, pts = sim.get_state(), sim.points()
    sim.step(0.3, (0.2, -0.3))
    sim.set_state(state)
    assert np.array_equal(sim.points(), pts)


def test_the_model_names_its_elements_and_keeps_physics_in_default_classes():
    vine = VineConfig(max_length=1.0)
    obstacles = (Sphere(1, 1, 0, 0.2), Cylinder(0, 1, -1, 0, 1, 1, 0.1), Box(2, 0, 0, 1, 1, 1, 0.3))
    m = build_spec3d(vine, obstacles).compile()
    n = vine.max_segments
    for i in range(n):
        for a in (1, 2):
            assert np.array_equal(m.joint(f"joint_{i}_{a}").axis, HINGE_AXES[a])
        assert m.geom(f"contact_{i}").type == mujoco.mjtGeom.mjGEOM_SPHERE
        assert m.geom(f"contact_{i}").size[0] == vine.robot_radius
    for i in range(n - 1):
        for a in (1, 2):
            assert m.tendon(f"bend{a}_{i}").id >= 0
    assert m.njnt == 2 * n  # two hinges per joint, no twist
    types = [m.geom(f"obstacle_{k}").type for k in range(3)]
    assert types == [
        mujoco.mjtGeom.mjGEOM_SPHERE,
        mujoco.mjtGeom.mjGEOM_CAPSULE,
        mujoco.mjtGeom.mjGEOM_BOX,
    ]
    assert np.allclose(m.geom("obstacle_2").quat, [math.cos(0.15), 0, 0, math.sin(0.15)])
    assert np.array_equal(m.opt.gravity, [0.0, 0.0, 0.0])
    spec = build_spec3d(vine, obstacles)
    assert spec.find_default("segment").geom.size[0] == vine.robot_radius
    assert spec.find_default("segment").geom.solref[0] == SimConfig().timestep


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"obstacles": (Obstacle(1.0, 1.0, 0.2),)}, "obstacles[0]: a circle is a planar entry"),
        ({"obstacles": (Wall(0, 1, 1, 1, 0.05),)}, "obstacles[0]: a wall is a planar entry"),
        ({"k": (1.0, 2.0, 3.0)}, "k must be a curvature vector (k1, k2)"),
        ({"k": (50.0, 0.0)}, "k must have |k| <= 39.27"),
        ({"k": (math.nan, 0.0)}, "k[0]"),
        ({"length": 6.0}, "length must be <= max_length = 5.0 m"),
        ({"length": -1.0}, "length"),
        ({"vine": VineConfig(tension_length=1.0)}, "not modelled in 3D"),
        ({"base": (0, 0, 0)}, "base must be a BasePose3D"),
        ({"obstacles": (Sphere(0.02, 0.0, 0.0, 0.1),)}, "obstacles[0] covers the base"),
        ({"obstacles": (Sphere(0.5, 0.0, 0.0, 0.1),)}, "the free arc"),
    ],
)
def test_bad_inputs_are_refused_with_one_line(kwargs, message):
    with pytest.raises(ValueError) as err:
        VineSim3D(**kwargs)
    assert message in str(err.value) and "\n" not in str(err.value)


def test_bad_steps_are_refused_before_any_work():
    sim = VineSim3D(vine=VineConfig(max_length=1.0), length=0.5)
    before = sim.points()
    for ds, dk, message in [
        (-0.1, (0, 0), "ds must be >= 0"),
        (0.6, (0, 0), "length + ds must be <= max_length"),
        (0.1, (0.1,), "dk must be a curvature vector"),
        (0.1, (40.0, 0.0), "k + dk must have |k| <="),
    ]:
        with pytest.raises(ValueError, match=message.replace("+", r"\+").replace("|", r"\|")):
            sim.step(ds, dk)
    assert np.array_equal(sim.points(), before)


def test_the_weight_sags_a_cantilever_as_beam_theory_says():
    # E = gamma1 int kappa^2: bending stiffness 2 gamma1; a uniform load w sags the free
    # end by w L^4 / (8 * 2 gamma1) (small deflections); gamma2 ~ 0 leaves the beam alone
    vine = VineConfig(max_length=2.0, gamma2=1e-9, segment_length=0.04)
    sim = VineSim3D(vine=vine, length=2.0, gravity=0.01)
    assert sim.tip()[2] == pytest.approx(-0.01 * 2.0**4 / 16.0, rel=2e-3)
    assert abs(sim.tip()[1]) < 1e-12  # it sags in the vertical plane only
    assert VineSim3D(vine=vine, length=2.0).tip()[2] == 0.0  # off by default


def test_a_heavy_vine_grown_over_a_table_rests_on_it():
    table = Box(1.0, 0.0, -0.3, 0.5, 0.5, 0.2)  # its top r_r + 5 cm below the vine's axis
    sim = VineSim3D((table,), vine=VineConfig(max_length=3.0), length=0.3, gravity=True)
    for _ in range(20):
        step = sim.step(0.1)
        assert step.converged and sim.penetration() <= 5e-4
    assert sim.contacts() and all(c["obstacle"] == 0 for c in sim.contacts())
    assert sim.tip()[2] < -0.1  # past the table the body hangs


@pytest.mark.parametrize("gravity", [-0.1, math.inf, "yes"])
def test_a_bad_weight_is_refused(gravity):
    with pytest.raises(ValueError, match="gravity"):
        VineSim3D(gravity=gravity)


def test_a_gap_narrower_than_the_vine_stalls_the_tip_against_both_sides():
    posts = (
        Cylinder(1.0, 0.33, -1.0, 1.0, 0.33, 1.0, 0.3),
        Cylinder(1.0, -0.33, -1.0, 1.0, -0.33, 1.0, 0.3),
    )  # 6 cm between them, the vine 10 cm wide
    sim = VineSim3D(posts, vine=VineConfig(max_length=2.0), length=0.3)
    steps = [sim.step(0.1) for _ in range(10)]
    assert all(s.blocked for s in steps[6:]) and sim.length < 0.9
    for post in posts:  # the tip rests on both safe surfaces (to the jam tolerance), in neither
        gap = post.surface_distance(sim.tip()) - 0.05
        assert 0.0 <= gap <= 1e-5 + 1e-9
    assert sim.penetration() <= 1e-9


def test_the_vine_steps_the_smallest_pool_stage_and_keeps_its_joints_across_stages():
    sim = VineSim3D(length=0.5, k=(0.4, 0.3))  # 7 segments of 0.08 m: the 8-segment stage
    assert sim.model.nq == 2 * 8
    before = sim.joint_angles()
    short = sim.get_state()
    sim.grow(0.2)  # 9 segments: the 16-segment stage
    assert sim.model.nq == 2 * 16 and sim.n_segments == 9
    np.testing.assert_array_equal(sim.joint_angles()[:7], before)
    sim.settle()
    long_tip = sim.tip()
    sim.set_state(short)  # back into the 8-segment stage
    assert sim.model.nq == 2 * 8
    np.testing.assert_array_equal(sim.joint_angles(), before)
    free = tip3d(0.7, 0.5, math.atan2(0.3, 0.4))
    assert np.linalg.norm(long_tip - free) < 1e-3  # the grown vine on its free arc


def test_contacts_after_a_converged_settle_are_those_of_the_settled_state():
    post = Cylinder(1.0, 0.6, -1.0, 1.0, 0.6, 1.0, 0.3)
    sim = VineSim3D((post,), length=1.0, k=(0.0, 0.0))
    for _ in range(8):
        info = sim.step(0.0, (0.1, 0.0))
        assert info.converged
    cached = sim.contacts()
    assert cached
    sim._contacts_current = False  # recompute at the state (mj_forward)
    fresh = sim.contacts()
    assert [c["segment"] for c in cached] == [c["segment"] for c in fresh]
    for a, b in zip(cached, fresh, strict=True):
        assert abs(a["distance_m"] - b["distance_m"]) < 1e-5
        np.testing.assert_allclose(a["point"], b["point"], atol=1e-4)


def test_warnings_are_counted_over_every_stage_the_vine_has_used():
    sim = VineSim3D(length=0.3)
    first = sim.data
    sim.step(1.2, (0.0, 0.0))
    assert sim.data is not first  # the vine has moved into a larger stage
    assert sim.warnings() == {}
    first.warning[int(mujoco.mjtWarning.mjWARN_BADQACC)].number = 2
    sim.data.warning[int(mujoco.mjtWarning.mjWARN_BADQACC)].number = 1
    assert sim.warnings() == {"mjWARN_BADQACC": 3}
