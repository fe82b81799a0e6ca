import math

import mujoco
import numpy as np
import pytest

from vine_mujoco.config import PAPER_OBSTACLE, Obstacle, ShapeQuery, SimConfig, VineConfig
from vine_mujoco.physics.mjcf import chain_parameters
from vine_mujoco.physics.sim import VineSim
from vine_mujoco.physics.stage import as_slice as _as_slice
from vine_mujoco.reference.kinematics import planar_tip
from vine_mujoco.validation.shape import solve_shape

SHORT = VineConfig(segment_length=0.1, max_length=3.0)


def test_default_model_has_golden_counts_and_named_elements():
    sim = VineSim(obstacles=[PAPER_OBSTACLE], length=4.99)
    m = sim.model
    assert sim.n_pool == 63  # ceil(5 m / 0.08 m): the last pool stage
    # world, goal, base, 63 segments, tip, obstacle
    assert (m.nbody, m.njnt, m.ntendon) == (68, 63, 62)
    assert m.ngeom == 3 + 2 * 63 + 2  # floor, goal, base; capsule + end sphere each; obstacle x2
    for name in ("segment_0", "segment_62", "tip", "obstacle_0", "goal"):
        assert m.body(name).id >= 0
    for name in ("joint_0", "joint_62"):
        assert m.joint(name).id >= 0
    assert m.tendon("bend_61").id >= 0
    assert m.site("tip").id >= 0
    assert {m.camera(i).name for i in range(m.ncam)} == {"top", "track"}
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_EULER
    np.testing.assert_array_equal(m.opt.gravity, 0.0)
    # settling metric M + h^2 K: every active joint and tendon carries armature h^2 x stiffness
    h2 = m.opt.timestep**2
    n = sim.n_segments
    jnt = [m.joint(f"joint_{i}").id for i in range(n)]
    np.testing.assert_allclose(
        m.dof_armature[m.jnt_dofadr[jnt]], 1e-8 + h2 * m.jnt_stiffness[jnt], rtol=1e-12
    )
    ten = [m.tendon(f"bend_{i}").id for i in range(n - 1)]
    np.testing.assert_allclose(m.tendon_armature[ten], h2 * m.tendon_stiffness[ten], rtol=1e-12)
    assert m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_REFSAFE
    np.testing.assert_allclose(m.geom_solref[m.geom("contact_0").id], [m.opt.timestep, 1.0])
    sim.reset(1.0)
    assert sim.n_segments == 13  # 1 m at 0.08 m: 12 whole segments and a 0.04 m tip
    assert sim.n_pool == 16 and sim.model.njnt == 16  # the smallest stage that holds it


def test_growth_across_pool_stages_matches_a_single_pool():
    staged = VineSim(obstacles=[PAPER_OBSTACLE], length=1.0, kappa=0.01)
    single = VineSim(
        obstacles=[PAPER_OBSTACLE], length=1.0, kappa=0.01, sim=SimConfig(pool_stage=63)
    )
    assert single.n_pool == 63
    pools = set()
    for _ in range(30):
        for sim in (staged, single):
            sim.step(ds=0.1, dkappa=0.04)
        pools.add(staged.n_pool)
        # the same equilibria to within the settling tolerance and cut-back window
        np.testing.assert_allclose(staged.tip(), single.tip(), atol=2e-4)
        np.testing.assert_allclose(staged.joint_angles(), single.joint_angles(), atol=2e-4)
    assert staged.contacts() and pools == {16, 24, 32, 40, 48, 56}
    # a state saved in a large stage restores into a small one and back
    state = staged.get_state()
    staged.reset(1.0)
    assert staged.n_pool == 16
    staged.set_state(state)
    np.testing.assert_allclose(staged.tip(), single.tip(), atol=2e-4)


