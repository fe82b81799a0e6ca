"""Pool stages of the MuJoCo vine: compiled models and the per-length chain constants.

A MuJoCo step costs the whole segment pool, active or not, so
:class:`~vine_mujoco.physics.sim.VineSim` holds models of 8, 16, ... segments (up to
``VineConfig.max_segments``; ``SimConfig.pool_stage``), each a :class:`Stage` compiled on
first use and kept, and steps the smallest that holds the vine. A :class:`Stage` is the
model, its data and the ids of its named elements (``segment_i``, ``joint_i``,
``bend_i``, ``contact_i``, ``obstacle_k`` or ``wall_k``, ``tip``), found by name once. A
:class:`Chain` is what growth writes into a stage for one vine length (segment lengths,
stiffnesses, armatures, tendon coefficients), computed once per stage and length.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numba import literal_unroll, njit
from numpy.typing import NDArray

from vine_mujoco.config import SceneObstacle, SimConfig, VineConfig
from vine_mujoco.core.zones import chord_points, safe_zones
from vine_mujoco.physics.chain import (
    ChainParameters,
    chain_parameters,
    kink_split,
    settling_armature,
    tension_armature,
)
from vine_mujoco.physics.libmujoco import DirectStatus
from vine_mujoco.physics.libmujoco import status as direct_status
from vine_mujoco.physics.mjcf import SELF_BIT, build_spec, obstacle_name

NO_SEGMENT = -2
"""In a stage's geom-to-segment table, a geom that is no point of the chain (-1 is the
base's sphere; :func:`vine_mujoco.physics.contacts.contact_rows`)."""

Ids = slice | NDArray[np.int64]
"""Element ids: a slice when evenly spaced (cheaper writes), else an array."""


def as_slice(ids: NDArray) -> slice | NDArray:
    """``ids`` as a slice when they are evenly spaced and increasing, else unchanged."""
    if ids.size >= 2:
        step = int(ids[1] - ids[0])
        if step > 0 and np.all(np.diff(ids) == step):
            return slice(int(ids[0]), int(ids[-1]) + 1, step)
    elif ids.size == 1:
        return slice(int(ids[0]), int(ids[0]) + 1)
    return ids


