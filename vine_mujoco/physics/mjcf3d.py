"""The spatial vine as MJCF, generated with ``mujoco.MjSpec`` on the hand-written base scene.

The 3D counterpart of :mod:`vine_mujoco.physics.mjcf`. Elements, by name (``i = 0`` at
the base, ``k`` the obstacle's index in the scene):

* ``segment_i``: body and capsule (visual, radius ``r_r``), children of ``base`` (placed
  and turned by the :class:`~vine_mujoco.config.obstacles3d.BasePose3D`);
* ``joint_i_1`` (about the body's z axis: bends toward ``n1``, curvature ``k1``) and
  ``joint_i_2`` (about -y: bends toward ``n2``, ``k2``), both at the segment's start; their
  order in the body alternates (:func:`vine_mujoco.physics.hinges3d.k1_first`); there is
  no twist hinge (torsion is locked);
* ``bend1_i`` and ``bend2_i``: fixed tendons between neighbouring joints, one per axis;
* ``contact_i``: the collision sphere (radius ``r_r``) at segment ``i``'s end, and
  ``contact_i_j`` inside its chord for segments longer than ``1.8 r_r``
  (:func:`vine_mujoco.core.zones.chord_points`): paper Eq. 4 at segment ends;
* with self-contact (``self_contact=True``), the capsules ``segment_i`` collide with each
  other (collision bit :data:`~vine_mujoco.physics.mjcf.SELF_BIT`, which no obstacle has),
  except a segment's with its parent's and child's (MuJoCo's own filter) and with the
  segment two along (``exclude`` elements ``exclude_i_j``, ``j = i + 2``): segments
  :data:`~vine_mujoco.core.zones.SELF_SKIP` or more apart keep their axes ``2 r_r`` apart;
* ``tip``: body and site at the free end;
* ``obstacle_k``: a sphere (``Sphere``), a capsule ``fromto`` its axis (``Cylinder``, round
  ends) or a box turned by its yaw about +z (``Box``), and ``obstacle_k_visual``.

Discretisation: the planar chain's, per axis
(:func:`vine_mujoco.physics.chain.chain_parameters`): joint springs ``K_i = 2 gamma1 /
w_i`` on both hinges, tendons of stiffness ``2 gamma2 / e_i`` on ``q_{i+1} / w_{i+1} - q_i
/ w_i`` per axis (paper Eq. 3 with the curvature vector), the armatures that make a
substep from rest a Newton step (:func:`~vine_mujoco.physics.chain.settling_armature`).
The rest angles and the tendons' rest lengths follow the target curvature vector
(:func:`~vine_mujoco.physics.hinges3d.rest_angles3d`), written at run time by
:class:`~vine_mujoco.physics.sim3d.VineSim3D`, as are the
segment lengths of a growing vine (the pool is compiled at full length, inactive segments
are switched off). Physical parameters sit in the base scene's default classes
(``segment``, ``obstacle``, ``obstacle_visual``). MuJoCo's gravity is off (the vine's
weight, when :class:`~vine_mujoco.physics.sim3d.VineSim3D` is asked for it, is an applied
force).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import SimConfig, VineConfig
from vine_mujoco.config.obstacles3d import BasePose3D, Box, Cylinder, SceneObstacle3D, Sphere
from vine_mujoco.core.zones import SELF_SKIP, chord_points
from vine_mujoco.physics.chain import chain_parameters, settling_armature
from vine_mujoco.physics.hinges3d import k1_first
from vine_mujoco.physics.mjcf import SELF_BIT, add_segment_capsule, base_xml

HINGE_AXES = {1: (0.0, 0.0, 1.0), 2: (0.0, -1.0, 0.0)}
"""Axis of ``joint_i_1`` (bends toward the body's y, ``n1``) and ``joint_i_2`` (toward z)."""


def _quat_of(rotation: np.ndarray) -> list[float]:
    """Unit quaternion (w, x, y, z) of a rotation matrix."""
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(rotation, dtype=float).ravel())
    return quat.tolist()