def test_free_vine_settles_onto_the_arc_with_a_half_angle_base_clamp():
    sim = VineSim(SHORT, length=3.0, kappa=0.0)
    infos = sim.ramp_target_curvature(1.0, 10)
    assert all(i.converged for i in infos)
    delta, kappa = 0.1, 1.0
    q = sim.joint_angles()
    assert q[0] == pytest.approx(kappa * delta / 2, rel=1e-5)
    np.testing.assert_allclose(q[1:], kappa * delta, rtol=1e-5)
    # Chords of length delta turning by kappa*delta, the first by half: every segment end
    # lies on the circle of radius R' = delta / (2 sin(kappa delta / 2)) tangent to +x at the
    # base, R' - 1/kappa = O(delta^2); a full first hinge would put the tip centimetres off.
    r_poly = delta / (2 * math.sin(kappa * delta / 2))
    radius = np.linalg.norm(sim.points() - [0.0, r_poly], axis=1)
    np.testing.assert_allclose(radius, r_poly, atol=2e-5)
    assert r_poly - 1 / kappa < kappa * delta**2 / 24 * 1.01
    tip_error = np.linalg.norm(sim.tip() - planar_tip(3.0, kappa))
    assert tip_error <= 2 * (r_poly - 1 / kappa) * math.sin(1.5) + 2e-5
    np.testing.assert_allclose(sim.curvatures(), kappa, rtol=1e-5)


def test_free_tip_error_falls_as_the_segment_count_grows():
    errs = []
    for n in (10, 20, 40):
        res = solve_shape(ShapeQuery(3.0, 1.3, (), segments=n), "mujoco")
        errs.append(np.linalg.norm(res.tip - planar_tip(3.0, 1.3)))
    assert errs[0] > errs[1] > errs[2]
    # Second order: halving the segment length quarters the error.
    assert 3.5 < errs[0] / errs[1] < 4.5 and 3.5 < errs[1] / errs[2] < 4.5


def test_growth_extends_only_the_tip_and_leaves_the_laid_body_in_place():
    sim = VineSim(length=2.0, kappa=0.5)
    before = sim.points()
    n_before = sim.n_segments
    sim.grow(0.25)
    assert sim.length == pytest.approx(2.25)
    assert sim.n_segments == math.ceil(2.25 / 0.08)
    mujoco.mj_kinematics(sim.model, sim.data)
    np.testing.assert_array_equal(sim.points()[:n_before], before[:n_before])
    sim.settle()
    # Settling moves the old tip segment at most (its rest angle now has a full neighbour);
    # every joint laid before the growth is where it was.
    np.testing.assert_allclose(sim.points()[:n_before], before[:n_before], atol=1e-9)
    np.testing.assert_allclose(sim.tip(), planar_tip(2.25, 0.5), atol=2e-4)


def test_random_steering_and_growth_stay_clean_and_settled():
    rng = np.random.default_rng(7)
    sim = VineSim(obstacles=[PAPER_OBSTACLE], length=1.0, kappa=0.01)
    touched, substeps = 0, []
    for _ in range(120):
        ds = float(rng.choice([0.0, 0.1])) if sim.length + 0.1 <= 5.0 else 0.0
        dk = float(rng.choice([-0.02, 0.0, 0.03, 0.03]))
        info = sim.step(ds=ds, dkappa=dk)
        assert info.converged
        substeps.append(info.substeps)
        contacts = sim.contacts()
        touched += bool(contacts)
        for c in contacts:
            assert c["distance_m"] >= -sim.sim_config.max_penetration
            assert c["normal_force_N"] >= 0.0
    assert sim.warnings() == {}
    assert touched > 0, "the walk should have met the obstacle"
    # Newton substeps from rest and one-substep contacts: a control step takes a few
    # substeps, also when segment ends land on the obstacle (cut back into contact).
    assert np.mean(substeps) < 4.0 and max(substeps) <= 20


def test_cut_back_lands_a_segment_end_in_contact_instead_of_creeping():
    sim = VineSim(obstacles=[PAPER_OBSTACLE], length=1.0, kappa=0.7)
    while not sim.contacts():
        sim.step(ds=0.1)
    assert sim.length == pytest.approx(2.5)
    # The next steps bend the vine further onto the obstacle: new ends touch.
    for _ in range(10):
        sim.substep_log = []
        info = sim.step(ds=0.1, dkappa=0.02)
        assert info.converged and len(sim.substep_log) == info.substeps
        assert info.substeps <= 8 * info.settles  # the tip touching splits the growth
    sim.substep_log = None
    assert len(sim.contacts()) >= 2