@dataclass(frozen=True, eq=False)
class Stage:
    """One compiled pool stage: the model, its data and its elements' ids, by name."""

    model: mujoco.MjModel
    """The compiled model of ``n_pool`` segments."""
    data: mujoco.MjData
    """Its data."""
    n_pool: int
    """Segments in the pool."""
    body: NDArray[np.int64]
    """Body ids of ``segment_i`` (for reads)."""
    body_w: Ids
    """The same, for writes."""
    geom: Ids
    """Capsule geom ids ``segment_i``."""
    sphere: Ids | None
    """Contact sphere ids ``contact_i`` (``contact="ends"``), else None."""
    collider: Ids
    """The geoms that collide: the spheres, or the capsules."""
    jnt: Ids
    """Hinge ids ``joint_i``."""
    qadr: NDArray[np.int64]
    """Their ``qpos`` addresses (contiguous)."""
    qadr_w: Ids
    """The same, for writes."""
    q0: int
    """Address of the first vine joint in ``qpos``."""
    dadr: Ids
    """Their dof addresses."""
    tendon: Ids
    """Bending tendon ids ``bend_i``."""
    wrap_a: Ids
    """Wrap addresses of each ``bend_i``'s first joint (``joint_i``)."""
    wrap_b: Ids
    """... and of its second (``joint_{i+1}``)."""
    tip_body: int
    """Body id of ``tip``."""
    tip_site: int
    """Site id of ``tip``."""
    seg_of_geom: dict[int, int]
    """Segment index of each colliding geom id."""
    obstacle_of_geom: dict[int, int]
    """Obstacle index of each obstacle geom id."""
    contype: int
    """``contype`` of an active collider."""
    conaffinity: int
    """``conaffinity`` of an active collider."""
    oaxes: NDArray[np.float64]
    """Obstacles' centre lines (K, 4), for :mod:`vine_mujoco.physics.substep` (m; see
    :func:`vine_mujoco.core.zones.safe_zones`)."""
    oreach: NDArray[np.float64]
    """Safe radii ``r_o + r_r`` (m)."""
    work: tuple[NDArray, NDArray, NDArray, NDArray]
    """Workspace of :func:`vine_mujoco.physics.substep.after_substep` (points, flags, q)."""
    targets: tuple[NDArray, ...]
    """Views of the model's arrays that growth writes, in the order of :func:`chain_values`
    (:attr:`Chain.writes`)."""
    spring: NDArray[np.float64]
    """View of the joints' rest angles (``qpos_spring``), which follow kappa_t."""
    qpos: NDArray[np.float64]
    """``data.qpos`` (a view, kept: each attribute access of the bindings makes a new
    array object)."""
    qvel: NDArray[np.float64]
    """``data.qvel`` (a view)."""
    joints: NDArray[np.float64]
    """View of the vine joints' angles in ``qpos``, all the pool's, base first."""
    ends: NDArray[np.float64]
    """View of the ``segment_i`` bodies' origins in ``xpos`` (x, y): the segments' starts."""
    tip_xy: NDArray[np.float64]
    """View of the tip site's position in ``site_xpos`` (x, y)."""
    settle_loop: DirectStatus
    """Which settle loop runs, and why (:mod:`vine_mujoco.physics.libmujoco`)."""
    direct: tuple | None
    """Arguments of the compiled settle (guard, functions, pointers, ncon view), or None."""
    contact_args: tuple | None
    """Arguments of :func:`vine_mujoco.physics.contacts.contact_rows` (the data's address,
    the contacts' layout, each geom's segment index (-1: the base; ``NO_SEGMENT``: none)
    and obstacle index (-1: none)), or None."""
    pair_off: NDArray[np.float64] | None
    """``pair_margin`` that switches each explicit contact pair off (None: no pairs): minus
    the sum of its two geoms' bounding radii (m). MuJoCo's bounding-sphere test then
    passes only for coincident centres, and its collider only for a penetration of that
    sum. Active pairs have margin 0, the geoms'."""
    head: Ids | None = None
    """Heading tendon ids ``head_i`` (body tension, ``VineConfig.tension_length``), else
    None."""
    chord_points: int = 0
    """Collision spheres inside each segment's chord (``contact="ends"`` with long
    segments, :func:`vine_mujoco.core.zones.chord_points`; 0 by default)."""
    extra: tuple[Ids, ...] = ()
    """Their ids ``contact_i_j``, one entry per ``j = 1..chord_points``."""
    kink: Ids | None = None
    """Actuator ids ``kink_i`` (wrinkling, ``VineConfig.kink_radius``), else None; then
    :attr:`spring` is a view of their ``ctrl`` (the rest angles)."""

    @property
    def quadratic(self) -> bool:
        """Whether the strain energy is quadratic in the joint angles.

        True without body tension and wrinkling: a substep from rest is then an exact
        Newton step where no contact is near
        (:func:`vine_mujoco.physics.substep.after_substep`).
        """
        return self.head is None and self.kink is None

    def clear(self) -> None:
        """Zero the state ``mj_step`` reads (what ``mj_resetData`` leaves, at less cost).

        The model has no applied forces, no mocap (but the goal, not stepped) and no
        actuators but body tension's (a constant bias) and the kink actuators (their rest
        angles in ``ctrl``, which growth writes), none with state.
        """
        d = self.data
        d.qpos[:] = 0.0
        d.qvel[:] = 0.0
        d.qacc_warmstart[:] = 0.0
        d.time = 0.0


