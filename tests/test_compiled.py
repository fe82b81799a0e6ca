"""Calling numba functions through their entry points (vine_mujoco.core.compiled)."""

import numpy as np
from numba import njit

from vine_mujoco.core.compiled import EntryPoints
from vine_mujoco.core.geometry import nearest_foot


@njit(cache=False)
def _weighted(a, w, x):
    return (a * w).sum() + x


def test_an_entry_point_gives_the_dispatchers_numbers_and_is_kept_per_key():
    rng = np.random.default_rng(0)
    a, w = rng.normal(size=7), rng.normal(size=7)
    entries = EntryPoints(_weighted)
    call = entries.entry("arrays", (a, w, 0.5))
    assert call(a, w, 0.5) == _weighted(a, w, 0.5)
    assert entries.entry("arrays", ()) is call  # typed once per key
    b = rng.normal(size=(3, 2))  # another key: other types, its own entry
    other = entries.entry("matrices", (b, b, 1.0))
    assert other is not call and other(b, b, 1.0) == _weighted(b, b, 1.0)


def test_the_compiled_paper_observation_is_numpys_float32_of_its_values():
    """The env's observation in one call: the same float32s as numpy's cast, the nearest
    zone's foot (a circle's centre exactly), and (0, 0) without obstacles."""
    from vine_mujoco.config.obstacles import Obstacle
    from vine_mujoco.core.zones import safe_zones
    from vine_mujoco.envs.observations import _paper_observation

    obstacles = (Obstacle(1.0, 2.0, 0.5),)
    rng = np.random.default_rng(1)
    for zones, pick in ((safe_zones(obstacles, 0.05), 1), (safe_zones((), 0.05), 0)):
        for _ in range(50):
            s, kappa, ds, dk, xg, yg, x, y, d = rng.normal(size=9).tolist()
            got = _paper_observation(s, kappa, ds, dk, xg, yg, x, y, *zones, d)
            xo, yo = (1.0, 2.0) if pick else (0.0, 0.0)
            want = np.array((s, kappa, ds, dk, xg, yg, xo, yo, d), dtype=np.float32)
            assert got.dtype == np.float32 and got.tobytes() == want.tobytes()
    axes, reach = np.array([[1.0, 2.0, 1.0, 2.0], [2.0, -1.0, 3.0, 1.0]]), np.array([0.55, 0.1])
    got = _paper_observation(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.9, -0.2, axes, reach, 0.0)
    assert got[6:8].tolist() == np.float32(nearest_foot(2.9, -0.2, axes, reach)).tolist()