def _add_obstacle(
    spec: mujoco.MjSpec,
    obs_default: mujoco.MjsDefault,
    vis_default: mujoco.MjsDefault,
    ob: SceneObstacle3D,
    k: int,
) -> None:
    """Add ``obstacle_k`` (collision, exact MuJoCo colliders) and ``obstacle_k_visual``."""
    body = spec.worldbody.add_body(name=f"obstacle_{k}")
    if isinstance(ob, Sphere):
        shape = {
            "type": mujoco.mjtGeom.mjGEOM_SPHERE,
            "pos": [ob.x, ob.y, ob.z],
            "size": [ob.r, 0.0, 0.0],
        }
    elif isinstance(ob, Cylinder):
        shape = {
            "type": mujoco.mjtGeom.mjGEOM_CAPSULE,
            "fromto": list(ob.axis),
            "size": [ob.r, 0, 0],
        }
    elif isinstance(ob, Box):
        half = 0.5 * ob.yaw
        shape = {
            "type": mujoco.mjtGeom.mjGEOM_BOX,
            "pos": list(ob.center),
            "size": list(ob.half),
            "quat": [math.cos(half), 0.0, 0.0, math.sin(half)],
        }
    else:  # as_obstacles3d admits nothing else
        raise ValueError(f"obstacles[{k}] must be a Sphere, a Cylinder or a Box, got {ob!r}")
    body.add_geom(name=f"obstacle_{k}", default=obs_default, **shape)
    body.add_geom(name=f"obstacle_{k}_visual", default=vis_default, **shape)


def match_planar_softness(model: mujoco.MjModel, bodies: NDArray[np.int64]) -> None:
    """Halve the compiled translational ``body_invweight0`` of the segment ``bodies``.

    A contact's regularisation is ``R = (1 - d) / d`` times MuJoCo's diagonal estimate of
    its inverse inertia, from ``body_invweight0``: an average over the three directions. A
    body of the spatial chain moves in two of them, the planar chain's in one, so the
    estimate is twice the planar one (exactly 2 for every segment, measured), and a resting
    contact, which sits ``R f h^2`` deep under a force ``f``, would sit twice as deep. (The
    impedance ``d`` cannot make up for it: MuJoCo caps it at 0.9999, the base scene's.)
    Halving the estimate gives the planar ``R``: the same depths.
    """
    model.body_invweight0[bodies, 0] *= 0.5