def test_a_logged_substep_start_reproduces_that_substep_to_rounding():
    """What ``vine-mujoco bench`` relies on to time the env's substeps bare."""
    from vine_mujoco.physics.sim import VineState

    sim = VineSim(obstacles=[PAPER_OBSTACLE], length=2.0, kappa=0.7)
    for _ in range(8):
        sim.step(ds=0.1, dkappa=0.02)
    assert sim.contacts()
    for _ in range(5):
        sim.substep_log = []
        info = sim.step(ds=0.1, dkappa=0.02)
        assert info.converged  # the last substep's end is the final state, unmodified
        final = sim.data.qpos.copy()
        length, kappa, qpos, warmstart = sim.substep_log[-1]
        sim.substep_log = None
        sim.set_state(VineState(length, kappa, qpos))
        sim.data.qvel[:] = 0.0
        sim.data.qacc_warmstart[:] = warmstart
        mujoco.mj_step(sim.model, sim.data)
        np.testing.assert_allclose(sim.data.qpos, final, rtol=0, atol=1e-15)


@pytest.mark.parametrize("contact", ["ends", "chords"])
def test_contact_normal_forces_are_mujocos_contact_forces(contact):
    sim = VineSim(obstacles=[PAPER_OBSTACLE], length=2.0, kappa=0.7, contact=contact)
    for _ in range(12):
        sim.step(ds=0.1, dkappa=0.02)
    contacts = sim.contacts()
    assert contacts
    force = np.zeros(6)
    for i, c in enumerate(contacts):
        mujoco.mj_contactForce(sim.model, sim.data, i, force)
        assert c["normal_force_N"] == pytest.approx(force[0], rel=1e-12, abs=1e-15)


def test_cached_chain_constants_equal_freshly_computed_ones():
    sim = VineSim(obstacles=[PAPER_OBSTACLE], length=1.0, kappa=0.3)
    for _ in range(25):
        sim.step(ds=0.1, dkappa=0.02)
    state = sim.get_state()
    sim.reset(2.0, 0.1)
    sim.set_state(state)  # back to a length whose constants come from the cache
    p = chain_parameters(sim.length, sim.target_curvature, sim.vine, sim.n_pool)
    m, n = sim.model, sim.n_pool
    jnt = [m.joint(f"joint_{i}").id for i in range(n)]
    np.testing.assert_allclose(m.jnt_stiffness[jnt], p.joint_stiffness, rtol=1e-15)
    np.testing.assert_allclose(m.qpos_spring[m.jnt_qposadr[jnt]], p.joint_springref, atol=1e-15)
    geoms = [m.geom(f"segment_{i}").id for i in range(n)]
    np.testing.assert_allclose(m.geom_size[geoms, 1], 0.5 * p.edges, rtol=1e-15)
    bodies = [m.body(f"segment_{i}").id for i in range(n)]
    np.testing.assert_allclose(m.body_pos[bodies, 0], p.offsets, rtol=1e-15)
    ten = [m.tendon(f"bend_{i}").id for i in range(n - 1)]
    np.testing.assert_allclose(m.tendon_stiffness[ten], p.tendon_stiffness, rtol=1e-15)


