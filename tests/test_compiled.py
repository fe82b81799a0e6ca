"""Calling numba functions through their entry points (vine_mujoco.config.compiled)."""

import numpy as np
from numba import njit

from vine_mujoco.config.compiled import EntryPoints
from vine_mujoco.config.growth import nearest_foot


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


def test_the_observations_nearest_obstacle_call_matches_numba_dispatch():
    axes = np.array([[1.0, 2.0, 1.0, 2.0], [2.0, -1.0, 3.0, 1.0]])
    reach = np.array([0.55, 0.1])
    args = (0.3, -0.2, axes, reach)
    assert EntryPoints(nearest_foot).entry(None, args)(*args) == nearest_foot(*args)
