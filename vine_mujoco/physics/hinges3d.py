"""The spatial chain's two hinges per joint: rest angles and curvature vectors.

Joint ``i`` of the 3D MuJoCo vine (:mod:`vine_mujoco.physics.mjcf3d`) is two orthogonal
hinges at the start of segment ``i``: ``joint_i_1`` about the body's z axis (``n2``: it
bends the segment toward ``n1``, the ``k1`` component) and ``joint_i_2`` about its -y axis
(``-n1``: it bends toward ``n2``, ``k2``). Their rotation is ``Rz(a) R_-y(b)`` on even
segments and ``R_-y(b) Rz(a)`` on odd ones: a product of two hinges carries a twist of
``a b / 2`` about the body's axis (the frame is not the twist-free Bishop frame of
:mod:`vine_mujoco.reference.kinematics3d`), and the alternating order cancels it between
neighbours to second order.

Rest angles (:func:`rest_angles3d`). In the planar chain joint ``i`` rests at
``kappa_t w_i``, which lays every segment along the free arc's chord between its ends
(segments keep their lengths ``e_i``, so the ends lie off the arc by the chords' O(delta^2)
shortfall). In 3D the hinge angles that do so are found by walking the chain: each
segment heads along the free arc's chord (the arc of paper Eq. 2 in the plane of ``t`` and
``k1 n1 + k2 n2``, turned by ``kappa (s_i + e_i / 2)`` at its middle), expressed in the
frame the previous hinges leave; the free chain is then the planar one turned by ``phi``
about the heading. To first order they are ``(k1 w_i, k2 w_i)``, the planar rule per axis; the
difference is the target turned by the hinges' accumulated twist. With ``k2 = 0`` the
second hinges stay at 0 and the first are the planar ``kappa_t w_i``.

Curvature vectors (:func:`curvature_vectors`) are read from the backbone, independent of
the hinges: the turn between consecutive chords divided by the joint's Voronoi length,
its direction in a frame parallel-transported along the chords (a discrete Bishop frame).
On the free arc they are the target ``(k1, k2)`` exactly, for any segment lengths.
Lengths in m, curvatures in 1/m, angles in rad.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray


def k1_first(i: int) -> bool:
    """Whether segment ``i``'s ``k1`` hinge (``joint_i_1``) comes first in its body."""
    return i % 2 == 0


def hinge_rotation(a: float, b: float, first_k1: bool) -> NDArray[np.float64]:
    """The rotation (3, 3) of one joint: ``Rz(a) R_-y(b)``, or ``R_-y(b) Rz(a)``."""
    ca, sa, cb, sb = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
    rz = np.array([[ca, -sa, 0.0], [sa, ca, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cb, 0.0, -sb], [0.0, 1.0, 0.0], [sb, 0.0, cb]])
    return rz @ ry if first_k1 else ry @ rz


def free_chords(k: NDArray | tuple[float, float], edges: NDArray) -> NDArray[np.float64]:
    """Unit chord directions (n, 3) of the free arc's segments in the vine frame.

    The arc of target ``k = (k1, k2)`` from the base (origin, heading +x); segment ``i``
    spans ``[s_i, s_i + e_i]`` and its chord heads at ``kappa (s_i + e_i / 2)`` from +x
    toward ``(0, k1, k2) / kappa`` (+x for every chord where ``kappa = 0``).
    """
    k1, k2 = float(k[0]), float(k[1])
    kappa = math.hypot(k1, k2)
    edges = np.asarray(edges, dtype=float)
    mid = np.cumsum(edges) - 0.5 * edges
    turn = kappa * mid
    # sin(kappa s) / kappa without the division at kappa = 0 (s sinc)
    lateral = mid * np.sinc(turn / np.pi)
    return np.column_stack([np.cos(turn), lateral * k1, lateral * k2])


def chord_angles(chords: NDArray, rotation: NDArray | None = None) -> NDArray[np.float64]:
    """Hinge angles (n, 2), ``(joint_i_1, joint_i_2)``, that head segment ``i`` along ``chords[i]``.

    Args:
        chords: Unit directions (n, 3), base first, in the frame of ``rotation``.
        rotation: The base frame (3, 3; columns heading, ``n1``, ``n2``); default identity.

    The walk of the module docstring: each direction in the frame the hinges before it
    leave, then the two angles of :func:`hinge_rotation` that turn the x axis onto it
    (compiled).
    """
    rot = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
    return _walk(np.ascontiguousarray(chords, dtype=float), np.ascontiguousarray(rot))