@pytest.mark.parametrize("contact", ["ends", "chords", "long"])
def test_compiled_collision_points_are_mujocos_segment_ends_and_midpoints(contact):
    """``long``: the ends form with 20 cm segments, two chord points each (MuJoCo's spheres)."""
    from vine_mujoco.physics.depths import chain_points

    vine = VineConfig(segment_length=0.2) if contact == "long" else VineConfig()
    form = "chords" if contact == "chords" else "ends"
    sim = VineSim(vine, obstacles=[PAPER_OBSTACLE], length=3.37, kappa=0.4, contact=form)
    m, d = sim.model, sim.data
    n = sim.n_segments
    inner = {"ends": 0, "chords": 1, "long": 2}[contact]
    assert sim.chord_points == (2 if contact == "long" else 0)
    d.qpos[:] += np.random.default_rng(0).normal(0.0, 0.05, d.qpos.size)
    mujoco.mj_kinematics(m, d)
    ends = np.array([d.xpos[m.body(f"segment_{i}").id, :2] for i in range(1, n)])
    ends = np.vstack([ends, d.site_xpos[m.site("tip").id, :2]])
    out = np.empty(((1 + inner) * n, 2))
    chain_points(d.qpos, sim._stage.q0, sim._chain_now.edges, inner, out)
    np.testing.assert_allclose(out[:n], ends, atol=1e-12)
    if contact == "chords":
        starts = np.vstack([[0.0, 0.0], ends[:-1]])
        np.testing.assert_allclose(out[n:], 0.5 * (starts + ends), atol=1e-12)
    if contact == "long":  # the spheres inside each chord, where chain_points has them
        spheres = [d.geom_xpos[m.geom(f"contact_{i}_{j}").id, :2] for i in range(n) for j in (1, 2)]
        np.testing.assert_allclose(out[n:], np.array(spheres), atol=1e-12)


def test_the_near_test_by_blocks_decides_as_checking_every_end_against_every_zone():
    """check_substep skips blocks of ends far from a zone; it must decide as the full rule.

    The rule: a substep needs checking (not NOT_NEAR) iff some end starting clear of a
    zone (or within SURFACE_TOL inside) lies closer to it than its motion bound
    ``sum_j dq_j (s_end_i - s_j) + pen``.
    Random substeps of a vine among eight circles and walls, small and large, some
    near and some far.
    """
    from vine_mujoco.config.scene import as_scene
    from vine_mujoco.core.geometry import as_axes, axis_distance
    from vine_mujoco.core.zones import safe_zones
    from vine_mujoco.physics.depths import chain_points
    from vine_mujoco.physics.substep import NOT_NEAR, SURFACE_TOL, check_substep

    scene = as_scene("clutter").obstacles
    sim = VineSim(obstacles=scene, length=3.6, kappa=0.3)
    st, ch = sim._stage, sim._chain_now
    n, q0 = ch.n, st.q0
    axes, reach = safe_zones(scene, sim.vine.robot_radius)
    rng = np.random.default_rng(3)
    decided = {True: 0, False: 0}
    for trial in range(400):
        q_start = sim.data.qpos.copy()
        q_start[q0 : q0 + n] = rng.normal(0.0, 0.06, n) + 0.3 * ch.edges
        qpos = q_start.copy()
        qpos[q0 : q0 + n] += rng.normal(0.0, 10.0 ** rng.uniform(-5, -2), n)
        p0 = np.empty((n, 2))
        chain_points(q_start, q0, ch.edges, 0, p0)
        start = axis_distance(p0, as_axes(axes)) - reach
        dq = np.abs(qpos[q0 : q0 + n] - q_start[q0 : q0 + n])
        bound = np.array(
            [np.sum(dq[: i + 1] * (ch.s_end[i] - ch.s_joint[: i + 1])) for i in range(n)]
        )
        expect = bool(np.any((start > -SURFACE_TOL) & (start < bound[:, None] + 5e-4)))
        w0, w1 = np.empty((2 * n, 2)), np.empty((2 * n, 2))
        valid = np.zeros(3, dtype=np.int64)
        status = check_substep(
            q_start,
            qpos.copy(),
            sim.data.qvel.copy(),
            q0,
            ch.edges,
            ch.s_joint,
            ch.s_end,
            axes,
            reach,
            5e-4,
            False,
            0,
            0.0,
            3,
            w0,
            w1,
            valid,
        )
        assert (status != NOT_NEAR) == expect, trial
        decided[expect] += 1
    assert min(decided.values()) > 50  # both outcomes were tried


