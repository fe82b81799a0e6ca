"""The vine as MJCF, generated with ``mujoco.MjSpec`` on the hand-written base scene.

The vine is a serial chain of capsule segments on z-hinges (``segment_i`` bodies and
geoms, ``joint_i`` hinges, ``i = 0`` at the base), with a fixed tendon ``bend_i``
between neighbouring joints, a ``tip`` body/site at the free end (with body tension,
``VineConfig.tension_length``, also heading tendons ``head_i`` and an actuator
``tension`` on the tip site: :func:`_add_tension`; with wrinkling,
``VineConfig.kink_radius``, an actuator ``kink_i`` on every joint: :func:`_add_kinks`)
and obstacles
``obstacle_k`` (collision capsule) with ``obstacle_k_visual`` (cylinder), and walls
``wall_k`` (a capsule lying in the vine's plane, with ``wall_k_visual``); k is the
entry's index in the scene's obstacle list.

Discretisation (per-segment constants from the continuum ones and segment lengths).
Segment ``i`` has length ``e_i`` (all ``delta`` but the tip's, which may be shorter).
Joint ``i`` sits at the start of segment ``i`` and owns the Voronoi length
``w_0 = e_0 / 2`` (the clamped base) and ``w_i = (e_{i-1} + e_i) / 2``. Its discrete
curvature is ``kappa_i = q_i / w_i``, so the strain energy (paper Eq. 3 in the
continuum form of :class:`vine_mujoco.config.VineConfig`) is

    sum_i gamma1 w_i (kappa_i - kappa_t)^2  +  sum_i gamma2 / e_i (kappa_{i+1} - kappa_i)^2

i.e. joint springs ``K_i = 2 gamma1 / w_i`` with ``springref = kappa_t w_i`` and fixed
tendons ``q_{i+1} / w_{i+1} - q_i / w_i`` with stiffness ``2 gamma2 / e_i`` and
``springlength 0``. With no obstacle every joint sits at its rest angle: the base
chord leaves at half a rest angle (the chord-tangent angle) and every segment end lies
on the constant-curvature arc, up to the O(delta^2) chord sagitta.

Growth uses a preallocated pool of up to ``VineConfig.max_segments`` segments
(:mod:`vine_mujoco.physics.stage`; growth writes into the compiled model, it never
recompiles): inactive segments have zero length, sit at the tip, carry no spring energy
and do not collide.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import SceneObstacle, SimConfig, VineConfig
from vine_mujoco.config.obstacles import Wall
from vine_mujoco.config.outputs import write_text
from vine_mujoco.config.physical import check_contact
from vine_mujoco.core.zones import SELF_SKIP, chord_points
from vine_mujoco.physics.chain import (
    ChainParameters,
    chain_parameters,
    kink_split,
    rest_angles,
    settling_armature,
    tension_armature,
)

__all__ = [  # the chain's constants live in vine_mujoco.physics.chain; here too, as before
    "ChainParameters",
    "build_spec",
    "chain_parameters",
    "export_model",
    "rest_angles",
    "settling_armature",
    "tension_armature",
]

_OBSTACLE_HALF_HEIGHT = 0.3
SELF_BIT = 4
"""Collision bit of the contact spheres' self-contact (segments: 1 / 2, obstacles: 2 / 1)."""
"""Collision geometry of the segments; the names match the reference's constraint forms."""
# MuJoCo rejects zero-size capsules; an exported inactive segment is this short.
_MIN_HALF_LENGTH = 1e-6


def base_xml() -> str:
    """The hand-written base scene (``vine_mujoco/physics/assets/base.xml``)."""
    return resources.files("vine_mujoco.physics").joinpath("assets/base.xml").read_text()


def _capsule_quat() -> list[float]:
    """Quaternion turning a capsule's z axis onto the segment's x axis."""
    return [np.cos(np.pi / 4), 0.0, np.sin(np.pi / 4), 0.0]


def add_segment_capsule(
    body: mujoco.MjsBody, default: mujoco.MjsDefault, i: int, half: float, radius: float
) -> mujoco.MjsGeom:
    """Add the capsule ``segment_i`` (radius, half-length ``half``; m) along ``body``'s x."""
    return body.add_geom(
        name=f"segment_{i}",
        default=default,
        pos=[half, 0.0, 0.0],
        quat=_capsule_quat(),
        size=[radius, half, 0.0],
    )