@njit(cache=True)
def _walk(chords: NDArray, rot: NDArray) -> NDArray:
    """:func:`chord_angles` in compiled code (``rot`` is copied; no temporaries per joint)."""
    out = np.empty((chords.shape[0], 2))
    r = rot.copy()
    t = np.empty((3, 3))
    h = np.empty((3, 3))
    for i in range(chords.shape[0]):
        c = chords[i]
        u0 = r[0, 0] * c[0] + r[1, 0] * c[1] + r[2, 0] * c[2]  # rot.T @ chord
        u1 = r[0, 1] * c[0] + r[1, 1] * c[1] + r[2, 1] * c[2]
        u2 = r[0, 2] * c[0] + r[1, 2] * c[1] + r[2, 2] * c[2]
        first = i % 2 == 0  # k1_first(i)
        if first:  # Rz(a) R_-y(b) e_x = (cos a cos b, sin a cos b, sin b)
            b = math.asin(min(1.0, max(-1.0, u2)))
            a = math.atan2(u1, u0)
        else:  # R_-y(b) Rz(a) e_x = (cos b cos a, sin a, sin b cos a)
            a = math.asin(min(1.0, max(-1.0, u1)))
            b = math.atan2(u2, u0)
        out[i, 0], out[i, 1] = a, b
        ca, sa, cb, sb = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
        if first:  # Rz(a) @ R_-y(b)
            h[0, 0], h[0, 1], h[0, 2] = ca * cb, -sa, -ca * sb
            h[1, 0], h[1, 1], h[1, 2] = sa * cb, ca, -sa * sb
            h[2, 0], h[2, 1], h[2, 2] = sb, 0.0, cb
        else:  # R_-y(b) @ Rz(a)
            h[0, 0], h[0, 1], h[0, 2] = cb * ca, -cb * sa, -sb
            h[1, 0], h[1, 1], h[1, 2] = sa, ca, 0.0
            h[2, 0], h[2, 1], h[2, 2] = sb * ca, -sb * sa, cb
        for j in range(3):
            for k in range(3):
                t[j, k] = r[j, 0] * h[0, k] + r[j, 1] * h[1, k] + r[j, 2] * h[2, k]
        r[:, :] = t
    return out


def rest_angles3d(k: NDArray | tuple[float, float], edges: NDArray) -> NDArray[np.float64]:
    """Hinge angles (n, 2), ``(joint_i_1, joint_i_2)``, that lay the free arc of target ``k``.

    Every segment of the chain with these angles heads along the free arc's chord between
    its ends (to rounding), for any ``edges`` (the segment lengths, base first, m): the
    angles :func:`chord_angles` gives for :func:`free_chords` (compiled, in one call).
    """
    edges = np.ascontiguousarray(edges, dtype=float)
    return _rest(float(k[0]), float(k[1]), edges, _IDENTITY)


_IDENTITY = np.eye(3)
"""The vine frame of :func:`rest_angles3d`'s walk (read only)."""


@njit(cache=True)
def _rest(k1: float, k2: float, edges: NDArray, rot: NDArray) -> NDArray:
    """:func:`free_chords` then :func:`_walk`, compiled (the same operations, per element)."""
    kappa = math.hypot(k1, k2)
    n = edges.shape[0]
    chords = np.empty((n, 3))
    s = 0.0
    for i in range(n):
        s += edges[i]
        mid = s - 0.5 * edges[i]
        turn = kappa * mid
        x = turn / np.pi  # np.sinc(x): sin(pi x) / (pi x), x = 0 taken as 1e-20
        y = np.pi * (x if x != 0.0 else 1.0e-20)
        lateral = mid * (math.sin(y) / y)
        chords[i, 0], chords[i, 1], chords[i, 2] = math.cos(turn), lateral * k1, lateral * k2
    return _walk(chords, rot)


def curvature_vectors(points: NDArray, rotation: NDArray, weights: NDArray) -> NDArray[np.float64]:
    """The discrete Bishop curvature vectors (n, 2) of a backbone (1/m).

    Args:
        points: Segment ends (n + 1, 3), base first (m).
        rotation: The base frame (3, 3): columns heading ``t``, ``n1``, ``n2``.
        weights: Each joint's Voronoi length ``w_i`` (n,), > 0 (m).

    Joint ``i`` turns the heading (``t`` at the base, chord ``i - 1`` after it) onto
    chord ``i`` by the angle ``theta_i``; its vector is ``theta_i / w_i`` along the turn's
    direction in the transported ``(n1, n2)``, which then turn with the heading by the
    least rotation.
    """
    points = np.asarray(points, dtype=float)
    frame = np.asarray(rotation, dtype=float).copy()
    out = np.zeros((points.shape[0] - 1, 2))
    for i in range(out.shape[0]):
        chord = points[i + 1] - points[i]
        chord = chord / np.linalg.norm(chord)
        t = frame[:, 0]
        across = np.array([chord @ frame[:, 1], chord @ frame[:, 2]])
        side = math.hypot(across[0], across[1])
        theta = math.atan2(side, float(chord @ t))
        if side > 0.0:
            out[i] = theta / weights[i] * across / side
            axis = np.cross(t, chord) / side  # the least rotation t -> chord (Rodrigues)
            c, s = math.cos(theta), math.sin(theta)
            for j in (1, 2):
                v = frame[:, j]
                frame[:, j] = v * c + np.cross(axis, v) * s + axis * (axis @ v) * (1.0 - c)
        frame[:, 0] = chord
    return out


__all__ = [
    "chord_angles",
    "curvature_vectors",
    "free_chords",
    "hinge_rotation",
    "k1_first",
    "rest_angles3d",
]
