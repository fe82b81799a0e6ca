"""Offscreen rendering of the vine scene with ``mujoco.Renderer``.

Both backends draw the same MJCF: the MuJoCo backend its own simulator, the analytic
backend a :class:`~vine_mujoco.physics.sim.VineSim` whose joints are posed onto the analytic
backbone. The goal is the ``goal`` mocap body; the tip's trail is drawn as small
spheres added to the scene.

The simulator's MJCF is laid in the vine's frame. At the default base pose the frame is
the ``top`` camera's; at another pose a free camera looks straight down on the same
point of the vine's frame, ``TOP_LOOKAT``, from the same height, turned so that the
image's axes are the world's (x to the right, y up): the frame shows the world around
the vine's workspace.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import edge_lengths
from vine_mujoco.config.obstacles import BasePose
from vine_mujoco.physics.mjcf import chain_parameters
from vine_mujoco.physics.sim import VineSim, VineState
from vine_mujoco.reference.arcs import backbone_at

TRAIL_RGBA = np.array([0.95, 0.6, 0.05, 1.0], dtype=np.float32)
TOP_LOOKAT = (2.0, 0.0, 0.0)
"""Where the ``top`` camera (``physics/assets/base.xml``) looks, in the vine's frame (m)."""
TOP_DISTANCE = 11.5
"""The ``top`` camera's height above the plane (m)."""


def world_camera(base: BasePose) -> mujoco.MjvCamera:
    """A free camera over ``TOP_LOOKAT`` whose image has the world's axes at ``base``.

    Straight down (elevation -90 degrees), the image's up is the horizontal direction
    ``(cos azimuth, sin azimuth)`` of the vine's frame: world +y is ``(sin h, cos h)``
    there, so the azimuth is ``90 - h`` degrees (h the base's heading).
    """
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = TOP_LOOKAT
    cam.distance = TOP_DISTANCE
    cam.elevation = -90.0
    cam.azimuth = 90.0 - math.degrees(base.heading)
    return cam


def joint_angles_through(points: NDArray) -> NDArray:
    """Hinge angles of a chain whose joints sit at ``points`` (base first, tip last)."""
    d = np.diff(points, axis=0)
    psi = np.unwrap(np.arctan2(d[:, 1], d[:, 0]))
    return np.diff(np.concatenate([[0.0], psi]))


class SceneRenderer:
    """Renders a :class:`VineSim` scene from its ``top`` camera, with goal and trail.

    Args:
        sim: The scene (its MJCF in the vine's frame).
        width: Frame width (pixels).
        height: Frame height (pixels).
        base: The base pose: the default renders from the ``top`` camera, another from
            :func:`world_camera` (the world's axes).
    """

    def __init__(
        self, sim: VineSim, width: int = 640, height: int = 480, base: BasePose | None = None
    ) -> None:
        self.sim = sim
        self.width, self.height = width, height
        self._camera = None if base is None or base.identity else world_camera(base)
        # One mujoco.Renderer per pool stage the simulator has used (see VineSim).
        self._renderers: dict[int, mujoco.Renderer] = {}

    def close(self) -> None:
        """Free the OpenGL contexts."""
        for r in self._renderers.values():
            r.close()
        self._renderers.clear()

    def pose_analytic(self, length: float, kappa: float, kappas: NDArray | None = None) -> None:
        """Pose the simulator's joints onto the analytic vine (no physics)."""
        params = chain_parameters(length, kappa, self.sim.vine)
        n = int(np.count_nonzero(params.active))
        arc = np.concatenate([[0.0], np.cumsum(params.edges[:n])])
        # the analytic vine's arcs are laid as the chain's segments (AnalyticVine)
        deltas = None if kappas is None else edge_lengths(length, self.sim.vine.segment_length)
        q = joint_angles_through(backbone_at(arc, kappa, kappas, length, deltas))
        self.sim.set_state(VineState(length, kappa, q))

    def render(self, goal: NDArray, trail: list[NDArray]) -> NDArray[np.uint8]:
        """An RGB frame (height, width, 3) of the current scene.

        ``goal`` and the ``trail`` of tips are in the vine's frame (m).
        """
        m, d = self.sim.model, self.sim.data
        renderer = self._renderers.get(self.sim.n_pool)
        if renderer is None or renderer.model is not m:
            renderer = mujoco.Renderer(m, height=self.height, width=self.width)
            self._renderers[self.sim.n_pool] = renderer
        d.mocap_pos[m.body_mocapid[m.body("goal").id], :2] = goal
        mujoco.mj_kinematics(m, d)
        camera = m.camera("top").id if self._camera is None else self._camera
        renderer.update_scene(d, camera=camera)
        scene = renderer.scene
        radius = 0.5 * self.sim.vine.robot_radius
        room = scene.maxgeom - scene.ngeom
        for p in trail[max(0, len(trail) - room) :] if room > 0 else []:
            mujoco.mjv_initGeom(
                scene.geoms[scene.ngeom],
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=np.array([radius, 0.0, 0.0]),
                pos=np.array([p[0], p[1], 0.0]),
                mat=np.eye(3).ravel(),
                rgba=TRAIL_RGBA,
            )
            scene.ngeom += 1
        return renderer.render()
