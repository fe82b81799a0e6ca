"""The spatial vine's answers to the tip-growth rule (a base of VineSim3D).

:func:`vine_mujoco.core.growth.grow_step` asks a model for its safe zones, the tip's gap
to them, one round's plan and whether the tip is jammed; :class:`TipRule3D` gives them for
spheres, cylinders and boxes (:mod:`vine_mujoco.core.growth3d`). Zones are named by their
index into the sim's obstacles (``circles()`` returns those indices and the safe radii
``r_o + r_r``, which bound the sliding increment). Lengths in m.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import VineConfig, segments_for_length
from vine_mujoco.config.obstacles3d import SceneObstacle3D
from vine_mujoco.core.geometry3d import signed_distances
from vine_mujoco.core.growth import Tolerances, increment
from vine_mujoco.core.growth3d import first_touch, slide_direction, stalls, touching
from vine_mujoco.core.sliding import stall_bound
from vine_mujoco.physics.chain import chain_parameters
from vine_mujoco.physics.hinges3d import hinge_rotation, k1_first, rest_angles3d


class TipRule3D:
    """``GrowthModel``'s zone queries and round plan in 3D (a base of ``VineSim3D``)."""

    vine: VineConfig
    obstacles: tuple[SceneObstacle3D, ...]
    tol: Tolerances
    _zones: NDArray[np.int64]
    _reach: NDArray[np.float64]
    _rows: NDArray[np.float64]

    def circles(self) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """What the tip must not grow into: zone indices (K,) and safe radii (K,) (m)."""
        return self._zones, self._reach

    def _zone_obstacles(self, zones: NDArray) -> tuple[SceneObstacle3D, ...]:
        return tuple(self.obstacles[int(i)] for i in zones)

    def tip_gap(self, zones: NDArray, reach: NDArray) -> float:  # noqa: ARG002 (the protocol's)
        """The least clearance of the tip from the zones (m; ``inf``: none)."""
        if len(zones) == 0:
            return math.inf
        gap = signed_distances(self.tip()[None], self._rows[np.asarray(zones)])
        return float(gap.min()) - self.vine.robot_radius

    def _tip_frame(self) -> NDArray[np.float64]:
        """The tip segment's frame (3, 3): columns its chord, its y and z axes."""
        return self.data.xmat[self._body[self._n - 1]].reshape(3, 3).copy()

    def push_heading(self) -> NDArray[np.float64]:
        """The direction the growing tip pushes along (unit, world frame).

        The tangent at the tip of the arc the chain discretises: the tip chord turned on
        by half its joint's turn times ``e_n / w_n`` (the chord of an arc lags its end
        tangent by half the arc's turn), as in 2D.
        """
        pts = self.points()
        n = self._n
        chord = pts[n] - pts[n - 1]
        chord /= np.linalg.norm(chord)
        before = (pts[n - 1] - pts[n - 2]) if n >= 2 else self.base.rotation[:, 0]
        before = before / np.linalg.norm(before)
        axis = np.cross(before, chord)
        side = float(np.linalg.norm(axis))
        if side < 1e-15:
            return chord
        axis /= side
        theta = math.atan2(side, float(before @ chord))
        p = self._params
        extra = 0.5 * theta * float(p.edges[n - 1]) / float(p.weights[n - 1])
        c, s = math.cos(extra), math.sin(extra)
        return chord * c + np.cross(axis, chord) * s

    def growth_path(self, ds: float) -> NDArray[np.float64]:
        """The points the tip passes growing by ``ds`` with the body as it is (from the tip).

        The tip segment lengthens along its chord; new segments leave at their rest
        angles, as :meth:`grow` lays them.
        """
        v = self.vine
        n, p = self._n, self._params
        new_length = min(self._length + ds, v.max_length)
        need = segments_for_length(new_length, v.segment_length)
        frame = self._tip_frame()
        pos = self.tip()
        path = [pos.copy()]
        extend = min(ds, v.segment_length - float(p.edges[n - 1]))
        if extend > 0.0:
            pos = pos + extend * frame[:, 0]
            path.append(pos.copy())
        if need > n:
            q = chain_parameters(new_length, 0.0, v, v.max_segments)
            rest = rest_angles3d(self._k, q.edges[:need])
            for j in range(n, need):
                frame = frame @ hinge_rotation(rest[j, 0], rest[j, 1], k1_first(j))
                pos = pos + float(q.edges[j]) * frame[:, 0]
                path.append(pos.copy())
        return np.array(path)

    def plan_round(
        self,
        left: float,
        zones: NDArray,
        reach: NDArray,
        friction: float,
        growth_increment: float,
        last: bool,
    ) -> tuple[bool, float, bool]:
        """One round's plan of the growth rule: ``(near, u, blocked)``.

        Not near (the tip farther than ``left`` from every zone, to ``tol.contact``): grow
        ``left``. Touching zones (within ``tol.contact``): stall if the push heading's
        projection onto the cone of admissible directions is within the friction cone;
        else slide by at most :func:`~vine_mujoco.core.growth.increment`. The growth stops
        at its first touch of another zone, along the growth path and along the straight
        slide.
        """
        r, tol = self.vine.robot_radius, self.tol
        obs = self._zone_obstacles(zones)
        tip = self.tip()
        if not obs or self.tip_gap(zones, reach) > left + tol.contact:
            return False, left, False
        touched, normals = touching(tip, obs, r, tol.contact)
        others = tuple(o for i, o in enumerate(obs) if i not in set(touched.tolist()))
        slide = None
        if touched.size:
            slide = slide_direction(self.push_heading(), normals)
            if float(np.linalg.norm(slide)) <= stall_bound(friction):
                return True, 0.0, True
        if last:
            return True, 0.0, True
        u = min(left, first_touch(self.growth_path(left), others, r))
        if slide is not None:
            u = min(u, increment(growth_increment, np.asarray(reach)[touched]))
            ray = np.array([tip, tip + u * slide / np.linalg.norm(slide)])
            u = min(u, first_touch(ray, others, r))
        if u <= tol.length_eps:
            return True, 0.0, True
        return True, u, False


def jammed3d(model: TipRule3D, friction: float) -> bool:
    """Whether the tip is wedged: touching two or more zones (to ``tol.jam``) and stalled."""
    zones, _ = model.circles()
    if zones.size < 2:
        return False
    obs = model._zone_obstacles(zones)  # noqa: SLF001 (the rule's own model)
    touched, normals = touching(model.tip(), obs, model.vine.robot_radius, model.tol.jam)
    if touched.size < 2:
        return False
    return stalls(model.push_heading(), normals, friction)


__all__ = ["TipRule3D", "jammed3d"]
