import numpy as np
import pytest

from vine_mujoco.config import PAPER_OBSTACLE, Obstacle, ShapeQuery, VineConfig
from vine_mujoco.reference.arcs import free_arc_points, segment_ends, segment_ends_jacobian
from vine_mujoco.reference.interaction import InteractionModel, quasi_static_shape
from vine_mujoco.reference.kinematics import planar_tip
from vine_mujoco.reference.problem import strain_energy


def test_segment_ends_of_equal_curvatures_lie_exactly_on_the_arc():
    pts, _ = segment_ends(np.full(30, 0.7), 0.1)
    s = np.linspace(0, 3.0, 31)
    np.testing.assert_allclose(pts, planar_tip(s, 0.7), atol=1e-14)


def test_jacobian_matches_finite_differences_including_near_zero_curvature():
    rng = np.random.default_rng(0)
    k = rng.normal(0, 1, 25)
    k[[2, 7]] = [1e-7, -3e-3]  # exercise the series branch
    _, jac = segment_ends_jacobian(k, 0.12)
    eps = 1e-6
    for i in range(k.size):
        kp, km = k.copy(), k.copy()
        kp[i] += eps
        km[i] -= eps
        fd = (segment_ends(kp, 0.12)[0] - segment_ends(km, 0.12)[0]) / (2 * eps)
        np.testing.assert_allclose(jac[:, :, i], fd, atol=1e-8)


@pytest.mark.parametrize("form", ["ends", "chords"])
def test_constraint_jacobian_matches_finite_differences(form):
    model = InteractionModel(3.0, 30, [Obstacle(1, 2, 0.5), Obstacle(2, 0.6, 0.3)], contact=form)
    k = np.random.default_rng(1).normal(0.5, 0.5, 30)
    _, jac = model._values_and_jacobian(k)
    eps = 1e-6
    for i in range(30):
        kp, km = k.copy(), k.copy()
        kp[i] += eps
        km[i] -= eps
        fd = (model.constraint_values(kp) - model.constraint_values(km)) / (2 * eps)
        np.testing.assert_allclose(jac[:, i], fd, atol=1e-7)


def test_free_vine_minimiser_is_exactly_the_target_curvature():
    model = InteractionModel(3.0, 30)
    res = model.solve(0.9)
    assert np.all(res.kappas == 0.9)
    assert res.energy == 0.0
    np.testing.assert_allclose(res.tip, planar_tip(3.0, 0.9), atol=1e-14)


def test_obstacle_out_of_reach_leaves_the_free_arc():
    q = ShapeQuery(2.0, 0.5, [Obstacle(4.0, -3.0, 0.5)], segments=20)
    final, _ = quasi_static_shape(q)
    np.testing.assert_array_equal(final.kappas, np.full(20, 0.5))
    np.testing.assert_allclose(final.points, free_arc_points(2.0, 0.5, 20), atol=1e-14)


@pytest.mark.parametrize("form", ["ends", "chords"])
@pytest.mark.parametrize("kappa", [1.0, 1.4, -1.0])
def test_contact_solution_satisfies_every_constraint(form, kappa):
    ob = PAPER_OBSTACLE if kappa > 0 else Obstacle(1.0, -2.0, 0.5)
    q = ShapeQuery(3.0, kappa, [ob], segments=30)
    final, path = quasi_static_shape(q, contact=form)
    assert all(r.success for r in path)
    model = InteractionModel(3.0, 30, [ob], contact=form)
    assert model.constraint_values(final.kappas).min() >= -1e-6
    assert final.contacts, "the vine should be pressed on the obstacle"
    # Pressed on the obstacle, the vine holds strain energy (the free arc has none).
    assert final.energy > 0


def test_paper_obstacle_golden_tip():
    # 3 m vine ramped to kappa_t = 1 against (1, 2, 0.5): it rests on the obstacle by its tip.
    final, _ = quasi_static_shape(ShapeQuery(3.0, 1.0, [PAPER_OBSTACLE], segments=30))
    np.testing.assert_allclose(final.tip, [1.5485, 1.9591], atol=5e-4)
    assert [c["segment"] for c in final.contacts] == [29]


def test_continuation_keeps_the_side_of_first_contact():
    # Ramped to kappa 1.5, the free arc (curled inside the obstacle) is feasible, but the
    # vine that bent onto the obstacle stays hooked on its outer side.
    q = ShapeQuery(3.0, 1.5, [PAPER_OBSTACLE], segments=30)
    final, _ = quasi_static_shape(q)
    model = InteractionModel(3.0, 30, [PAPER_OBSTACLE])
    assert model.free_feasible(1.5)
    assert final.contacts
    assert final.tip[0] > 1.0


