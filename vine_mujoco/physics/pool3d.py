"""The spatial vine's compiled pool stages, growth writes and read-outs (a base of VineSim3D).

A MuJoCo step costs the whole pool, active or not (the chain's mass matrix is dense: its
factorisation grows as the cube of the hinges), so, as the planar pool does
(:mod:`vine_mujoco.physics.stage`), the vine is held in the smallest of models of 8, 16,
... segments (``SimConfig.pool_stage``, up to ``VineConfig.max_segments``;
:func:`~vine_mujoco.physics.mjcf3d.build_spec3d`) that fits it, each compiled on first use
and kept; growth past a stage moves the joint angles into the next. Growth writes each
length's constants into the current stage, as the planar pool does
(:func:`vine_mujoco.physics.chain.chain_parameters`: segment lengths, stiffnesses,
armatures, tendon coefficients; collision switches), and steering writes the rest angles
and the tendons' rest lengths of the target curvature vector
(:func:`vine_mujoco.physics.hinges3d.rest_angles3d`). Inactive segments have zero length,
sit at the tip, carry no spring energy and do not collide. Positions in the world frame (m).
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import (
    SimConfig,
    VineConfig,
    check_length,
    check_nonnegative,
    segments_for_length,
)
from vine_mujoco.config.obstacles3d import BasePose3D, SceneObstacle3D
from vine_mujoco.config.outputs import write_text
from vine_mujoco.core.contacts import contact_record
from vine_mujoco.core.geometry3d import signed_distances
from vine_mujoco.core.self3d import self_depth3d
from vine_mujoco.core.zones import chord_points
from vine_mujoco.physics.chain import ChainParameters, chain_parameters, settling_armature
from vine_mujoco.physics.hinges3d import chord_angles, curvature_vectors, rest_angles3d
from vine_mujoco.physics.mjcf3d import build_spec3d, match_planar_softness

STAGE_FIELDS = (
    "_spec",
    "model",
    "data",
    "_n_pool",
    "_body",
    "_capsule",
    "_colliders",
    "_qadr",
    "_dadr",
    "_jnt",
    "_tendon",
    "_wrap",
    "_tip_site",
    "_tip_body",
    "_contype",
    "_conaffinity",
    "_capsule_type",
    "seg_of_geom",
    "capsule_seg",
    "obstacle_of_geom",
)
"""The attributes of :class:`Pool3D` that belong to its current stage."""

EXPORT_TIMESTEP = 0.01
"""The exported file's timestep (s): plain ``mj_step`` at the simulator's 0.1 s, without the
settle's cut-back, drives a vine in contact through its obstacle; at 0.01 s it holds the
keyframe's pose (to 0.04 mm on ``docs/env3d.md``'s post case)."""


class Pool3D:
    """The compiled pool stages of :class:`~vine_mujoco.physics.sim3d.VineSim3D` and its writes."""

    vine: VineConfig
    sim_config: SimConfig
    base: BasePose3D
    obstacles: tuple[SceneObstacle3D, ...]
    weight_per_m: float
    """The vine's weight per metre (N/m), 0 without gravity."""
    self_contact: bool = False
    """Whether the segments' capsules collide with each other
    (:func:`~vine_mujoco.physics.mjcf3d.build_spec3d`'s ``self_contact``)."""
    model: mujoco.MjModel
    """The current stage's compiled model."""
    data: mujoco.MjData
    """Its data."""
    _n_pool: int
    """The current stage's segments."""
    _stages: dict[int, dict]
    """The compiled stages by size: their :data:`STAGE_FIELDS`."""
    _k: tuple[float, float]
    """Target curvature vector (1/m)."""
    _length: float
    """Current length (m)."""
    _n: int
    """Active segments."""
    _params: ChainParameters
    """The current length's per-segment constants."""
    _rest: NDArray[np.float64]
    """Rest angles (n, 2) of the active joints (rad)."""
    _spec: mujoco.MjSpec
    """The current stage's spec (compiled into ``model``)."""
    _rows: NDArray[np.float64]
    """The obstacles packed for :func:`~vine_mujoco.core.geometry3d.signed_distances`."""
    _contacts_current: bool = False
    """Whether ``data``'s contact list and forces stand for the current state: after a
    converged settle, whose last substep started there to the settle's tolerance (as in
    the planar pool); any write of the state or the constants clears it."""

    def _build(self, length: float | None = None, n_pool: int | None = None) -> None:
        """Compile a stage of ``n_pool`` segments (default all) and make it current.

        Its constants are those of ``length`` (default every segment at full length);
        its elements are found by name.
        """
        v = self.vine
        n_pool = v.max_segments if n_pool is None else n_pool
        self._spec = build_spec3d(
            v,
            self.obstacles,
            self.sim_config,
            self.base,
            n_pool=n_pool,
            length=length,
            self_contact=self.self_contact,
        )
        m = self._spec.compile()
        self.model, self.data = m, mujoco.MjData(m)
        self._n_pool = n_pool
        inner = chord_points(v.segment_length, v.robot_radius)
        self._body = np.array([m.body(f"segment_{i}").id for i in range(n_pool)])
        match_planar_softness(m, self._body)
        self._capsule = np.array([m.geom(f"segment_{i}").id for i in range(n_pool)])
        self._colliders = np.array(
            [
                [
                    m.geom(f"contact_{i}" if j == 0 else f"contact_{i}_{j}").id
                    for j in range(inner + 1)
                ]
                for i in range(n_pool)
            ]
        )
        self._fractions = np.array([1.0] + [j / (inner + 1) for j in range(1, inner + 1)])
        jnt = np.array([[m.joint(f"joint_{i}_{a}").id for a in (1, 2)] for i in range(n_pool)])
        self._qadr = m.jnt_qposadr[jnt]
        self._dadr = m.jnt_dofadr[jnt]
        self._jnt = jnt
        ten = np.array(
            [[m.tendon(f"bend{a}_{i}").id for a in (1, 2)] for i in range(n_pool - 1)], dtype=int
        ).reshape(-1, 2)
        self._tendon = ten
        self._wrap = m.tendon_adr[ten]
        self._tip_site = m.site("tip").id
        self._tip_body = m.body("tip").id
        self._contype = int(m.geom_contype[self._colliders[0, 0]])
        self._conaffinity = int(m.geom_conaffinity[self._colliders[0, 0]])
        self._capsule_type = int(m.geom_contype[self._capsule[0]])  # SELF_BIT or 0
        self.seg_of_geom = {int(g): i for i, row in enumerate(self._colliders) for g in row}
        self.capsule_seg = {int(g): i for i, g in enumerate(self._capsule)}
        self.obstacle_of_geom = {m.geom(f"obstacle_{k}").id: k for k in range(len(self.obstacles))}

    def _stage_size(self, length: float) -> int:
        """Segments of the smallest stage that holds a vine of ``length``."""
        v, step = self.vine, self.sim_config.pool_stage
        need = segments_for_length(length, v.segment_length)
        return min(v.max_segments, -(-need // step) * step)

    def _use_stage(self, n_pool: int) -> bool:
        """Make the ``n_pool``-segment stage current (compiled on first use, then kept).

        Returns whether the stage changed; a stage made current has its joint angles,
        velocities and warm start zeroed (the caller puts the vine into it).
        """
        if getattr(self, "_n_pool", None) == n_pool:
            return False
        stages = self.__dict__.setdefault("_stages", {})
        stage = stages.get(n_pool)
        if stage is None:
            self._build(n_pool=n_pool)
            stages[n_pool] = {f: getattr(self, f) for f in STAGE_FIELDS}
        else:
            self.__dict__.update(stage)
        d = self.data
        d.qpos[:] = 0.0
        d.qvel[:] = 0.0
        d.qacc_warmstart[:] = 0.0
        d.time = 0.0
        return True

    def _apply(self, length: float) -> bool:
        """Write the constants of a vine of ``length`` (and the current target's rest angles).

        The vine's stage first becomes current (:meth:`_use_stage`); returns whether it
        changed.
        """
        moved = self._use_stage(self._stage_size(length))
        v, m = self.vine, self.model
        p = chain_parameters(length, 0.0, v, self._n_pool)
        n = int(np.count_nonzero(p.active))
        joint_armature, tendon_armature = settling_armature(p, self.sim_config)
        half = 0.5 * p.edges
        m.body_pos[self._body, 0] = p.offsets
        m.body_pos[self._tip_body, 0] = p.tip_offset
        if self.weight_per_m:  # the weight acts at each segment's middle (xfrc at xipos)
            m.body_sameframe[self._body] = 0  # compiled at the origin: MuJoCo skipped ipos
            m.body_ipos[self._body, 0] = half
            self.data.xfrc_applied[self._body, 2] = -self.weight_per_m * p.edges
        m.geom_size[self._capsule, 1] = half
        m.geom_pos[self._capsule, 0] = half
        for j, f in enumerate(self._fractions):
            m.geom_pos[self._colliders[:, j], 0] = f * p.edges
        on = p.active[:, None].repeat(self._colliders.shape[1], axis=1)
        m.geom_contype[self._colliders] = np.where(on, self._contype, 0)
        m.geom_conaffinity[self._colliders] = np.where(on, self._conaffinity, 0)
        if self._capsule_type:  # self-contact: the active capsules collide with each other
            m.geom_contype[self._capsule] = np.where(p.active, self._capsule_type, 0)
            m.geom_conaffinity[self._capsule] = np.where(p.active, self._capsule_type, 0)
        for a in range(2):
            m.jnt_stiffness[self._jnt[:, a]] = p.joint_stiffness
            m.dof_armature[self._dadr[:, a]] = joint_armature
            if self._tendon.size:
                m.tendon_stiffness[self._tendon[:, a]] = p.tendon_stiffness
                m.tendon_armature[self._tendon[:, a]] = tendon_armature
                m.wrap_prm[self._wrap[:, a]] = p.tendon_coef[:, 0]
                m.wrap_prm[self._wrap[:, a] + 1] = p.tendon_coef[:, 1]
        self._length, self._n, self._params = length, n, p
        self._contacts_current = False
        self._write_rest()
        return moved

    def _write_rest(self) -> None:
        """Rest angles and tendon rest lengths of the target ``_k`` (paper Eq. 3, per axis)."""
        m, p, n = self.model, self._params, self._n
        rest = rest_angles3d(self._k, p.edges[:n])
        spring = np.zeros(self._qadr.shape)
        spring[:n] = rest
        m.qpos_spring[self._qadr] = spring
        if self._tendon.size:  # each bend tendon's length q_{i+1} / w_{i+1} - q_i / w_i at rest
            c = p.tendon_coef
            rest_len = c[:, :1] * spring[:-1] + c[:, 1:] * spring[1:]
            m.tendon_lengthspring[self._tendon, 0] = rest_len
            m.tendon_lengthspring[self._tendon, 1] = rest_len
        self._rest = rest
        self._contacts_current = False

    # --- growth ----------------------------------------------------------------------
    def grow(self, ds: float) -> None:
        """Extend the vine at the tip by ``ds`` (m; does not settle).

        The tip segment lengthens; new segments join at the tip at their rest angles.
        Joints already laid keep their angles.
        """
        ds = self._check_ds(ds)
        if ds == 0.0:
            return
        old_n = self._n
        laid = self.data.qpos[self._qadr[:old_n]].copy()
        if self._apply(self._check_length("length + ds", self._length + ds)):
            self.data.qpos[self._qadr[:old_n]] = laid  # into the next stage
        self.data.qpos[self._qadr[old_n : self._n]] = self._rest[old_n:]
        mujoco.mj_kinematics(self.model, self.data)

    def set_backbone(self, points: NDArray) -> None:
        """Set the joints so that each segment heads along a given backbone's chords (no settle).

        ``points``: (n + 1, 3) in the world, base first, for the vine's ``n`` active
        segments (the base point is not checked; each chord's direction is used, the
        segments keep their own lengths). Velocities are zeroed.

        Raises:
            ValueError: Unless ``points`` is finite of shape (n + 1, 3) with no chord of
                length 0.
        """
        pts = np.asarray(points, dtype=float)
        n = self._n
        if pts.shape != (n + 1, 3) or not np.all(np.isfinite(pts)):
            raise ValueError(f"points must be finite, of shape ({n + 1}, 3), got {pts.shape}")
        chords = np.diff(pts, axis=0)
        norm = np.linalg.norm(chords, axis=1)
        if np.any(norm == 0.0):
            raise ValueError("points must not repeat: a chord of length 0 has no direction")
        angles = chord_angles(chords / norm[:, None], self.base.rotation)
        self.data.qpos[self._qadr[:n]] = angles
        self.data.qvel[:] = 0.0
        self._contacts_current = False
        mujoco.mj_kinematics(self.model, self.data)

    def export(self, path: str | Path) -> Path:
        """Write the current vine as a standalone MJCF file; returns its path.

        The file holds the active segments only (a pool of the current length, with this
        vine's constants, rest angles and tendon rest lengths), the obstacles, and the
        current joint angles as the keyframe ``current`` (``python -m mujoco.viewer``
        opens it; load the keyframe to see the pose), at the timestep
        :data:`EXPORT_TIMESTEP` so that stepping it holds the pose. Left out, as they are run-time
        writes and not model fields: the contact softness match of
        :func:`~vine_mujoco.physics.mjcf3d.match_planar_softness` (the file's resting
        contacts sit about twice as deep) and the weight of ``gravity``.

        Raises:
            ValueError: If ``path`` cannot be written, naming it.
        """
        twin = object.__new__(Pool3D)  # the same vine, its pool cut to the current length
        twin.vine = replace(self.vine, max_length=self._length)
        twin.sim_config, twin.base, twin.obstacles = self.sim_config, self.base, self.obstacles
        twin.weight_per_m = 0.0
        twin.self_contact = self.self_contact
        twin._build(self._length)
        twin._stages = {twin._n_pool: {f: getattr(twin, f) for f in STAGE_FIELDS}}
        twin._k = self._k
        twin._apply(self._length)
        twin._spec.copy_back(twin.model)
        twin._spec.option.timestep = min(self.sim_config.timestep, EXPORT_TIMESTEP)
        qpos = np.zeros(twin.model.nq)
        qpos[twin._qadr[: self._n]] = self.joint_angles()
        twin._spec.add_key(name="current", qpos=qpos.tolist())
        return write_text(Path(path), twin._spec.to_xml(), name="export-model")

    def warnings(self) -> dict[str, int]:
        """MuJoCo warnings raised so far in every stage (name -> count); empty when none."""
        out: dict[str, int] = {}
        for stage in self.__dict__.get("_stages", {}).values():
            for i, w in enumerate(stage["data"].warning):
                if w.number:
                    name = mujoco.mjtWarning(i).name
                    out[name] = out.get(name, 0) + int(w.number)
        return out

    def _check_length(self, name: str, length: float) -> float:
        return check_length(name, length, self.vine.max_length)

    def _check_ds(self, ds: float) -> float:
        ds = check_nonnegative("ds", ds)
        self._check_length("length + ds", self._length + ds)
        return ds

    # --- read-outs -------------------------------------------------------------------
    @property
    def length(self) -> float:
        """Current length (m)."""
        return self._length

    @property
    def target_curvature(self) -> tuple[float, float]:
        """Target curvature vector ``(k1, k2)`` (1/m)."""
        return self._k

    @property
    def n_segments(self) -> int:
        """Active segments."""
        return self._n

    def joint_angles(self) -> NDArray[np.float64]:
        """Hinge angles (n, 2) of the active joints, ``(joint_i_1, joint_i_2)`` (rad)."""
        return self.data.qpos[self._qadr[: self._n]].copy()

    def points(self) -> NDArray[np.float64]:
        """Segment ends (n + 1, 3) in the world, base first, tip last (m)."""
        n = self._n
        out = np.empty((n + 1, 3))
        out[:n] = self.data.xpos[self._body[:n]]
        out[n] = self.data.site_xpos[self._tip_site]
        return out

    def tip(self) -> NDArray[np.float64]:
        """Tip position (3,) in the world (m)."""
        return self.data.site_xpos[self._tip_site].copy()

    def curvatures(self) -> NDArray[np.float64]:
        """Discrete curvature vectors (n, 2) of the backbone, base first (1/m).

        :func:`~vine_mujoco.physics.hinges3d.curvature_vectors`: on the free arc, the
        target at every joint.
        """
        return curvature_vectors(self.points(), self.base.rotation, self._params.weights[: self._n])

    def collision_points(self) -> NDArray[np.float64]:
        """Centres (M, 3) of the active collision spheres (m): ends, then chord points."""
        return self.data.geom_xpos[self._colliders[: self._n].T.ravel()].copy()

    def penetration(self) -> float:
        """The deepest a collision point lies inside a safe zone (m; <= 0: none).

        With self-contact, or how deep two segments ``SELF_SKIP`` or more apart overlap
        (``2 r_r`` less their axes' distance, :func:`~vine_mujoco.core.self3d.self_depth3d`).
        """
        depth = -math.inf
        if self.self_contact:
            depth = self_depth3d(self.points(), self.vine.robot_radius)
        if not self.obstacles:
            return depth
        gap = signed_distances(self.collision_points(), self._rows) - self.vine.robot_radius
        return max(depth, float(-gap.min()))

    def contacts(self) -> list[dict]:
        """Active contacts, with the planar records' keys and a 3D ``point`` (m).

        ``segment`` i touches with its end (or a point of its chord); ``distance_m`` is
        MuJoCo's signed distance between the surfaces, ``normal_force_N`` the contact's
        force. After a converged settle, those of its last substep's start (the
        equilibrium to the settle's tolerance, as the planar vine reports them); else
        computed at the current state (``mj_forward`` with zero velocities; the solver's
        warm start is kept).
        """
        m, d = self.model, self.data
        if not self._contacts_current:
            warm = d.qacc_warmstart.copy()
            d.qvel[:] = 0.0
            mujoco.mj_forward(m, d)
            d.qacc_warmstart[:] = warm
            self._contacts_current = True
        out = []
        for i in range(d.ncon):
            con = d.contact[i]
            g1, g2 = int(con.geom[0]), int(con.geom[1])
            seg = self.seg_of_geom.get(g1, self.seg_of_geom.get(g2))
            ob = self.obstacle_of_geom.get(g1, self.obstacle_of_geom.get(g2))
            force = float(d.efc_force[con.efc_address]) if con.efc_address >= 0 else 0.0
            if g1 in self.capsule_seg and g2 in self.capsule_seg:  # self-contact
                a, b = sorted((self.capsule_seg[g1], self.capsule_seg[g2]))
                rec = contact_record(a, None, float(con.dist), con.pos[:2], force, b)
                rec["point"] = [float(x) for x in con.pos]
                out.append(rec)
                continue
            if seg is None or ob is None:
                continue
            rec = contact_record(seg, ob, float(con.dist), con.pos[:2], force)
            rec["point"] = [float(x) for x in con.pos]
            out.append(rec)
        return out


__all__ = ["STAGE_FIELDS", "Pool3D"]