def compile_stage(
    vine: VineConfig,
    obstacles: tuple[SceneObstacle, ...],
    sim: SimConfig,
    contact: str,
    n_pool: int,
    self_contact: bool = False,
) -> Stage:
    """Build and compile the ``n_pool``-segment model and look up its elements by name."""
    spec = build_spec(
        vine,
        obstacles,
        vine.segment_length,
        0.0,
        sim,
        contact=contact,
        n_pool=n_pool,
        self_contact=self_contact,
    )
    m = spec.compile()
    data = mujoco.MjData(m)
    body = np.array([m.body(f"segment_{i}").id for i in range(n_pool)])
    geom = np.array([m.geom(f"segment_{i}").id for i in range(n_pool)])
    sphere = None
    if contact == "ends":
        sphere = np.array([m.geom(f"contact_{i}").id for i in range(n_pool)])
    collider = geom if sphere is None else sphere
    inner = chord_points(vine.segment_length, vine.robot_radius) if sphere is not None else 0
    extra = [
        np.array([m.geom(f"contact_{i}_{j}").id for i in range(n_pool)])
        for j in range(1, inner + 1)
    ]
    jnt = np.array([m.joint(f"joint_{i}").id for i in range(n_pool)])
    qadr = m.jnt_qposadr[jnt]
    # The chain is built in order, so the joint angles are contiguous (read as a slice
    # on the hot path and by vine_mujoco.physics.substep from ``q0``).
    if np.any(np.diff(qadr) != 1):
        raise RuntimeError("vine joints are not contiguous in the compiled model")
    tendons = np.array([m.tendon(f"bend_{i}").id for i in range(n_pool - 1)], dtype=int)
    adr = m.tendon_adr[tendons] if tendons.size else np.zeros(0, dtype=int)
    axes, reach = safe_zones(obstacles, vine.robot_radius)
    ids = {
        "body_w": as_slice(body),
        "geom": as_slice(geom),
        "sphere": None if sphere is None else as_slice(sphere),
        "collider": as_slice(collider),
        "jnt": as_slice(jnt),
        "qadr_w": as_slice(qadr),
        "dadr": as_slice(m.jnt_dofadr[jnt]),
        "tendon": as_slice(tendons),
        # each bend_i wraps joint_i then joint_{i+1} (see mjcf.build_spec)
        "wrap_a": as_slice(adr),
        "wrap_b": as_slice(adr + 1),
    }
    tip_body = m.body("tip").id
    targets = [
        _view(m.body_pos, (ids["body_w"], 0)),
        _view(m.body_pos, (tip_body, slice(0, 1))),
        _view(m.geom_size, (ids["geom"], 1)),
        _view(m.geom_pos, (ids["geom"], 0)),
    ]
    if sphere is not None:
        targets.append(_view(m.geom_pos, (ids["sphere"], 0)))
    targets += [
        _view(m.geom_contype, ids["collider"]),
        _view(m.geom_conaffinity, ids["collider"]),
        _view(m.jnt_stiffness, ids["jnt"]),
        _view(m.dof_armature, ids["dadr"]),
    ]
    if n_pool > 1:
        targets += [
            _view(m.tendon_stiffness, ids["tendon"]),
            _view(m.tendon_armature, ids["tendon"]),
            _view(m.wrap_prm, ids["wrap_a"]),
            _view(m.wrap_prm, ids["wrap_b"]),
        ]
    pair_off = None
    if m.npair:  # explicit contact pairs, collider-major (mjcf.build_spec)
        if m.npair != n_pool * (1 + inner) * len(obstacles):
            raise RuntimeError("the vine's contact pairs do not match the compiled model")
        targets.append(_view(m.pair_margin, slice(None)))
        pair_off = -(m.geom_rbound[m.pair_geom1] + m.geom_rbound[m.pair_geom2])
    head = None
    if vine.tension_length is not None:  # body tension: its heading tendons' armature
        head = as_slice(np.array([m.tendon(f"head_{i}").id for i in range(n_pool)]))
        targets.append(_view(m.tendon_armature, head))
    kink = None
    spring = _view(m.qpos_spring, ids["qadr_w"])
    if vine.kink_radius is not None:  # wrinkling: the springs are the kink actuators
        kink = as_slice(np.array([m.actuator(f"kink_{i}").id for i in range(n_pool)]))
        targets += [_view(m.actuator_gainprm, (kink, 0)), _view(m.actuator_biasprm, (kink, 1))]
        spring = _view(data.ctrl, kink)
    extra_ids = tuple(as_slice(e) for e in extra)
    for ids_j in extra_ids:  # the chord points: their places, their collision switches
        targets += [
            _view(m.geom_pos, (ids_j, 0)),
            _view(m.geom_contype, ids_j),
            _view(m.geom_conaffinity, ids_j),
        ]
    loop = direct_status()
    lib = loop.direct
    direct = contact_args = None
    seg_of_geom = {int(g): i for i, g in enumerate(collider)}
    for e in extra:  # a chord point's contact is its segment's
        seg_of_geom.update({int(g): i for i, g in enumerate(e)})
    base = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "contact_base")
    if base >= 0:  # self-contact: the base's sphere, point 0, "segment -1" (contact_record)
        seg_of_geom[base] = -1
    obstacle_of_geom = {m.geom(obstacle_name(o, k)).id: k for k, o in enumerate(obstacles)}
    if lib is not None:
        direct = (lib.guard_address, lib.mj_step, lib.mj_kinematics, m._address, data._address)
        direct += (lib.ncon_view(data),)
        seg_lut, obstacle_lut = np.full(m.ngeom, NO_SEGMENT), np.full(m.ngeom, -1)
        seg_lut[list(seg_of_geom)] = list(seg_of_geom.values())
        obstacle_lut[list(obstacle_of_geom)] = list(obstacle_of_geom.values())
        layout = (lib.ncon_offset, *lib.contacts)
        contact_args = (data._address, layout, seg_lut, obstacle_lut)
    return Stage(
        model=m,
        data=data,
        n_pool=n_pool,
        body=body,
        qadr=qadr,
        q0=int(qadr[0]),
        **ids,
        tip_body=tip_body,
        tip_site=m.site("tip").id,
        seg_of_geom=seg_of_geom,
        obstacle_of_geom=obstacle_of_geom,
        contype=int(m.geom_contype[collider[0]]),
        conaffinity=int(m.geom_conaffinity[collider[0]]),
        oaxes=np.ascontiguousarray(axes),
        oreach=reach,
        # collision points at two configurations, flags and counters, a cut-back start
        work=(
            np.zeros(((1 + max(1, inner)) * n_pool, 2)),
            np.zeros(((1 + max(1, inner)) * n_pool, 2)),
            np.zeros(3, np.int64),
            np.zeros(m.nq),
        ),
        targets=tuple(targets),
        spring=spring,
        qpos=data.qpos,
        qvel=data.qvel,
        joints=_view(data.qpos, ids["qadr_w"]),
        ends=_view(data.xpos, (ids["body_w"], slice(0, 2))),
        tip_xy=_view(data.site_xpos, (m.site("tip").id, slice(0, 2))),
        settle_loop=loop,
        direct=direct,
        contact_args=contact_args,
        pair_off=pair_off,
        head=head,
        chord_points=inner,
        extra=extra_ids,
        kink=kink,
    )