def test_energy_weights_follow_the_continuum_scaling():
    vine = VineConfig(gamma1=2.0, gamma2=0.5)
    g1, g2 = vine.paper_weights(0.25)
    assert (g1, g2) == (0.5, 2.0)
    k = np.array([0.0, 1.0, 1.0])
    assert strain_energy(k, 1.0, g1, g2) == pytest.approx(g1 * 1 + g2 * 1)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"length": -1.0, "kappa": 0.5}, "length"),
        ({"length": float("nan"), "kappa": 0.5}, "length"),
        ({"length": 1.0, "kappa": float("inf")}, "kappa"),
        ({"length": 1.0, "kappa": 0.5, "segments": 0}, "segments"),
        ({"length": 1.0, "kappa": 0.5, "obstacles": [(0.2, 0.1, 0.3)]}, "covers the base"),
        ({"length": 1.0, "kappa": 0.5, "obstacles": [(1.0, 1.0, -0.3)]}, "radius"),
        ({"length": 1.0, "kappa": 0.5, "obstacles": [(1.0, float("nan"), 0.3)]}, "obstacle y"),
    ],
)
def test_bad_queries_raise_value_errors_naming_the_field(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ShapeQuery(**kwargs)


@pytest.mark.parametrize("field", ["gamma1", "gamma2", "robot_radius", "segment_length"])
def test_nonpositive_physical_parameters_raise(field):
    with pytest.raises(ValueError, match=field):
        VineConfig(**{field: 0.0})


def test_straight_start_through_an_obstacle_is_rejected():
    with pytest.raises(ValueError, match=r"obstacles\[1\]: the straight starting vine"):
        clear = Obstacle(1.0, 2.0, 0.5)
        quasi_static_shape(ShapeQuery(3.0, 1.0, [clear, Obstacle(2.0, 0.2, 0.3)], segments=30))


def test_the_optimiser_runs_its_blas_on_one_thread(monkeypatch):
    import threadpoolctl

    from vine_mujoco.reference import slsqp

    seen = []
    real = slsqp.minimize

    def spy(*args, **kwargs):
        info = threadpoolctl.threadpool_info()
        seen.extend(i["num_threads"] for i in info if i["user_api"] == "blas")
        return real(*args, **kwargs)

    monkeypatch.setattr(slsqp, "minimize", spy)
    final, _ = quasi_static_shape(ShapeQuery(3.0, 1.2, (PAPER_OBSTACLE,), segments=30))
    assert final.contacts and final.iterations > 0
    assert seen and set(seen) == {1}
    assert {i["num_threads"] for i in threadpoolctl.threadpool_info()} != {0}  # restored


def test_the_jacobian_of_arcs_of_unequal_lengths_matches_finite_differences():
    rng = np.random.default_rng(3)
    k = rng.normal(0, 1, 12)
    deltas = np.full(12, 0.08)
    deltas[-1] = 0.013  # the laid layout's short tip arc
    pts, jac = segment_ends_jacobian(k, deltas)
    assert np.isclose(np.sum(np.hypot(*np.diff(pts, axis=0).T)), 0.893, atol=0.01)
    eps = 1e-6
    for i in range(k.size):
        kp, km = k.copy(), k.copy()
        kp[i] += eps
        km[i] -= eps
        fd = (segment_ends(kp, deltas)[0] - segment_ends(km, deltas)[0]) / (2 * eps)
        np.testing.assert_allclose(jac[:, :, i], fd, atol=1e-8)


def test_the_laid_layout_is_the_equal_one_at_a_whole_number_of_segments():
    obstacles = [PAPER_OBSTACLE]
    equal = InteractionModel(3.2, 40, obstacles, contact="ends")
    laid = InteractionModel(3.2, 40, obstacles, contact="ends", layout="laid")
    a, b = equal.solve(1.0), laid.solve(1.0)
    np.testing.assert_allclose(b.points, a.points, rtol=0, atol=1e-7)
    assert b.energy == pytest.approx(a.energy, rel=1e-6)


def test_the_laid_layout_puts_the_ends_where_mujocos_segments_end():
    # 3.05 m: 38 arcs of 0.08 m and a tip arc of 0.01 m, MuJoCo's segments
    laid = InteractionModel(3.05, 39, [PAPER_OBSTACLE], contact="ends", layout="laid")
    res = laid.solve(1.0)
    assert res.contacts and res.success
    free = InteractionModel(3.05, 39, layout="laid").solve(0.3)
    arcs = np.concatenate([[0.0], 0.08 * np.arange(1, 39), [3.05]])
    np.testing.assert_allclose(free.points, planar_tip(arcs, 0.3), atol=1e-13)
    with pytest.raises(ValueError, match="n_segments must be 39 for the laid layout"):
        InteractionModel(3.05, 38, layout="laid")
    with pytest.raises(ValueError, match="layout must be one of"):
        InteractionModel(3.05, 39, layout="even")
