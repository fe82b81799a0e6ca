"""Spatial kinematics: Eq. 1-2 in full, regular at zero curvature, and the discrete chain."""

import numpy as np
import pytest

from vine_mujoco.config.obstacles3d import BasePose3D
from vine_mujoco.reference.arcs import segment_ends
from vine_mujoco.reference.chain3d import (
    chain_backbone,
    chain_frames,
    chain_jacobian,
    chain_points,
)
from vine_mujoco.reference.kinematics import planar_tip, pose
from vine_mujoco.reference.kinematics3d import (
    PAPER_TO_OURS,
    arc_coefficient_slopes,
    arc_coefficients,
    arc_frame,
    arc_points,
    backbone3d,
    curvature_vector,
    kappa_phi,
    tip3d,
)

PHIS = (0.0, 0.4, np.pi / 2, 2.0, np.pi, -1.1)


@pytest.mark.parametrize("phi", PHIS)
@pytest.mark.parametrize("s, kappa", [(1.0, 0.5), (3.0, 1.3), (2.0, -0.7), (0.4, 6.0)])
def test_the_tip_and_frame_are_the_papers_eq_1_and_2_turned_into_the_package_frame(s, kappa, phi):
    paper = pose(s, kappa, phi)
    k = curvature_vector(kappa, phi)
    np.testing.assert_allclose(arc_points(s, k), PAPER_TO_OURS @ paper[:3, 3], atol=1e-14)
    frame = PAPER_TO_OURS @ paper[:3, :3] @ PAPER_TO_OURS.T
    np.testing.assert_allclose(arc_frame(s, k), frame, atol=1e-14)


@pytest.mark.parametrize("phi", PHIS)
def test_the_free_tip_is_the_interface_formula(phi):
    s, k = 2.5, 0.9
    want = [np.sin(k * s) / k, np.cos(phi) * (1 - np.cos(k * s)) / k]
    want.append(np.sin(phi) * (1 - np.cos(k * s)) / k)
    np.testing.assert_allclose(tip3d(s, k, phi), want, atol=1e-14)


def test_phi_zero_is_the_planar_package_and_phi_half_pi_bends_toward_plus_z():
    s = np.linspace(0.0, 3.0, 7)
    np.testing.assert_allclose(backbone3d(3.0, 1.1, 0.0, 6)[:, :2], planar_tip(s, 1.1), atol=1e-15)
    assert np.all(backbone3d(3.0, 1.1, 0.0, 6)[:, 2] == 0.0)
    up = tip3d(1.0, 1.0, np.pi / 2)
    assert up[2] == pytest.approx(1.0 - np.cos(1.0)) and abs(up[1]) < 1e-16


def test_the_curvature_vector_maps_to_the_papers_kappa_and_phi():
    kappa, phi = kappa_phi(curvature_vector(1.5, 0.3))
    assert kappa == pytest.approx(1.5) and phi == pytest.approx(0.3)
    kappa, phi = kappa_phi(curvature_vector(-2.0, 0.0))  # a negative planar curvature
    assert kappa == pytest.approx(2.0) and phi == pytest.approx(np.pi)
    assert kappa_phi(np.zeros(2)) == (0.0, 0.0)


@pytest.mark.parametrize("kappa", [1e-12, 1e-8, 1e-5, 1e-3, 0.05, 0.316, 0.317, 2.0])
def test_small_curvatures_keep_full_accuracy(kappa):
    s, phi = 1.0, 0.7
    # the reference without cancellation: 1 - cos(u) = 2 sin(u / 2)^2
    lateral = 2.0 * np.sin(kappa * s / 2) ** 2 / kappa
    want = [np.sin(kappa * s) / kappa, np.cos(phi) * lateral, np.sin(phi) * lateral]
    got = tip3d(s, kappa, phi)
    np.testing.assert_allclose(got, want, rtol=1e-13, atol=0.0)


def test_zero_curvature_is_the_straight_vine_exactly():
    np.testing.assert_array_equal(arc_points(2.0, np.zeros(2)), [2.0, 0.0, 0.0])
    np.testing.assert_array_equal(arc_frame(2.0, np.zeros(2)), np.eye(3))


def test_the_arc_coefficients_are_continuous_across_their_series_switch():
    for t2 in (0.1 * (1 - 1e-12), 0.1 * (1 + 1e-12)):
        t = np.sqrt(t2)
        want = (np.sin(t) / t, 2 * np.sin(t / 2) ** 2 / t2, (t - np.sin(t)) / t**3)
        np.testing.assert_allclose(arc_coefficients(t2), want, rtol=1e-12)
    lo, hi = arc_coefficient_slopes(0.1 * (1 - 1e-12)), arc_coefficient_slopes(0.1 * (1 + 1e-12))
    np.testing.assert_allclose(lo, hi, rtol=1e-13)
    h = 1e-6  # the slopes are the derivatives in t^2
    for t2 in (0.003, 0.5, 2.0):
        a1, b1, _ = arc_coefficients(t2 + h)
        a0, b0, _ = arc_coefficients(t2 - h)
        np.testing.assert_allclose(
            arc_coefficient_slopes(t2), [(a1 - a0) / (2 * h), (b1 - b0) / (2 * h)], rtol=1e-7
        )