def _view(array: NDArray, index: object) -> NDArray:
    """``array[index]`` as a view, which a write through it changes in the model.

    The chain is built in order, so every element's ids are evenly spaced (slices).
    """
    view = array[index]
    if not (isinstance(view, np.ndarray) and np.shares_memory(view, array)):
        raise RuntimeError("vine chain element ids are not evenly spaced in the compiled model")
    return view


@dataclass(frozen=True, eq=False)
class Chain:
    """The model constants of one vine length in one stage (what growth writes)."""

    params: ChainParameters
    """Per-segment constants (:func:`vine_mujoco.physics.chain.chain_parameters`)."""
    n: int
    """Active segments."""
    half: NDArray[np.float64]
    """Half lengths of every pool segment (m)."""
    contype: NDArray[np.int64]
    """Collider ``contype`` (0 for inactive segments)."""
    conaffinity: NDArray[np.int64]
    """Collider ``conaffinity`` (0 for inactive segments)."""
    joint_armature: NDArray[np.float64]
    """Joint armature ``segment_mass + h^2 K``."""
    tendon_armature: NDArray[np.float64]
    """Tendon armature ``h^2 K``."""
    edges: NDArray[np.float64]
    """Lengths of the active segments (m)."""
    s_joint: NDArray[np.float64]
    """Arc position of each active joint (m)."""
    s_end: NDArray[np.float64]
    """Arc position of each active segment end (m)."""
    writes: tuple[tuple[NDArray, NDArray], ...]
    """(view of the stage's model, values) pairs growth writes
    (:func:`write_chain`), all but the rest angles."""