def test_libmujoco_direct_calls_are_available_and_the_ncon_view_follows_ncon():
    """The compiled settle is what runs here: its entry points and ncon field were found."""
    from vine_mujoco.physics.libmujoco import direct

    lib = direct()
    assert lib is not None
    sim = VineSim(obstacles=[PAPER_OBSTACLE], length=1.0, kappa=0.7)
    seen = set()
    for k in range(25):  # grow onto the obstacle, then bend around it
        sim.step(ds=0.1, dkappa=0.0 if k < 15 else 0.02)
        mujoco.mj_forward(sim.model, sim.data)
        assert int(sim._stage.direct[5][0]) == sim.data.ncon  # the current stage's view
        seen.add(sim.data.ncon)
    assert len(seen) >= 3  # free, then one and more contacts


@pytest.mark.parametrize("contact", ["ends", "chords"])
def test_compiled_settle_reproduces_the_python_substep_loop_exactly(contact, monkeypatch):
    """``VINE_MUJOCO_DIRECT=0`` runs the Python loop: the same trajectory, bit for bit."""
    import warnings

    from vine_mujoco.physics import libmujoco

    fast = VineSim(obstacles=[PAPER_OBSTACLE], length=1.0, kappa=0.4, contact=contact)
    monkeypatch.setenv("VINE_MUJOCO_DIRECT", "0")
    monkeypatch.setattr(libmujoco, "_warned", False)
    with pytest.warns(libmujoco.PythonSettleWarning, match="VINE_MUJOCO_DIRECT=0"):
        slow = VineSim(obstacles=[PAPER_OBSTACLE], length=1.0, kappa=0.4, contact=contact)
    assert fast._stage.direct is not None and slow._stage.direct is None
    assert fast.settle_loop[0] == "compiled" and slow.settle_loop[0] == "python"
    rng = np.random.default_rng(3)
    touched = 0
    with warnings.catch_warnings():
        warnings.simplefilter("error", libmujoco.PythonSettleWarning)  # warned once only
        for _ in range(100):
            ds = float(rng.choice([0.0, 0.1])) if fast.length + 0.1 <= 5.0 else 0.0
            dk = float(rng.choice([-0.02, 0.0, 0.04]))
            a, b = fast.step(ds=ds, dkappa=dk), slow.step(ds=ds, dkappa=dk)
            assert a == b
            np.testing.assert_array_equal(fast.data.qpos, slow.data.qpos)
            np.testing.assert_array_equal(fast.data.qacc_warmstart, slow.data.qacc_warmstart)
            np.testing.assert_array_equal(fast.points(), slow.points())
            assert fast.contacts() == slow.contacts()
            touched += bool(fast.contacts())
    assert touched > 10


@pytest.mark.parametrize("contact", ["ends", "chords"])
def test_explicit_contact_pairs_give_the_broadphase_trajectory_bit_for_bit(contact, monkeypatch):
    """The pool lists its contacts as pairs (no broadphase): the same contacts, in order."""
    from vine_mujoco.config.scene import as_scene
    from vine_mujoco.physics import mjcf

    scene = as_scene("clutter").obstacles  # 6 circles and 2 walls

    def broadphase(call):  # pool stages compiled on growth: only broad's without pairs
        with monkeypatch.context() as mp:
            mp.setattr(mjcf, "pairs_for", lambda *args: False)
            return call()

    pairs = VineSim(obstacles=scene, length=1.0, kappa=0.3, contact=contact)
    broad = broadphase(lambda: VineSim(obstacles=scene, length=1.0, kappa=0.3, contact=contact))
    rng = np.random.default_rng(5)
    touched = 0
    for _ in range(120):
        ds = float(rng.choice([0.0, 0.1])) if pairs.length + 0.1 <= 5.0 else 0.0
        dk = float(rng.choice([-0.04, 0.0, 0.04]))
        step = pairs.step(ds=ds, dkappa=dk)
        assert step == broadphase(lambda: broad.step(ds=ds, dkappa=dk))  # noqa: B023
        assert pairs.model.npair == pairs.n_pool * len(scene) and broad.model.npair == 0
        np.testing.assert_array_equal(pairs.data.qpos, broad.data.qpos)
        assert pairs.contacts() == broad.contacts()
        assert pairs.data.ncon == broad.data.ncon  # no contact of an inactive segment
        touched += bool(pairs.contacts())
    assert touched > 10
    assert pairs.n_pool > 16  # grown through pool stages, each with its own pairs