def obstacle_name(ob: SceneObstacle, k: int) -> str:
    """Name of the body and collision geom of the scene's ``k``-th obstacle ``ob``."""
    return f"wall_{k}" if isinstance(ob, Wall) else f"obstacle_{k}"


def _add_wall(
    spec: mujoco.MjSpec,
    obs_default: mujoco.MjsDefault,
    vis_default: mujoco.MjsDefault,
    wall: Wall,
    k: int,
) -> None:
    """Add ``wall_k``: a capsule of radius h along its centre line, in the vine's plane.

    The contact spheres (and capsules) lie in the plane z = 0, where the capsule's
    section is exactly the wall (every point within h of the centre line); MuJoCo's
    sphere-capsule and capsule-capsule colliders are exact.
    """
    body = spec.worldbody.add_body(name=f"wall_{k}")
    ends = [wall.x1, wall.y1, 0.0, wall.x2, wall.y2, 0.0]
    body.add_geom(name=f"wall_{k}", default=obs_default, fromto=ends, size=[wall.radius, 0, 0])
    body.add_geom(
        name=f"wall_{k}_visual",
        default=vis_default,
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        fromto=ends,
        size=[wall.radius, 0, 0],
    )


def _add_tension(
    spec: mujoco.MjSpec,
    vine: VineConfig,
    params: ChainParameters,
    sim: SimConfig,
    n_pool: int,
) -> None:
    """Add body tension (``VineConfig.tension_length``): the force, and its settling metric.

    ``tension``: an actuator on the ``tip`` site, its force the constant bias
    ``T = VineConfig.tip_tension`` along the site's x axis, the tip segment's heading (a
    follower force). ``head_i``: fixed tendons of segment i's heading ``q_0 + ... + q_i``,
    no stiffness and armature ``h^2 T e_i``: the tension's stiffness about a straight
    chain it pulls along (``T e_i`` on each heading), so that a substep from rest stays
    a Newton step (:func:`tension_armature`; VineSim writes them per length).
    """
    tension = vine.tip_tension
    armature = tension_armature(params, sim, tension)
    for i in range(n_pool):
        head = spec.add_tendon(
            name=f"head_{i}",
            stiffness=[0.0, 0.0, 0.0],
            springlength=[0.0, 0.0],
            armature=armature[i],
        )
        for j in range(i + 1):
            head.wrap_joint(f"joint_{j}", 1.0)
    act = spec.add_actuator(
        name="tension", target="tip", trntype=mujoco.mjtTrn.mjTRN_SITE, gear=[1, 0, 0, 0, 0, 0]
    )
    act.gaintype = mujoco.mjtGain.mjGAIN_FIXED
    act.gainprm[0] = 0.0
    act.biastype = mujoco.mjtBias.mjBIAS_AFFINE
    act.biasprm[0] = tension


def _add_kinks(spec: mujoco.MjSpec, vine: VineConfig, params: ChainParameters) -> None:
    """Add wrinkling (``VineConfig.kink_radius``): joint ``i``'s spring as actuator ``kink_i``.

    The actuator's force is ``K_i (ctrl_i - q_i)`` (fixed gain ``K_i``, affine bias
    ``-K_i q_i``) with ``ctrl_i`` the rest angle ``kappa_t w_i``, limited to the plateau
    moment ``+-2 gamma1 / kink_radius`` (:attr:`VineConfig.kink_moment`): the joint spring
    of the paper's Eq. 3 up to the wrinkling curvature, a constant moment past it. The
    active joints then have no stiffness of their own (:func:`kink_split`); VineSim writes
    the gains and rest angles per length and curvature.
    """
    moment = vine.kink_moment
    _, gain = kink_split(params)
    for i in range(params.active.size):
        act = spec.add_actuator(
            name=f"kink_{i}", target=f"joint_{i}", trntype=mujoco.mjtTrn.mjTRN_JOINT
        )
        act.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        act.gainprm[0] = gain[i]
        act.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        act.biasprm[1] = -gain[i]
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-moment, moment]


