"""A recorded backbone against a simulated one: distances from points to a polyline.

Plain geometry on polylines in one frame and one unit (a replay uses the trial's):
:func:`polyline_distances`, from each point to a polyline. (Chords through obstacles:
:func:`vine_mujoco.core.zones.chord_crossings`, the one test the replay and the stress
test share.)
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def _as_points(name: str, points: NDArray[np.float64], least: int) -> NDArray[np.float64]:
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) < least:
        raise ValueError(f"{name} must have shape (n, 2) with n >= {least}, got {p.shape}")
    return p


def polyline_distances(
    points: NDArray[np.float64], polyline: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The distance from each of ``points`` (n, 2) to the polyline ``polyline`` (m, 2).

    The polyline is the chords between successive points (m >= 2; a chord of length 0
    counts as its point).

    Returns:
        Shape (n,), in the points' unit.

    Raises:
        ValueError: For arrays of another shape.
    """
    p = _as_points("points", points, 1)
    q = _as_points("polyline", polyline, 2)
    a, d = q[:-1], np.diff(q, axis=0)  # chords a + u d, u in [0, 1]
    dd = np.einsum("ij,ij->i", d, d)
    rel = p[:, None, :] - a[None, :, :]  # (n, m - 1, 2)
    u = np.einsum("nmk,mk->nm", rel, d) / np.where(dd > 0.0, dd, 1.0)
    u = np.clip(u, 0.0, 1.0)
    gap = rel - u[..., None] * d[None, :, :]
    return np.sqrt(np.min(np.einsum("nmk,nmk->nm", gap, gap), axis=1))
