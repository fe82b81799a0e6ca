"""The compiled tunnelling check of the 3D settle against the numpy distances."""

import numpy as np

from vine_mujoco.config.obstacles3d import Box, Cylinder, Sphere
from vine_mujoco.core.geometry3d import pack_obstacles, path_clearances, signed_distances
from vine_mujoco.physics.depths3d import new_depths

OBSTACLES = (
    Cylinder(1.0, 2.0, -1.0, 1.0, 2.0, 1.0, 0.5),
    Cylinder(0.0, 0.0, 0.0, 1.0, 1.0, 0.5, 0.2),
    Sphere(0.3, -0.5, 0.2, 0.4),
    Box(2.0, 0.0, 0.1, 0.3, 0.4, 0.5, 0.7),
)
RR = 0.05


def _numpy_depths(p0, c0, p1):
    """The rule in numpy: every path measured (no Lipschitz bound)."""
    end = signed_distances(p1, pack_obstacles(OBSTACLES)) - RR
    path = path_clearances(p0, p1, OBSTACLES) - RR
    return np.min(np.where(c0 < 0.0, end - c0, path), axis=0)


def test_new_depths_are_the_numpy_paths_wherever_a_path_goes_in():
    rng = np.random.default_rng(3)
    rows = pack_obstacles(OBSTACLES)
    inside = 0
    for _ in range(200):
        p0 = rng.uniform([-0.5, -1.5, -0.8], [3.0, 3.0, 1.0], (50, 3))
        p1 = p0 + rng.normal(0.0, 0.1, (50, 3))
        c0 = signed_distances(p0, rows) - RR
        got = new_depths(p0, c0, p1, rows, RR)
        want = _numpy_depths(p0, c0, p1)
        into = want < 0.0
        inside += int(into.sum())
        np.testing.assert_array_equal(got < 0.0, into)
        np.testing.assert_allclose(got[into], want[into], rtol=0, atol=1e-12)
        assert np.all(got[~into] >= 0.0)
    assert inside > 500  # paths into the zones were compared


def test_a_path_through_a_sphere_between_clear_ends_is_caught():
    ball = (Sphere(0.0, 0.0, 0.0, 0.2),)
    rows = pack_obstacles(ball)
    p0, p1 = np.array([[-1.0, 0.01, 0.0]]), np.array([[1.0, 0.01, 0.0]])
    c0 = signed_distances(p0, rows) - RR
    assert new_depths(p0, c0, p1, rows, RR)[0] == np.float64(0.01 - 0.2 - RR)