def build_spec(
    vine: VineConfig,
    obstacles: tuple[SceneObstacle, ...] = (),
    length: float = 1.0,
    kappa_target: float = 0.0,
    sim: SimConfig | None = None,
    qpos: NDArray | None = None,
    for_export: bool = False,
    contact: str = "ends",
    n_pool: int | None = None,
    self_contact: bool = False,
) -> mujoco.MjSpec:
    """Build the MjSpec of a vine of ``length`` with target curvature ``kappa_target``.

    Args:
        vine: Physical parameters; the pool holds ``vine.max_segments`` segments.
        obstacles: The scene's obstacles: circles and walls.
        length: Current vine length (m).
        kappa_target: Target curvature (1/m).
        sim: Numerical settings (timestep, segment mass).
        qpos: Joint angles for a ``current`` keyframe (exported models only).
        contact: ``"chords"``: the segment capsules collide (MuJoCo's natural vine);
            ``"ends"``: a sphere of the robot radius at every segment end collides and
            the capsules are visual only (exactly the paper's Eq. 4 constraint); with
            segments longer than ``1.8 r_r``, also spheres ``contact_i_j`` inside each
            chord (:func:`vine_mujoco.core.zones.chord_points`, ``j = 1..k`` at the
            fraction ``j / (k + 1)`` of the segment), which keep it out of thin walls.
        for_export: Make inactive segments non-colliding in the file itself (a
            compiled model keeps them collidable so that they can be activated).
        n_pool: Pool size (segments); default ``vine.max_segments``.
        self_contact: The contact spheres collide with each other too (collision bit
            :data:`SELF_BIT`), and with a sphere ``contact_base`` at the fixed base,
            except those of points fewer than
            :data:`~vine_mujoco.core.zones.SELF_SKIP` segments apart (parent and child
            are MuJoCo's own filter; ``exclude`` pairs the rest). ``contact="ends"`` only.

    Returns:
        The spec; compile it with ``spec.compile()``.
    """
    sim = sim if sim is not None else SimConfig()
    check_contact(contact)
    if self_contact and contact != "ends":
        raise ValueError(f"self_contact needs contact='ends', got contact={contact!r}")
    spec = mujoco.MjSpec.from_string(base_xml())
    spec.compiler.degree = False
    spec.option.timestep = sim.timestep
    n_pool = vine.max_segments if n_pool is None else int(n_pool)
    if not 1 <= n_pool <= vine.max_segments:
        raise ValueError(f"n_pool must be in [1, {vine.max_segments}], got {n_pool}")
    if for_export:
        params = chain_parameters(length, kappa_target, vine, n_pool)
    else:
        # Compile with every pool segment active, so that the constants MuJoCo derives at
        # compile time from the mass matrix (the contacts' regularisation) see the
        # armature of a working chain; VineSim then writes the actual segments.
        params = chain_parameters(vine.segment_length * n_pool, kappa_target, vine, n_pool)

    h = sim.timestep
    joint_armature, tendon_armature = settling_armature(params, sim)
    joint_stiffness = params.joint_stiffness
    if vine.kink_radius is not None:  # the active joints' springs are the kink actuators
        joint_stiffness = kink_split(params)[0]
    seg_default = spec.find_default("segment")
    obs_default = spec.find_default("obstacle")
    seg_default.geom.size = [vine.robot_radius, 0.5 * vine.segment_length, 0.0]
    seg_default.joint.armature = sim.segment_mass
    if for_export:
        # A file for the viewer: MuJoCo keeps the velocities between steps there, so the
        # joints and tendons get damping h K (the chain comes to rest after a push) and the
        # contacts MuJoCo's safe time constant 2 h.
        joint_damping, tendon_damping = h * params.joint_stiffness, h * params.tendon_stiffness
        contact_solref = [2.0 * h, 1.0]
    else:
        # VineSim zeroes the velocities before every substep; a contact time constant of h
        # (below MuJoCo's "refsafe" floor of 2 h, hence the flag) then removes a contact's
        # penetration in one substep.
        joint_damping = np.zeros(n_pool)
        tendon_damping = np.zeros(max(n_pool - 1, 0))
        contact_solref = [h, 1.0]
        spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_REFSAFE
    seg_default.geom.solref = contact_solref
    obs_default.geom.solref = contact_solref
    inner = chord_points(vine.segment_length, vine.robot_radius) if contact == "ends" else 0

    if for_export:
        offsets, halves, tip_offset = params.offsets, 0.5 * params.edges, params.tip_offset
        halves = np.maximum(halves, _MIN_HALF_LENGTH)
    else:
        # Compile every pool segment at full length, so that the compiled bounding
        # volumes hold any length the vine grows to; VineSim then writes the lengths.
        offsets = np.full(n_pool, vine.segment_length)
        offsets[0] = 0.0
        halves = np.full(n_pool, 0.5 * vine.segment_length)
        tip_offset = vine.segment_length

    parent = spec.worldbody
    for i in range(n_pool):
        body = parent.add_body(name=f"segment_{i}", pos=[offsets[i], 0.0, 0.0])
        body.explicitinertial = True
        body.mass = sim.segment_mass
        body.ipos = [0.0, 0.0, 0.0]
        body.inertia = [sim.segment_mass] * 3
        body.add_joint(
            name=f"joint_{i}",
            default=seg_default,
            stiffness=[joint_stiffness[i], 0.0, 0.0],
            springref=params.joint_springref[i],
            armature=joint_armature[i],
            damping=[joint_damping[i], 0.0, 0.0],
        )
        half = halves[i]
        capsule = add_segment_capsule(body, seg_default, i, half, vine.robot_radius)
        collider = capsule
        if contact == "ends":
            capsule.contype = 0
            capsule.conaffinity = 0
            collider = body.add_geom(
                name=f"contact_{i}",
                default=seg_default,
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                pos=[2.0 * half, 0.0, 0.0],
                size=[vine.robot_radius, 0.0, 0.0],
                group=3,
            )
            if self_contact:
                collider.contype = collider.contype | SELF_BIT
                collider.conaffinity = collider.conaffinity | SELF_BIT
        extra = [  # the chord points (obstacles only: no self-contact bit)
            body.add_geom(
                name=f"contact_{i}_{j}",
                default=seg_default,
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                pos=[2.0 * half * j / (inner + 1), 0.0, 0.0],
                size=[vine.robot_radius, 0.0, 0.0],
                group=3,
            )
            for j in range(1, inner + 1)
        ]
        if not params.active[i] and for_export:
            # An inactive segment is a zero-length capsule hidden inside the tip's cap;
            # in a file meant for the viewer it must not collide either.
            for geom in [collider, *extra]:
                geom.contype = 0
                geom.conaffinity = 0
        parent = body
    if self_contact:  # points fewer than SELF_SKIP segments apart never meet
        for i in range(n_pool):
            for j in range(i + 2, min(i + SELF_SKIP, n_pool)):
                spec.add_exclude(bodyname1=f"segment_{i}", bodyname2=f"segment_{j}")
        # The fixed base is a point of the chain too: a sphere at the origin that only
        # the far segment ends touch (the world's other bodies are static, never tested).
        spec.body("base").add_geom(
            name="contact_base",
            default=seg_default,
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            pos=[0.0, 0.0, 0.0],
            size=[vine.robot_radius, 0.0, 0.0],
            contype=SELF_BIT,
            conaffinity=SELF_BIT,
            group=3,
        )
        for i in range(min(SELF_SKIP - 1, n_pool)):
            spec.add_exclude(bodyname1="base", bodyname2=f"segment_{i}")
    tip = parent.add_body(name="tip", pos=[tip_offset, 0.0, 0.0])
    tip.add_site(name="tip", size=[0.5 * vine.robot_radius, 0, 0], rgba=[1, 1, 0, 1])
    tip.add_camera(
        name="track",
        mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACK,
        pos=[0.0, 0.0, 4.0],
        xyaxes=[1, 0, 0, 0, 1, 0],
        fovy=45.0,
    )

    for i in range(n_pool - 1):
        tendon = spec.add_tendon(
            name=f"bend_{i}",
            stiffness=[params.tendon_stiffness[i], 0.0, 0.0],
            springlength=[0.0, 0.0],
            armature=tendon_armature[i],
            damping=[tendon_damping[i], 0.0, 0.0],
        )
        tendon.wrap_joint(f"joint_{i}", params.tendon_coef[i, 0])
        tendon.wrap_joint(f"joint_{i + 1}", params.tendon_coef[i, 1])

    if vine.kink_radius is not None:
        _add_kinks(spec, vine, params)
    if vine.tension_length is not None:
        _add_tension(spec, vine, params, sim, n_pool)

    vis_default = spec.find_default("obstacle_visual")
    for k, ob in enumerate(obstacles):
        if isinstance(ob, Wall):
            _add_wall(spec, obs_default, vis_default, ob, k)
            continue
        body = spec.worldbody.add_body(name=f"obstacle_{k}", pos=[ob.x, ob.y, 0.0])
        body.add_geom(
            name=f"obstacle_{k}",
            default=obs_default,
            size=[ob.radius, _OBSTACLE_HALF_HEIGHT, 0.0],
        )
        body.add_geom(
            name=f"obstacle_{k}_visual",
            default=vis_default,
            size=[ob.radius, 0.5 * _OBSTACLE_HALF_HEIGHT, 0.0],
        )

    if pairs_for(obstacles, for_export, self_contact):
        # Explicit contact pairs, every collider with every obstacle (collider-major, the
        # order of MuJoCo's broadphase here): MuJoCo skips its broadphase, which costs
        # more than the contacts (17 us of a 104 us step at 5 m, one obstacle, 63 bodies).
        # The pairs carry the colliders' parameters; growth switches a segment's pairs on
        # and off through ``pair_margin`` (Stage.targets). A segment's colliders are
        # together: its end's, then its chord points'.
        colliders = [
            spec.geom(name)
            for i in range(n_pool)
            for name in (
                [f"contact_{i}", *[f"contact_{i}_{j}" for j in range(1, inner + 1)]]
                if contact == "ends"
                else [f"segment_{i}"]
            )
        ]
        solids = [spec.geom(obstacle_name(ob, k)) for k, ob in enumerate(obstacles)]
        for collider in colliders:
            for solid in solids:
                spec.add_pair(
                    geomname1=collider.name,
                    geomname2=solid.name,
                    condim=1,
                    solref=list(collider.solref),
                    solimp=list(collider.solimp),
                    margin=0.0,
                    gap=0.0,
                )
        for geom in colliders + solids:
            geom.contype = 0
            geom.conaffinity = 0

    if qpos is not None:
        key = spec.add_key(name="current", qpos=list(np.asarray(qpos, dtype=float)))
        if vine.kink_radius is not None:  # the kink actuators' rest angles
            key.ctrl = [*params.joint_springref, *([0.0] if vine.tension_length else [])]
    return spec


