import numpy as np
import pytest

from vine_mujoco.reference.kinematics import (
    arc_cos_term,
    arc_sin_term,
    planar_backbone,
    planar_heading,
    planar_inverse,
    planar_tip,
    pose,
)


def test_straight_vine_at_zero_curvature_lies_on_x_axis():
    np.testing.assert_allclose(planar_tip(2.5, 0.0), [2.5, 0.0], atol=0)
    np.testing.assert_allclose(pose(2.5, 0.0)[:3, 3], [0.0, 0.0, 2.5], atol=0)


def test_quarter_circle_ends_at_radius_offsets():
    # s = pi/2, kappa = 1: a quarter of the unit circle centred at (0, 1).
    np.testing.assert_allclose(planar_tip(np.pi / 2, 1.0), [1.0, 1.0], atol=1e-15)
    np.testing.assert_allclose(planar_tip(np.pi / 2, -1.0), [1.0, -1.0], atol=1e-15)
    assert planar_heading(np.pi / 2, 1.0) == pytest.approx(np.pi / 2)


def test_small_curvature_limit_keeps_full_accuracy():
    s = 3.0
    for k in (1e-4, 1e-8, 1e-12, -1e-9):
        # Series of sin(ks)/k and (1 - cos ks)/k to second order in k.
        np.testing.assert_allclose(arc_sin_term(s, k), s - k**2 * s**3 / 6, rtol=1e-14)
        np.testing.assert_allclose(arc_cos_term(s, k), k * s**2 / 2 - k**3 * s**4 / 24, rtol=1e-12)


def test_pose_is_rigid_and_matches_eq2_for_any_bending_plane():
    rng = np.random.default_rng(3)
    for _ in range(20):
        s, k, phi = rng.uniform(0.1, 5), rng.uniform(-2, 2), rng.uniform(-np.pi, np.pi)
        t = pose(s, k, phi)
        r = t[:3, :3]
        np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
        assert np.linalg.det(r) == pytest.approx(1.0)
        # Eq. 2 of the paper.
        expect = [
            np.cos(phi) * (np.cos(k * s) - 1) / k,
            np.sin(phi) * (np.cos(k * s) - 1) / k,
            np.sin(k * s) / k,
        ]
        np.testing.assert_allclose(t[:3, 3], expect, atol=1e-12)
        # The tip's z axis is the backbone tangent: the derivative of the position in s.
        h = 1e-6
        tangent = (pose(s + h, k, phi)[:3, 3] - pose(s - h, k, phi)[:3, 3]) / (2 * h)
        np.testing.assert_allclose(tangent, r[:, 2], atol=1e-8)


def test_planar_frame_is_the_papers_frame_renamed():
    # x_ours = z_paper, y_ours = -x_paper at phi = 0.
    for s, k in [(1.0, 0.3), (4.0, -1.1), (2.0, 0.0)]:
        p = pose(s, k, 0.0)[:3, 3]
        np.testing.assert_allclose(planar_tip(s, k), [p[2], -p[0]], atol=1e-14)
        assert p[1] == 0.0


def test_backbone_points_are_on_the_circle():
    pts = planar_backbone(3.0, 0.8, 40)
    assert pts.shape == (41, 2)
    np.testing.assert_allclose(np.linalg.norm(pts - [0.0, 1 / 0.8], axis=1), 1 / 0.8, atol=1e-13)


@pytest.mark.parametrize("goal", [(1.0, 3.0), (3.0, 1.0), (2.0, 0.0), (0.5, -2.0), (-1.0, 2.0)])
def test_planar_inverse_round_trips(goal):
    s, k = planar_inverse(*goal)
    np.testing.assert_allclose(planar_tip(s, k), goal, atol=1e-12)
    assert s > 0


def test_planar_inverse_of_paper_goal():
    s, k = planar_inverse(1.0, 3.0)
    assert k == pytest.approx(0.6)
    assert s == pytest.approx((np.pi - np.arcsin(0.6)) / 0.6)


def test_planar_inverse_rejects_points_behind_the_base_and_nan():
    with pytest.raises(ValueError, match="behind the base"):
        planar_inverse(-1.0, 0.0)
    with pytest.raises(ValueError, match="finite"):
        planar_inverse(float("nan"), 1.0)
    assert planar_inverse(0.0, 0.0) == (0.0, 0.0)
