"""The per-segment constants of the MuJoCo chain for one length and target curvature.

The discretisation :mod:`vine_mujoco.physics.mjcf` describes: segment ``i`` of length
``e_i``, joint ``i`` at its start owning the Voronoi length ``w_i``, joint springs
``K_i = 2 gamma1 / w_i`` with rest angles ``kappa_t w_i``, bending tendons of stiffness
``2 gamma2 / e_i`` (paper Eq. 3 in its continuum form), and the armatures that make a
substep from rest a Newton step. Lengths in m, stiffnesses in N m / rad.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import SimConfig, VineConfig, edge_lengths

# Stiffness that holds an inactive (zero-length) joint at 0; it does no work on the shape.
_LOCK_STIFFNESS_FACTOR = 1.0


@dataclass(frozen=True)
class ChainParameters:
    """Per-segment model constants of the whole pool for one length and target curvature.

    All arrays have one entry per pool segment (tendon arrays one less).
    """

    active: NDArray[np.bool_]
    """Whether each pool segment is part of the vine."""
    edges: NDArray[np.float64]
    """Segment length e_i (m); 0 for inactive segments."""
    offsets: NDArray[np.float64]
    """x offset of segment i's origin in its parent's frame (m)."""
    tip_offset: float
    """x offset of the ``tip`` body in the last pool segment's frame (m)."""
    weights: NDArray[np.float64]
    """Voronoi length w_i of joint i (m); 0 for inactive joints."""
    joint_stiffness: NDArray[np.float64]
    """Joint spring stiffness K_i = 2 gamma1 / w_i (N m / rad)."""
    joint_springref: NDArray[np.float64]
    """Joint rest angle kappa_t w_i (rad)."""
    tendon_stiffness: NDArray[np.float64]
    """Bending tendon stiffness 2 gamma2 / e_i; 0 where either joint is inactive."""
    tendon_coef: NDArray[np.float64]
    """Tendon coefficients (on joint i, on joint i+1): (-1/w_i, 1/w_{i+1})."""


def chain_parameters(
    length: float, kappa_target: float, vine: VineConfig, n_pool: int | None = None
) -> ChainParameters:
    """The per-segment constants of a vine of ``length`` with target curvature ``kappa_target``.

    Args:
        length: Vine length (m), at most ``vine.max_length`` (to 1e-9).
        kappa_target: Target curvature kappa_t (1/m).
        vine: Physical parameters.
        n_pool: Pool size; default ``vine.max_segments``.

    Raises:
        ValueError: If the length does not fit in the pool.
    """
    n_pool = vine.max_segments if n_pool is None else n_pool
    edges_active = edge_lengths(length, vine.segment_length)
    n = edges_active.size
    if n > n_pool:
        raise ValueError(f"length must be <= max_length = {vine.max_length} m, got {length} m")
    edges = np.zeros(n_pool)
    edges[:n] = edges_active
    active = np.arange(n_pool) < n
    offsets = np.zeros(n_pool)
    offsets[1:] = edges[:-1]  # inactive segment n sits at the tip, later ones collapse onto it
    tip_offset = float(edges[-1]) if n == n_pool else 0.0
    weights = np.zeros(n_pool)
    weights[0] = 0.5 * edges[0]
    weights[1:n] = 0.5 * (edges[: n - 1] + edges[1:n])
    lock = _LOCK_STIFFNESS_FACTOR * 2.0 * vine.gamma1 / vine.segment_length
    joint_stiffness = np.full(n_pool, lock)
    joint_stiffness[:n] = 2.0 * vine.gamma1 / weights[:n]
    joint_springref = np.where(active, kappa_target * weights, 0.0)
    tendon_stiffness = np.zeros(n_pool - 1)
    tendon_coef = np.zeros((n_pool - 1, 2))
    if n >= 2:
        tendon_stiffness[: n - 1] = 2.0 * vine.gamma2 / edges[: n - 1]
        tendon_coef[: n - 1, 0] = -1.0 / weights[: n - 1]
        tendon_coef[: n - 1, 1] = 1.0 / weights[1:n]
    return ChainParameters(
        active=active,
        edges=edges,
        offsets=offsets,
        tip_offset=tip_offset,
        weights=weights,
        joint_stiffness=joint_stiffness,
        joint_springref=joint_springref,
        tendon_stiffness=tendon_stiffness,
        tendon_coef=tendon_coef,
    )


def settling_armature(
    params: ChainParameters, sim: SimConfig
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Armature of every joint and bending tendon: ``segment_mass + h^2 K`` and ``h^2 K``.

    It makes the mass matrix the settling metric ``M + h^2 K``, which turns an Euler step
    from rest into a Newton step on the strain energy (paper Eq. 3; see
    :mod:`vine_mujoco.physics.settling`). It must be in the model when it is compiled: the
    contacts' regularisation comes from the compile-time mass matrix.
    """
    h2 = sim.timestep**2
    return sim.segment_mass + h2 * params.joint_stiffness, h2 * params.tendon_stiffness


def rest_angles(params: ChainParameters) -> NDArray[np.float64]:
    """Joint angles of the free vine: every joint at its rest angle."""
    return params.joint_springref.copy()


def kink_split(params: ChainParameters) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """With wrinkling (``VineConfig.kink_radius``): the joints' and the actuators' stiffness.

    An active joint's spring ``K_i`` moves to its actuator ``kink_i`` (which caps its
    moment), so the joint keeps no stiffness; an inactive joint keeps its lock stiffness
    and its actuator none. Returns ``(joint stiffness, actuator stiffness)``.
    """
    k = params.joint_stiffness
    return np.where(params.active, 0.0, k), np.where(params.active, k, 0.0)


def tension_armature(params: ChainParameters, sim: SimConfig, tension: float) -> NDArray:
    """Armature of the heading tendons ``head_i``: ``h^2 T e_i`` (0 for inactive segments)."""
    return sim.timestep**2 * tension * params.edges