def build_spec3d(
    vine: VineConfig,
    obstacles: tuple[SceneObstacle3D, ...] = (),
    sim: SimConfig | None = None,
    base: BasePose3D | None = None,
    n_pool: int | None = None,
    length: float | None = None,
    self_contact: bool = False,
) -> mujoco.MjSpec:
    """Build the MjSpec of the spatial vine's pool (every segment at full length, straight).

    Args:
        vine: Physical parameters; the pool holds ``vine.max_segments`` segments.
        obstacles: Spheres, cylinders and boxes, in the world frame (checked by the caller,
            :func:`~vine_mujoco.config.obstacles3d.check_obstacles3d`).
        sim: Numerical settings (timestep, segment mass).
        base: Where the base stands and heads (default the origin, heading +x).
        n_pool: Pool size (segments), in ``[1, vine.max_segments]``; default all.
        length: The chain length (m) whose stiffnesses, armatures and tendon coefficients
            the spec carries (:func:`~vine_mujoco.physics.chain.chain_parameters`); default
            every pool segment at full length. The segment placements stay full either way.
        self_contact: The capsules collide with each other (bit ``SELF_BIT``), but for
            segments fewer than ``SELF_SKIP`` apart (the module docstring).

    Returns:
        The spec; compile it with ``spec.compile()``.

    Raises:
        ValueError: If ``n_pool`` is out of range.
    """
    sim = sim if sim is not None else SimConfig()
    base = base if base is not None else BasePose3D()
    n_pool = vine.max_segments if n_pool is None else int(n_pool)
    if not 1 <= n_pool <= vine.max_segments:
        raise ValueError(f"n_pool must be in [1, {vine.max_segments}], got {n_pool}")
    spec = mujoco.MjSpec.from_string(base_xml())
    spec.compiler.degree = False
    spec.option.timestep = sim.timestep
    # Every substep starts from rest; a contact time constant of h (below MuJoCo's
    # "refsafe" floor of 2 h) removes a penetration in one substep (as in 2D).
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_REFSAFE
    # The chain's mass matrix is dense (every hinge carries the rest of the chain), so
    # the Newton solver's Hessian is too: its dense factorisation skips the sparse one's
    # symbolic pass at every step (about 10% of a 126-hinge substep in contact).
    spec.option.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
    # Compiled with every pool segment active, so that the compile-time constants (the
    # contacts' regularisation) see a working chain's armature; VineSim3D writes the rest.
    full = vine.segment_length * n_pool
    params = chain_parameters(full if length is None else length, 0.0, vine, n_pool)
    joint_armature, tendon_armature = settling_armature(params, sim)
    seg_default = spec.find_default("segment")
    obs_default = spec.find_default("obstacle")
    vis_default = spec.find_default("obstacle_visual")
    seg_default.geom.size = [vine.robot_radius, 0.5 * vine.segment_length, 0.0]
    seg_default.joint.armature = sim.segment_mass
    solref = [sim.timestep, 1.0]
    seg_default.geom.solref = solref
    obs_default.geom.solref = solref
    inner = chord_points(vine.segment_length, vine.robot_radius)

    base_body = spec.body("base")
    base_body.pos = base.position.tolist()
    base_body.quat = _quat_of(base.rotation)
    half = 0.5 * vine.segment_length
    parent = base_body
    for i in range(n_pool):
        body = parent.add_body(name=f"segment_{i}", pos=[0.0 if i == 0 else 2 * half, 0, 0])
        body.explicitinertial = True
        body.mass = sim.segment_mass
        body.ipos = [0.0, 0.0, 0.0]
        body.inertia = [sim.segment_mass] * 3
        order = (1, 2) if k1_first(i) else (2, 1)
        for axis in order:
            body.add_joint(
                name=f"joint_{i}_{axis}",
                default=seg_default,
                axis=list(HINGE_AXES[axis]),
                stiffness=[params.joint_stiffness[i], 0.0, 0.0],
                armature=joint_armature[i],
            )
        capsule = add_segment_capsule(body, seg_default, i, half, vine.robot_radius)
        capsule.contype = SELF_BIT if self_contact else 0
        capsule.conaffinity = SELF_BIT if self_contact else 0
        for j in range(inner + 1):  # the end's sphere, then the chord points'
            name = f"contact_{i}" if j == 0 else f"contact_{i}_{j}"
            frac = 1.0 if j == 0 else j / (inner + 1)
            body.add_geom(
                name=name,
                default=seg_default,
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                pos=[2.0 * half * frac, 0.0, 0.0],
                size=[vine.robot_radius, 0.0, 0.0],
                group=3,
            )
        parent = body
    tip = parent.add_body(name="tip", pos=[2 * half, 0.0, 0.0])
    tip.add_site(name="tip", size=[0.5 * vine.robot_radius, 0, 0], rgba=[1, 1, 0, 1])

    for i in range(n_pool - 1):
        for axis in (1, 2):
            tendon = spec.add_tendon(
                name=f"bend{axis}_{i}",
                stiffness=[params.tendon_stiffness[i], 0.0, 0.0],
                springlength=[0.0, 0.0],
                armature=tendon_armature[i],
            )
            tendon.wrap_joint(f"joint_{i}_{axis}", params.tendon_coef[i, 0])
            tendon.wrap_joint(f"joint_{i + 1}_{axis}", params.tendon_coef[i, 1])

    if self_contact:  # parent and child are MuJoCo's own filter; SELF_SKIP = 3
        for i in range(n_pool):
            for j in range(i + 2, min(i + SELF_SKIP, n_pool)):
                spec.add_exclude(
                    name=f"exclude_{i}_{j}", bodyname1=f"segment_{i}", bodyname2=f"segment_{j}"
                )
    for k, ob in enumerate(obstacles):
        _add_obstacle(spec, obs_default, vis_default, ob, k)
    return spec


__all__ = ["HINGE_AXES", "build_spec3d", "match_planar_softness"]