def pairs_for(obstacles: tuple[SceneObstacle, ...], for_export: bool, self_contact: bool) -> bool:
    """Whether :func:`build_spec` lists the vine's contacts as explicit pairs.

    A compiled pool with obstacles and without self-contact (which needs MuJoCo's
    broadphase among the vine's own spheres); an exported file keeps MuJoCo's collision
    bits, which a viewer's user expects.
    """
    return bool(obstacles) and not for_export and not self_contact


def export_model(
    path: str | Path,
    vine: VineConfig,
    obstacles: tuple[SceneObstacle, ...],
    length: float,
    kappa_target: float,
    qpos: NDArray | None = None,
    sim: SimConfig | None = None,
    contact: str = "ends",
    self_contact: bool = False,
) -> Path:
    """Write a standalone MJCF file for MuJoCo's viewer and return its path.

    The file holds the pool sized for ``vine.max_length``; inactive segments are
    hidden and non-colliding. ``qpos`` (e.g. a settled equilibrium) is stored as the
    keyframe ``current``.
    """
    spec = build_spec(
        vine,
        obstacles,
        length,
        kappa_target,
        sim,
        qpos=qpos,
        for_export=True,
        contact=contact,
        self_contact=self_contact,
    )
    spec.compile()
    return write_text(path, spec.to_xml(), name="export-model")