def test_as_slice_turns_only_evenly_spaced_ids_into_slices():
    ids = np.array([3, 5, 7, 9])
    assert _as_slice(ids) == slice(3, 10, 2)
    np.testing.assert_array_equal(np.arange(12)[_as_slice(ids)], ids)
    assert _as_slice(np.array([4])) == slice(4, 5)
    uneven = np.array([1, 2, 4])
    assert _as_slice(uneven) is uneven


@pytest.mark.parametrize(
    "length, kappa, obstacles",
    [
        (3.0, 1.2, [PAPER_OBSTACLE]),
        (4.0, -1.0, [Obstacle(1.0, -2.0, 0.5)]),
        (4.5, 0.6, [Obstacle(2.0, 2.0, 0.4), Obstacle(3.5, 1.0, 0.3)]),
    ],
)
def test_equilibrium_in_contact_matches_the_optimiser(length, kappa, obstacles):
    q = ShapeQuery(length, kappa, obstacles)
    mj = solve_shape(q, "mujoco")
    ref = solve_shape(q, "reference")
    assert mj.contacts and ref.contacts
    assert np.max(np.linalg.norm(mj.points - ref.points, axis=1)) < 3e-3
    assert all(c["normal_force_N"] > 0 for c in mj.contacts)


def test_capsule_contact_form_matches_the_chord_constrained_optimiser():
    q = ShapeQuery(3.0, 1.2, [PAPER_OBSTACLE], segments=30)
    mj = solve_shape(q, "mujoco", contact="chords")
    ref = solve_shape(q, "reference", contact="chords")
    assert np.linalg.norm(mj.tip - ref.tip) < 3e-3


def test_state_round_trip_restores_the_same_shape():
    sim = VineSim(obstacles=[PAPER_OBSTACLE], length=3.0)
    sim.ramp_target_curvature(1.0, 10)
    state = sim.get_state()
    tip = sim.tip()
    sim.step(ds=0.5, dkappa=-0.3)
    assert not np.allclose(sim.tip(), tip)
    sim.set_state(state)
    np.testing.assert_array_equal(sim.tip(), tip)
    assert sim.length == 3.0 and sim.target_curvature == pytest.approx(1.0)


def test_exported_model_loads_in_mujoco_at_its_equilibrium(tmp_path):
    sim = VineSim(obstacles=[PAPER_OBSTACLE], length=3.0)
    sim.ramp_target_curvature(1.0, 10)
    path = sim.export(str(tmp_path / "vine.xml"))
    m = mujoco.MjModel.from_xml_path(path)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("current").id)
    mujoco.mj_forward(m, d)
    # The XML keeps about nine significant digits of each joint angle.
    np.testing.assert_allclose(d.site_xpos[m.site("tip").id][:2], sim.tip(), atol=2e-6)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda s: s.grow(-0.1), "ds"),
        (lambda s: s.grow(float("nan")), "ds"),
        (lambda s: s.grow(10.0), "max_length"),
        (lambda s: s.steer(float("nan")), "dkappa"),
        (lambda s: s.reset(0.0), "length"),
        (lambda s: s.ramp_target_curvature(1.0, 0), "steps"),
    ],
)
def test_bad_actions_raise_value_errors(call, match):
    sim = VineSim(length=1.0)
    with pytest.raises(ValueError, match=match):
        call(sim)


def test_bad_scenes_raise_value_errors():
    with pytest.raises(ValueError, match="covers the base"):
        VineSim(obstacles=[(0.3, 0.0, 0.4)])
    with pytest.raises(ValueError, match="intersects"):
        VineSim(obstacles=[(0.8, 0.0, 0.2)], length=1.0)
    with pytest.raises(ValueError, match="contact"):
        VineSim(contact="spheres")
    with pytest.raises(ValueError, match="max_substeps"):
        SimConfig(max_substeps=0)


def test_the_compiled_pairwise_sum_is_numpys_to_the_bit():
    from vine_mujoco.physics.rounds import PAIRWISE_BLOCK
    from vine_mujoco.physics.rounds import pairwise_sum as _pairwise_sum

    rng = np.random.default_rng(11)
    for n in range(1, PAIRWISE_BLOCK + 1):
        a = rng.normal(0.0, 1.0, n + 3) * 10.0 ** rng.uniform(-3, 3, n + 3)
        assert _pairwise_sum(a, 2, n) == a[2 : 2 + n].sum(), n


