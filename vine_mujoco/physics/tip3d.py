"""The MuJoCo vine's tip for the tip-growth rule (a base of VineSim3D).

:func:`vine_mujoco.core.growth.grow_step` asks a model for its safe zones, the tip's gap
to them, one round's plan and whether the tip is jammed; the shared
:class:`~vine_mujoco.core.growth3d.TipZones3D` answers them for spheres, cylinders and
boxes from the tip, the push heading and the growth path, which :class:`TipRule3D` reads
off the MuJoCo chain. Lengths in m.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import segments_for_length
from vine_mujoco.core.growth3d import TipZones3D, jammed3d
from vine_mujoco.physics.chain import chain_parameters
from vine_mujoco.physics.hinges3d import hinge_rotation, k1_first, rest_angles3d


class TipRule3D(TipZones3D):
    """The MuJoCo chain's push heading and growth path (a base of ``VineSim3D``)."""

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


__all__ = ["TipRule3D", "jammed3d"]