def chain_constants(stage: Stage, length: float, vine: VineConfig, sim: SimConfig) -> Chain:
    """The :class:`Chain` of a vine of ``length`` in ``stage``."""
    p = chain_parameters(length, 0.0, vine, stage.n_pool)
    n = int(np.count_nonzero(p.active))
    joint_armature, tendon_armature = settling_armature(p, sim)
    half = 0.5 * p.edges
    contype = np.where(p.active, stage.contype, 0)
    conaffinity = np.where(p.active, stage.conaffinity, 0)
    values = [p.offsets, np.array([p.tip_offset]), half, half]  # Stage.targets' order
    if stage.sphere is not None:
        values.append(p.edges)
    joint_stiffness, gain = kink_split(p) if stage.kink is not None else (p.joint_stiffness, None)
    values += [contype, conaffinity, joint_stiffness, joint_armature]
    if stage.n_pool > 1:
        values += [
            p.tendon_stiffness,
            tendon_armature,
            np.ascontiguousarray(p.tendon_coef[:, 0]),
            np.ascontiguousarray(p.tendon_coef[:, 1]),
        ]
    if stage.pair_off is not None:  # an inactive segment's pairs report no contact
        per = stage.pair_off.size // stage.n_pool
        values.append(np.where(np.repeat(p.active, per), 0.0, stage.pair_off))
    if stage.head is not None:
        values.append(tension_armature(p, sim, vine.tip_tension))
    if gain is not None:
        values += [gain, -gain]
    if stage.chord_points:  # the chord points, in Stage.targets' order (never self-contact)
        ex_type = np.where(p.active, stage.contype & ~SELF_BIT, 0)
        ex_affinity = np.where(p.active, stage.conaffinity & ~SELF_BIT, 0)
        for j in range(1, stage.chord_points + 1):
            values += [p.edges * (j / (stage.chord_points + 1)), ex_type, ex_affinity]
    for target, value in zip(stage.targets, values, strict=True):
        if np.shape(value) != target.shape:
            raise RuntimeError("vine chain constants do not fit the stage's model")
    return Chain(
        params=p,
        n=n,
        half=half,
        contype=contype,
        conaffinity=conaffinity,
        joint_armature=joint_armature,
        tendon_armature=tendon_armature,
        edges=p.edges[:n].copy(),
        s_joint=np.concatenate([[0.0], np.cumsum(p.edges[: n - 1])]),
        s_end=np.cumsum(p.edges[:n]),
        writes=tuple(zip(stage.targets, values, strict=True)),
    )


@njit(cache=True)
def write_chain(writes: tuple, spring: NDArray, weights: NDArray, kappa: float) -> None:
    """Write a chain's constants into its stage's model, in one call.

    ``writes``: (view of a model array, values) pairs (:attr:`Chain.writes`); then the
    rest angles ``spring`` (a view of ``qpos_spring``) take ``kappa * weights`` (paper
    Eq. 3: ``kappa_t w_i``; rad).
    """
    for pair in literal_unroll(writes):
        dst, src = pair
        for i in range(dst.size):
            dst[i] = src[i]
    for i in range(spring.size):
        spring[i] = kappa * weights[i]