def test_the_compiled_round_plan_is_the_generic_one_to_the_bit():
    """VineSim.plan_round and tip_gap (compiled calls) against SafeZones' composition.

    Its push heading and growth path are checked against the methods' own too: the push
    heading decides only rare stalls, which the plans alone would seldom show.
    """
    from vine_mujoco.config.scene import as_scene
    from vine_mujoco.core.growth import SafeZones
    from vine_mujoco.physics.rounds import growth_path as _growth_path
    from vine_mujoco.physics.rounds import push_heading as _push_heading

    sim = VineSim(obstacles=as_scene("clutter").obstacles, length=1.0, kappa=0.2)
    rng = np.random.default_rng(2)
    axes, reach = sim.circles()
    near = 0
    for i in range(160):
        sim.step(ds=float(rng.choice([0.0, 0.1])), dkappa=float(rng.choice([-0.02, 0.0, 0.02])))
        if sim.length > 4.8:
            sim.reset(1.0, float(rng.uniform(-0.5, 0.5)))
        st, ch = sim._stage, sim._chain_now
        e, w = float(ch.params.edges[ch.n - 1]), float(ch.params.weights[ch.n - 1])
        assert _push_heading(st.joints, ch.n, e, w) == sim.push_heading()
        assert sim.tip_gap(axes, reach) == SafeZones.tip_gap(sim, axes, reach)
        for left in (0.02, 0.1):
            path = _growth_path(
                st.joints,
                st.ends,
                st.tip_xy,
                ch.n,
                sim.target_curvature,
                sim.length,
                sim.vine.max_length,
                sim.vine.segment_length,
                left,
            )
            np.testing.assert_array_equal(path, sim.growth_path(left))
            last = i % 7 == 0
            fast = sim.plan_round(left, axes, reach, 0.3, 0.05, last)
            assert fast == SafeZones.plan_round(sim, left, axes, reach, 0.3, 0.05, last)
            near += fast[0]
    assert near > 10  # rounds that plan near obstacles were compared


def test_the_compiled_advance_leaves_the_states_of_the_generic_one_to_the_bit():
    """VineSim.advance (writes, steering, settle and depth in one call) against the
    generic grow, steer, settle and penetration, step by step among the clutter scene."""
    from vine_mujoco.config.scene import as_scene
    from vine_mujoco.core.growth import SafeZones

    scene = as_scene("clutter").obstacles
    fast = VineSim(obstacles=scene, length=1.0, kappa=0.1)
    slow = VineSim(obstacles=scene, length=1.0, kappa=0.1)
    calls = {"fast": 0, "slow": 0}

    def generic(u, dkappa, steer, measure):
        calls["slow"] += 1
        return SafeZones.advance(slow, u, dkappa, steer, measure)

    slow.advance = generic
    rng = np.random.default_rng(4)
    blocked = 0
    for _ in range(250):
        ds, dk = float(rng.choice([0.0, 0.1])), float(rng.choice([-0.02, 0.0, 0.02]))
        if fast.length + ds > 4.9:
            kappa = float(rng.uniform(-0.4, 0.4))
            fast.reset(1.0, kappa), slow.reset(1.0, kappa)
            continue
        a, b = fast.step(ds=ds, dkappa=dk), slow.step(ds=ds, dkappa=dk)
        assert a == b
        blocked += a.blocked
        np.testing.assert_array_equal(fast.joint_angles(), slow.joint_angles())
        np.testing.assert_array_equal(fast.points(), slow.points())
        assert (fast.length, fast.target_curvature) == (slow.length, slow.target_curvature)
        assert fast.contacts() == slow.contacts()
        info, depth = fast.advance(0.0, 0.0, False, True)  # a measured settle, both ways
        assert (info, depth) == SafeZones.advance(slow, 0.0, 0.0, False, True)
    assert calls["slow"] > 200 and blocked > 5
