"""The growing vine in MuJoCo: ``VineSim`` owns the ``MjModel`` / ``MjData`` pair.

Growth: preallocated pool, not recompilation. Both were measured on this project's
2-core machines (``python scripts/measure_growth.py``, MuJoCo 4.0.1, mean of repeats):

===========================  ==========  ==========  ===========
growth by one segment        10 segs     30 segs     50 segs
===========================  ==========  ==========  ===========
``spec.recompile``           1.63 ms     2.22 ms     3.40 ms
pool activation (this code)  0.041 ms    0.042 ms    0.044 ms
===========================  ==========  ==========  ===========

``spec.recompile`` also returns new model/data objects (a renderer must be rebuilt),
and its cost alone would exceed the 1 ms budget of a control step at 50 segments.
The pool is sized for ``VineConfig.max_length``, in stages of ``SimConfig.pool_stage``
segments (each stage a model compiled on first use and kept, the smallest that holds
the vine is stepped: an ``mj_step`` costs the whole pool); growing writes the new segment
lengths (``body_pos``, ``geom_size``, ``geom_pos``), joint stiffness/rest angles and
tendon coefficients into the compiled model, and switches the new segments'
collisions on. No ``mj_setConst`` is needed: segment masses sit at the hinges and
do not change with length. A fixed-size model also keeps ``mujoco.rollout`` /
batched stepping open.

Quasi-static settling. Segments are nearly massless (``SimConfig.segment_mass``), so
a step of the ``discrete`` integrator, whose implicit metric is ``M + h^2 K``, is close
to a Newton step on the strain energy; each control step zeroes the velocities and
steps until no joint moves by more than ``SimConfig.tolerance`` in a substep. Two
measured pitfalls shape the model: the bending tendons only enter the implicit metric
if they are compiled with nonzero stiffness (so the pool is compiled fully active),
and the PGS solver does not solve in that metric (the chain diverges): the base scene
uses the Newton solver. Contacts use ``solref = (2 h, 1)``, which cancels the contact
velocity term, and a stiff impedance (``solimp`` 0.999) so the resting penetration stays
below about 0.1 mm.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import (
    Obstacle,
    SimConfig,
    VineConfig,
    as_obstacles,
    check_finite,
    check_nonnegative,
    check_obstacles_clear_of_base,
    check_positive,
    segments_for_length,
)
from vine_mujoco.mjcf import ChainParameters, build_spec, chain_parameters, export_model

_LENGTH_EPS = 1e-9
_CUT_BACK_WINDOW = 0.05


@dataclass(frozen=True)
class SettleInfo:
    """What one quasi-static settle did."""

    substeps: int
    """MuJoCo steps taken."""
    converged: bool
    """Whether the tolerance was met within ``SimConfig.max_substeps``."""


@dataclass(frozen=True)
class VineState:
    """A restorable snapshot of the simulated vine."""

    length: float
    kappa_target: float
    qpos: NDArray[np.float64]


class VineSim:
    """A planar growing vine robot simulated in MuJoCo.

    Args:
        vine: Physical parameters (segment length, gamma1, gamma2, radius, max length).
        obstacles: Circular obstacles as :class:`Obstacle` or ``(x, y, r)`` triples.
        length: Initial length (m), in ``(0, vine.max_length]``.
        kappa: Initial target curvature (1/m). The vine starts on its free arc and
            settles (a no-op unless the arc meets an obstacle).
        sim: Numerical settings.
        contact: Collision geometry: ``"ends"`` (default) puts a sphere of the robot
            radius at every segment end, exactly the paper's Eq. 4 constraint;
            ``"chords"`` makes the segment capsules collide. Capsules sliding over an
            obstacle hand the contact from one capsule to the next across the shared
            joint, which makes settling chatter (about 10x more substeps), so the
            paper's form is the default.

    Example:
        >>> sim = VineSim(length=1.0, kappa=0.0)
        >>> sim.step(ds=0.1, dkappa=0.02)
    """

    def __init__(
        self,
        vine: VineConfig | None = None,
        obstacles: Iterable[Obstacle | Sequence[float]] = (),
        length: float = 1.0,
        kappa: float = 0.0,
        sim: SimConfig | None = None,
        contact: str = "ends",
    ) -> None:
        self.vine = vine if vine is not None else VineConfig()
        self.contact = contact
        self.sim_config = sim if sim is not None else SimConfig()
        self.obstacles = as_obstacles(obstacles)
        check_obstacles_clear_of_base(self.obstacles, self.vine.robot_radius)
        self._stages: dict[int, dict] = {}
        self.n_pool = 0
        self._use_stage(self._stage_for(1))
        self._length = 0.0
        self._kappa = 0.0
        self._params: ChainParameters | None = None
        self._contacts_current = False
        self.reset(length, kappa)

    # --- construction ----------------------------------------------------------------
    def _stage_for(self, n_segments: int) -> int:
        """Pool size of the smallest stage that holds ``n_segments``."""
        step = self.sim_config.pool_stage
        return min(self.vine.max_segments, -(-n_segments // step) * step)

    def _use_stage(self, n_pool: int) -> None:
        """Make the ``n_pool``-segment model current (compiled on first use, then kept).

        Its ``model``, ``data`` and name lookups replace the current ones; the caller
        puts the vine into it.
        """
        if n_pool == self.n_pool:
            return
        if n_pool not in self._stages:
            spec = build_spec(
                self.vine,
                self.obstacles,
                self.vine.segment_length,
                0.0,
                self.sim_config,
                contact=self.contact,
                n_pool=n_pool,
            )
            model = spec.compile()
            self._stages[n_pool] = self._lookup_ids(model, mujoco.MjData(model), n_pool)
        self.__dict__.update(self._stages[n_pool])
        mujoco.mj_resetData(self.model, self.data)

    def _lookup_ids(self, m: mujoco.MjModel, data: mujoco.MjData, n_pool: int) -> dict:
        """The model, its data, and the ids of every named element, by name."""
        ids: dict = {"model": m, "data": data, "n_pool": n_pool}
        ids["_body"] = np.array([m.body(f"segment_{i}").id for i in range(n_pool)])
        ids["_geom"] = np.array([m.geom(f"segment_{i}").id for i in range(n_pool)])
        sphere = None
        if self.contact == "ends":
            sphere = np.array([m.geom(f"contact_{i}").id for i in range(n_pool)])
        ids["_sphere"] = sphere
        collider = ids["_geom"] if sphere is None else sphere
        ids["_collider"] = collider
        jnt = np.array([m.joint(f"joint_{i}").id for i in range(n_pool)])
        ids["_jnt"] = jnt
        ids["_qadr"] = m.jnt_qposadr[jnt]
        ids["_dadr"] = m.jnt_dofadr[jnt]
        tendons = np.array([m.tendon(f"bend_{i}").id for i in range(n_pool - 1)], dtype=int)
        ids["_tendon"] = tendons
        adr = m.tendon_adr[tendons] if tendons.size else np.zeros(0, dtype=int)
        # Each bend_i wraps joint_i then joint_{i+1} (see mjcf.build_spec).
        ids["_wrap_a"] = adr
        ids["_wrap_b"] = adr + 1
        tip_body = m.body("tip").id
        ids["_tip_body"] = tip_body
        ids["_end_bodies"] = np.append(ids["_body"][1:], tip_body)
        ids["_tip_site"] = m.site("tip").id
        ids["_seg_of_geom"] = {int(g): i for i, g in enumerate(collider)}
        ids["_obstacle_of_geom"] = {
            m.geom(f"obstacle_{k}").id: k for k in range(len(self.obstacles))
        }
        ids["_contype"] = int(m.geom_contype[collider[0]])
        ids["_conaffinity"] = int(m.geom_conaffinity[collider[0]])
        ids["_force"] = np.zeros(6)
        ids["_centers"] = np.array([o.center for o in self.obstacles], dtype=float).reshape(-1, 2)
        ids["_reach"] = np.array(
            [o.radius + self.vine.robot_radius for o in self.obstacles], dtype=float
        )
        return ids

    def _apply(self, params: ChainParameters) -> None:
        """Write the per-segment constants of ``params`` into the compiled model."""
        m = self.model
        m.body_pos[self._body, 0] = params.offsets
        m.body_pos[self._tip_body, 0] = params.tip_offset
        half = 0.5 * params.edges
        m.geom_size[self._geom, 1] = half
        m.geom_pos[self._geom, 0] = half
        if self._sphere is not None:
            m.geom_pos[self._sphere, 0] = params.edges
        m.geom_contype[self._collider] = np.where(params.active, self._contype, 0)
        m.geom_conaffinity[self._collider] = np.where(params.active, self._conaffinity, 0)
        m.jnt_stiffness[self._jnt] = params.joint_stiffness
        m.qpos_spring[self._qadr] = params.joint_springref
        if self._tendon.size:
            m.tendon_stiffness[self._tendon] = params.tendon_stiffness
            m.wrap_prm[self._wrap_a] = params.tendon_coef[:, 0]
            m.wrap_prm[self._wrap_b] = params.tendon_coef[:, 1]
        self._params = params
        self._n = int(np.count_nonzero(params.active))
        # arc position of each active joint and segment end, for the motion bound
        self._s_joint = np.concatenate([[0.0], np.cumsum(params.edges[: self._n - 1])])
        self._s_end = np.cumsum(params.edges[: self._n])

    # --- state -----------------------------------------------------------------------
    def reset(self, length: float, kappa: float = 0.0) -> SettleInfo:
        """Place the vine on its free arc (``length``, target ``kappa``), then settle."""
        length = self._check_length("length", length)
        kappa = check_finite("kappa", kappa)
        self._length, self._kappa = length, kappa
        self._use_stage(self._stage_for(segments_for_length(length, self.vine.segment_length)))
        params = chain_parameters(length, kappa, self.vine, self.n_pool)
        self._apply(params)
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self._qadr] = params.joint_springref
        mujoco.mj_kinematics(self.model, self.data)
        self._check_start_clear()
        return self.settle()

    def _check_start_clear(self) -> None:
        """Raise if the free arc the vine starts on cuts into an obstacle."""
        if not self.obstacles:
            return
        pts = self.points()
        a, b = pts[:-1], pts[1:]
        ab = b - a
        for k, ob in enumerate(self.obstacles):
            c = np.array(ob.center)
            t = np.clip(np.sum((c - a) * ab, 1) / np.maximum(np.sum(ab * ab, 1), 1e-300), 0, 1)
            dist = np.linalg.norm(a + t[:, None] * ab - c, axis=1)
            if np.any(dist < ob.radius + self.vine.robot_radius - 1e-9):
                raise ValueError(
                    f"obstacles[{k}]: the initial vine (length {self._length} m, kappa "
                    f"{self._kappa} 1/m) intersects it; start shorter or move the obstacle"
                )

    def get_state(self) -> VineState:
        """A snapshot to restore with :meth:`set_state`."""
        return VineState(self._length, self._kappa, self.joint_angles())

    def set_state(self, state: VineState) -> None:
        """Restore a snapshot taken by :meth:`get_state` (velocities are zero).

        ``state.qpos`` holds at least the active joints' angles, base first.
        """
        n = segments_for_length(state.length, self.vine.segment_length)
        if np.size(state.qpos) < n:
            raise ValueError(f"state.qpos must hold {n} joint angles, got {np.size(state.qpos)}")
        self._use_stage(self._stage_for(n))
        self._length, self._kappa = state.length, state.kappa_target
        self._apply(chain_parameters(state.length, state.kappa_target, self.vine, self.n_pool))
        self.data.qpos[:] = 0.0
        self.data.qpos[self._qadr[:n]] = np.asarray(state.qpos)[:n]
        self.data.qvel[:] = 0.0
        mujoco.mj_forward(self.model, self.data)
        self._contacts_current = True

    # --- actions ---------------------------------------------------------------------
    def grow(self, ds: float) -> None:
        """Extend the vine at the tip by ``ds`` metres (does not settle).

        As an everting vine, only the tip moves: the tip segment lengthens and, past
        ``segment_length``, new segments join at the tip, leaving it along the target
        curvature. Joints already laid keep their angles.

        Raises:
            ValueError: If ``ds`` is negative/NaN or the vine would exceed ``max_length``.
        """
        ds = check_nonnegative("ds", ds)
        if ds == 0.0:
            return
        new_length = self._check_length("length + ds", self._length + ds)
        old_n = self.n_segments
        need = segments_for_length(new_length, self.vine.segment_length)
        if need > self.n_pool:  # move the vine into a larger stage
            q = self.joint_angles()
            self._use_stage(self._stage_for(need))
            self._apply(chain_parameters(self._length, self._kappa, self.vine, self.n_pool))
            self.data.qpos[self._qadr[:old_n]] = q
        params = chain_parameters(new_length, self._kappa, self.vine, self.n_pool)
        new_n = int(np.count_nonzero(params.active))
        if new_n > old_n:
            self.data.qpos[self._qadr[old_n:new_n]] = params.joint_springref[old_n:new_n]
        self._apply(params)
        self._length = new_length

    def steer(self, dkappa: float) -> None:
        """Change the target curvature of the whole body by ``dkappa`` (1/m; does not settle)."""
        self.set_target_curvature(self._kappa + check_finite("dkappa", dkappa))

    def set_target_curvature(self, kappa: float) -> None:
        """Set the target curvature kappa_t of the whole body (1/m; does not settle)."""
        kappa = check_finite("kappa", kappa)
        assert self._params is not None
        self._kappa = kappa
        springref = kappa * self._params.weights
        self.model.qpos_spring[self._qadr] = springref
        self._params.joint_springref[:] = springref

    def settle(self) -> SettleInfo:
        """Step MuJoCo from rest until the vine reaches its quasi-static equilibrium.

        Each substep is close to a Newton step on the strain energy, and MuJoCo only
        constrains contacts that exist at the start of a step: a long step could carry
        the vine into, or clean through, an obstacle it was not yet touching. So each
        substep is checked by conservative advancement: if the straight path of any
        collision point (segment ends; chord midpoints too for ``contact="chords"``)
        passes deeper than ``SimConfig.max_penetration`` into an obstacle, the substep
        is cut back (bisection on its fraction; hinge angles interpolate linearly) to
        where the vine just touches, and the next substep then respects that contact.
        """
        m, d = self.model, self.data
        d.qvel[:] = 0.0
        cfg = self.sim_config
        tol = cfg.tolerance / m.opt.timestep
        check = bool(self.obstacles)
        q_start = d.qpos.copy()
        converged = False
        k = 0
        qadr = self._qadr[: self._n]
        for k in range(1, cfg.max_substeps + 1):  # noqa: B007
            q_start[:] = d.qpos
            mujoco.mj_step(m, d)  # leaves xpos at the start of the substep
            if check and self._may_tunnel(np.abs(d.qpos[qadr] - q_start[qadr])):
                p_start = self._collision_points()
                if self._swept_clearance(p_start) < -cfg.max_penetration:
                    self._cut_back(p_start, q_start, d.qpos.copy())
                    continue
            if np.max(np.abs(d.qvel)) < tol:
                converged = True
                break
        # Positions of the final state; contacts and their forces stay those of the last
        # substep (it moved no joint by more than the tolerance) unless it was cut back.
        mujoco.mj_kinematics(m, d)
        self._contacts_current = converged
        return SettleInfo(k, converged)

    def _may_tunnel(self, dq: NDArray) -> bool:
        """Whether a segment end that starts clear of every obstacle may reach one.

        Uses the current ``xpos`` (the substep's start) and a bound on each end's motion:
        a hinge turning by dq_j moves a point s further along the body by at most
        ``dq_j * s``. Ends already in contact are held by MuJoCo's contact constraint.
        """
        if self.contact != "ends":
            return True  # chord midpoints: keep the plain swept test
        pts = self.data.xpos[self._end_bodies[: self._n], :2]
        dx = pts[:, 0] - self._centers[:, :1]
        dy = pts[:, 1] - self._centers[:, 1:]
        clear = np.sqrt(dx * dx + dy * dy) - self._reach[:, None]  # (obstacle, end)
        # bound_i = sum_{j <= i} dq_j (s_end_i - s_joint_j)
        bound = self._s_end * np.cumsum(dq) - np.cumsum(dq * self._s_joint)
        return bool(np.any((clear > 0.0) & (clear < bound + self.sim_config.max_penetration)))

    def _collision_points(self) -> NDArray:
        """Points whose paths are checked for tunnelling, from the current ``xpos``.

        Segment ends 1..n: an inactive segment's body sits at the tip, so the ends are
        the origins of bodies ``segment_1 .. segment_n`` (``tip`` for a full pool).
        """
        pts = self.data.xpos[self._end_bodies[: self.n_segments], :2]
        if self.contact == "chords":
            ends = np.vstack([np.zeros((1, 2)), pts])
            pts = np.vstack([pts, 0.5 * (ends[:-1] + ends[1:])])
        return pts

    def _clearance(self, pts: NDArray) -> float:
        """Least distance (m) from ``pts`` to any obstacle's safe circle."""
        dx = pts[:, 0] - self._centers[:, :1]
        dy = pts[:, 1] - self._centers[:, 1:]
        return float((np.sqrt(dx * dx + dy * dy) - self._reach[:, None]).min())

    def _swept_clearance(self, p_start: NDArray) -> float:
        """Least new clearance (m) of the straight paths from ``p_start`` to the points at ``qpos``.

        Per point, the closest approach of its path to each obstacle's safe circle,
        measured from the point's own starting depth when it already rests in contact
        (its soft-contact penetration is not new).
        """
        mujoco.mj_kinematics(self.model, self.data)
        p_end = self._collision_points()
        if p_end.shape != p_start.shape:
            return np.inf
        sx, sy = (p_end - p_start).T
        rx = self._centers[:, :1] - p_start[:, 0]
        ry = self._centers[:, 1:] - p_start[:, 1]
        reach = self._reach[:, None]
        t = np.clip((rx * sx + ry * sy) / (sx * sx + sy * sy + 1e-300), 0.0, 1.0)
        dx, dy = rx - t * sx, ry - t * sy
        swept = np.sqrt(dx * dx + dy * dy) - reach
        start = np.sqrt(rx * rx + ry * ry) - reach
        return float((swept - np.minimum(start, 0.0)).min())

    def _cut_back(self, p_start: NDArray, q_from: NDArray, q_to: NDArray) -> None:
        """Move along ``q_from -> q_to`` to where the swept vine just touches an obstacle.

        Bisection on the fraction of the substep for a new depth within a twentieth of
        ``max_penetration``: the contact then starts almost exactly at the surface and
        the soft constraint has little left to push out. Deeper is too far; clear of
        every obstacle is not far enough (the next substep would jump in again).
        """
        d = self.data
        limit = -_CUT_BACK_WINDOW * self.sim_config.max_penetration
        lo, hi = 0.0, 1.0
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            d.qpos[:] = q_from + mid * (q_to - q_from)
            clearance = self._swept_clearance(p_start)
            if clearance < limit:
                hi = mid
            elif clearance > 0.0:
                lo = mid
            else:
                break
        else:
            d.qpos[:] = q_from + lo * (q_to - q_from)
        d.qvel[:] = 0.0

    def ramp_target_curvature(self, kappa: float, steps: int = 20) -> list[SettleInfo]:
        """Quasi-static continuation: ramp kappa_t to ``kappa`` in ``steps`` equal increments.

        Each increment settles; this is the protocol of the paper's obstacle figure.
        """
        kappa = check_finite("kappa", kappa)
        if int(steps) != steps or steps < 1:
            raise ValueError(f"steps must be an integer >= 1, got {steps!r}")
        start = self._kappa
        infos = []
        for k in range(1, int(steps) + 1):
            self.set_target_curvature(start + (kappa - start) * k / steps)
            infos.append(self.settle())
        return infos

    def step(self, ds: float = 0.0, dkappa: float = 0.0) -> SettleInfo:
        """One control step: grow by ``ds``, steer by ``dkappa``, settle."""
        self.grow(ds)
        self.steer(dkappa)
        return self.settle()

    # --- queries ---------------------------------------------------------------------
    @property
    def length(self) -> float:
        """Current length s (m)."""
        return self._length

    @property
    def target_curvature(self) -> float:
        """Current target curvature kappa_t (1/m)."""
        return self._kappa

    @property
    def n_segments(self) -> int:
        """Number of active segments."""
        return self._n

    def joint_angles(self) -> NDArray[np.float64]:
        """Angles q_i of the active joints (rad), base first."""
        return self.data.qpos[self._qadr[: self.n_segments]].copy()

    def curvatures(self) -> NDArray[np.float64]:
        """Discrete curvature ``q_i / w_i`` at each active joint (1/m), base first."""
        assert self._params is not None
        n = self.n_segments
        return self.data.qpos[self._qadr[:n]] / self._params.weights[:n]

    def points(self) -> NDArray[np.float64]:
        """Backbone points: each active segment's start, then the tip; shape (n + 1, 2)."""
        n = self.n_segments
        pts = np.empty((n + 1, 2))
        pts[:n] = self.data.xpos[self._body[:n], :2]
        pts[n] = self.data.site_xpos[self._tip_site, :2]
        return pts

    def tip(self) -> NDArray[np.float64]:
        """Tip position (x, y) in metres."""
        return self.data.site_xpos[self._tip_site, :2].copy()

    def tip_heading(self) -> float:
        """Heading of the tip segment (rad from +x toward +y)."""
        return float(np.sum(self.joint_angles()))

    def contacts(self) -> list[dict]:
        """Active contacts: ``{"segment", "obstacle", "normal_force_N", "distance_m", "point"}``.

        ``segment`` i touches with its end (``contact="ends"``) or its capsule.
        """
        m, d = self.model, self.data
        if not self._contacts_current:
            mujoco.mj_forward(m, d)
            self._contacts_current = True
        out = []
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = int(c.geom[0]), int(c.geom[1])
            seg = self._seg_of_geom.get(g1, self._seg_of_geom.get(g2))
            ob = self._obstacle_of_geom.get(g1, self._obstacle_of_geom.get(g2))
            if seg is None or ob is None:
                continue
            mujoco.mj_contactForce(m, d, i, self._force)
            out.append(
                {
                    "segment": int(seg),
                    "obstacle": int(ob),
                    "normal_force_N": float(self._force[0]),
                    "distance_m": float(c.dist),
                    "point": [float(c.pos[0]), float(c.pos[1])],
                }
            )
        return out

    def warnings(self) -> dict[str, int]:
        """MuJoCo warnings raised so far (name -> count); empty when none."""
        out = {}
        for i, w in enumerate(self.data.warning):
            if w.number:
                out[mujoco.mjtWarning(i).name] = int(w.number)
        return out

    def export(self, path: str) -> str:
        """Write the current vine (its equilibrium as keyframe ``current``) as standalone MJCF."""
        return str(
            export_model(
                path,
                self.vine,
                self.obstacles,
                self._length,
                self._kappa,
                qpos=np.pad(self.joint_angles(), (0, self.vine.max_segments - self.n_segments)),
                sim=self.sim_config,
                contact=self.contact,
            )
        )

    # --- helpers ---------------------------------------------------------------------
    def _check_length(self, name: str, length: float) -> float:
        length = check_positive(name, length)
        if length > self.vine.max_length + _LENGTH_EPS:
            raise ValueError(
                f"{name} must be <= max_length = {self.vine.max_length} m, got {length} m"
            )
        return min(length, self.vine.max_length)