def test_the_frame_is_a_rotation_tangent_to_the_backbone_and_twist_free():
    k = curvature_vector(1.2, 0.9)
    s, h = 1.7, 1e-6
    frame = arc_frame(s, k)
    np.testing.assert_allclose(frame.T @ frame, np.eye(3), atol=1e-14)
    assert np.linalg.det(frame) == pytest.approx(1.0)
    tangent = (arc_points(s + h, k) - arc_points(s - h, k)) / (2 * h)
    np.testing.assert_allclose(tangent, frame[:, 0], atol=1e-9)
    dframe = (arc_frame(s + h, k) - arc_frame(s - h, k)) / (2 * h)
    assert abs(dframe[:, 1] @ frame[:, 2]) < 1e-9  # Bishop: n1' has no n2 part
    np.testing.assert_allclose(dframe[:, 0], k[0] * frame[:, 1] + k[1] * frame[:, 2], atol=1e-8)


@pytest.mark.parametrize("n", [1, 4, 37])
def test_a_chain_of_equal_curvature_vectors_lies_on_the_free_arc_for_any_n(n):
    k = curvature_vector(1.3, 0.8)
    pts = chain_points(np.tile(k, (n, 1)), 3.0 / n)
    np.testing.assert_allclose(pts, arc_points(np.linspace(0.0, 3.0, n + 1), k), atol=1e-14)


def _helix(s: float, kappa: float, tau: float) -> np.ndarray:
    """The helix of curvature kappa and torsion tau from the origin, T = +x, N = +y, B = +z."""
    w = np.hypot(kappa, tau)
    along = tau**2 / w**2 * s + kappa**2 / w**3 * np.sin(w * s)
    return np.array(
        [along, kappa / w**2 * (1 - np.cos(w * s)), kappa * tau / w**2 * (s - np.sin(w * s) / w)]
    )


def test_the_chain_converges_to_a_helix_at_second_order():
    # A Bishop curvature vector turning at rate tau along s is a helix of torsion tau.
    kappa, tau, length = 1.2, 0.8, 4.0
    errors = []
    for n in (10, 20, 40, 80):
        mid = (np.arange(n) + 0.5) * length / n
        kvecs = curvature_vector(kappa, tau * mid)
        errors.append(
            np.linalg.norm(chain_points(kvecs, length / n)[-1] - _helix(length, kappa, tau))
        )
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert errors[-1] < 2e-3
    np.testing.assert_allclose(ratios, 4.0, rtol=0.05)


def test_a_planar_chain_is_the_planar_packages_chain():
    rng = np.random.default_rng(3)
    kappas, deltas = rng.normal(size=9), rng.uniform(0.05, 0.3, 9)
    pts = chain_points(np.stack([kappas, np.zeros(9)], axis=1), deltas)
    np.testing.assert_allclose(pts[:, :2], segment_ends(kappas, deltas)[0], atol=1e-14)
    assert np.all(pts[:, 2] == 0.0)


def test_the_chain_jacobian_matches_finite_differences_near_and_far_from_zero_curvature():
    rng = np.random.default_rng(7)
    n = 8
    kvecs = rng.normal(size=(n, 2))
    kvecs[2] = 0.0
    kvecs[5] = [3e-5, -1e-5]
    deltas = rng.uniform(0.1, 0.5, n)
    base = BasePose3D(0.2, -0.1, 0.3, heading=(0.3, 0.5, 0.8))
    args = (deltas, base.position, base.rotation)
    pts, jac = chain_jacobian(kvecs, *args)
    np.testing.assert_allclose(pts, chain_points(kvecs, *args), atol=1e-15)
    x, h = kvecs.ravel(), 1e-6
    num = np.empty_like(jac)
    for v in range(2 * n):
        e = np.zeros(2 * n)
        e[v] = h
        num[:, :, v] = (chain_points(x + e, *args) - chain_points(x - e, *args)) / (2 * h)
    np.testing.assert_allclose(jac, num, atol=1e-8)
    assert np.all(jac[0] == 0.0) and np.all(jac[3][:, 6:] == 0.0)  # only arcs before an end


def test_the_backbone_passes_through_the_segment_ends_and_the_base_pose_moves_it():
    rng = np.random.default_rng(1)
    kvecs, deltas = rng.normal(size=(5, 2)), np.full(5, 0.3)
    ends, frames = chain_frames(kvecs, deltas)
    at_ends = chain_backbone(np.arange(5) * 0.3, kvecs, deltas)
    np.testing.assert_allclose(at_ends, ends[:5], atol=1e-14)
    np.testing.assert_allclose(chain_backbone([1.5], kvecs, deltas)[0], ends[5], atol=1e-14)
    base = BasePose3D(1.0, 2.0, -0.5, heading=(0.0, 1.0, 1.0))
    moved = chain_points(kvecs, deltas, base.position, base.rotation)
    np.testing.assert_allclose(moved, base.position + ends @ base.rotation.T, atol=1e-14)
    for f in frames:
        np.testing.assert_allclose(f.T @ f, np.eye(3), atol=1e-13)
