"""Offscreen rendering of the spatial vine's scene with ``mujoco.Renderer``.

:class:`Scene3DRenderer` draws one scene model of its own (not the simulator's): a
chequered floor under everything, a shadow-casting light, the obstacles (spheres,
cylinders as the capsules MuJoCo collides with, turned boxes), the base, and the goal
as a green ball of radius ``d_max`` on a thin stem to the floor. The vine itself is
drawn each frame from its backbone points, as capsules of radius ``r_r`` between
neighbouring segment ends, with small spheres along the tip's trail: so both backends
(``VineSim3D`` and ``AnalyticVine3D``, whose ``points()`` are the same kind of read-out)
are drawn the same way, and the model never changes while the vine grows.

The camera is a free perspective camera at a fixed azimuth and elevation relative to
the base's heading (a three-quarter view from the base's right side, from above). It
frames every point of interest (the vine's points, each obstacle's bounding box, the
goal, the base): the distance that fits them all in the field of view with a margin is
computed exactly by projection; as the vine grows the look-at point and distance move
a fraction :data:`SMOOTHING` of the way toward the new framing each frame, never closer
than the distance that keeps every point in view. The floor sits :data:`FLOOR_GAP` below
the lowest point and only ever moves down within an episode.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import mujoco
import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.checks import MAX_HEIGHT, MAX_WIDTH, check_frame_size
from vine_mujoco.config.obstacles3d import BasePose3D, Box, Cylinder, SceneObstacle3D, Sphere

SMOOTHING = 0.3
"""The fraction of the way the camera moves toward its new framing each frame."""
MARGIN = 0.88
"""The share of the field of view the framed points may fill (each axis)."""
FLOOR_GAP = 0.25
"""The floor's distance below the lowest point of interest (m)."""
AZIMUTH_OFFSET = -20.0
"""The camera's azimuth relative to the base's heading (degrees): from the right, behind."""
ELEVATION = -35.0
"""The camera's elevation (degrees; negative looks down)."""
SHADOW_SIZE = 2048
"""The largest shadow map (pixels); a frame gets the power of two >= twice its larger side."""

VINE_RGBA = np.array([0.85, 0.22, 0.15, 1.0], dtype=np.float32)
TIP_RGBA = np.array([1.0, 0.85, 0.1, 1.0], dtype=np.float32)
TRAIL_RGBA = np.array([0.95, 0.6, 0.05, 1.0], dtype=np.float32)
STEM_RGBA = np.array([0.05, 0.6, 0.15, 0.6], dtype=np.float32)

_SCENE_XML = f"""
<mujoco model="vine3d_view">
  <visual>
    <global offwidth="{MAX_WIDTH}" offheight="{MAX_HEIGHT}" fovy="45"/>
    <quality shadowsize="{SHADOW_SIZE}" offsamples="4"/>
    <headlight ambient="0.2 0.2 0.2" diffuse="0.25 0.25 0.25" specular="0.05 0.05 0.05"/>
    <map znear="0.01" zfar="200" shadowclip="1.5"/>
  </visual>
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.75 0.85 0.95" rgb2="1 1 1"
             width="256" height="256"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.86 0.86 0.84"
             rgb2="0.76 0.76 0.74" width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="80 80"/>
    <material name="obstacle" rgba="0.2 0.38 0.8 1" specular="0.3" shininess="0.4"/>
    <material name="base" rgba="0.25 0.25 0.25 1"/>
    <material name="goal" rgba="0.05 0.65 0.2 0.85"/>
  </asset>
  <worldbody>
    <light name="sun" mode="fixed" directional="true" castshadow="true"
           pos="0 0 20" dir="0.3 0.2 -1" diffuse="0.75 0.75 0.75" specular="0.2 0.2 0.2"/>
    <body name="floor" mocap="true">
      <geom name="floor" type="plane" size="80 80 0.1" material="grid"
            contype="0" conaffinity="0"/>
    </body>
    <body name="goal" mocap="true">
      <geom name="goal" type="sphere" size="0.1" material="goal" contype="0"
            conaffinity="0"/>
    </body>
    <body name="base">
      <geom name="base" type="box" pos="-0.1 0 0" size="0.1 0.15 0.08" material="base"
            contype="0" conaffinity="0"/>
    </body>
  </worldbody>
</mujoco>
"""


def _quat_of(rotation: NDArray) -> list[float]:
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(rotation, dtype=float).ravel())
    return quat.tolist()


def obstacle_corners(ob: SceneObstacle3D) -> NDArray[np.float64]:
    """The 8 corners (8, 3) of a box that holds the obstacle (world frame, m)."""
    signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
    if isinstance(ob, Box):
        c, s = math.cos(ob.yaw), math.sin(ob.yaw)
        rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        return np.array(ob.center) + (signs * np.array(ob.half)) @ rot.T
    ends = np.array(ob.axis, dtype=float).reshape(2, 3)  # a sphere: its centre twice
    lo, hi = ends.min(axis=0) - ob.radius, ends.max(axis=0) + ob.radius
    return 0.5 * (lo + hi) + signs * 0.5 * (hi - lo)


def shadow_size(width: int, height: int) -> int:
    """The shadow map's size for a frame: the power of two >= twice its larger side (256..)."""
    return min(SHADOW_SIZE, max(256, 1 << (2 * max(width, height) - 1).bit_length()))


def scene_model(
    obstacles: Sequence[SceneObstacle3D],
    base: BasePose3D,
    goal_radius: float,
    shadows: int = SHADOW_SIZE,
) -> mujoco.MjModel:
    """The view's model: floor, light, base, goal (radius ``goal_radius``), obstacles.

    ``shadows``: the shadow map's size (pixels).
    """
    spec = mujoco.MjSpec.from_string(_SCENE_XML)
    spec.compiler.degree = False
    spec.visual.quality.shadowsize = shadows
    body = spec.body("base")
    body.pos = base.position.tolist()
    body.quat = _quat_of(base.rotation)
    spec.geom("goal").size = [goal_radius, 0.0, 0.0]
    for k, ob in enumerate(obstacles):
        shape: dict = {"name": f"obstacle_{k}", "material": "obstacle"}
        if isinstance(ob, Sphere):
            shape |= {"type": mujoco.mjtGeom.mjGEOM_SPHERE, "pos": [ob.x, ob.y, ob.z]}
            shape["size"] = [ob.r, 0.0, 0.0]
        elif isinstance(ob, Cylinder):  # the capsule MuJoCo collides with (round ends)
            shape |= {"type": mujoco.mjtGeom.mjGEOM_CAPSULE, "fromto": list(ob.axis)}
            shape["size"] = [ob.r, 0.0, 0.0]
        elif isinstance(ob, Box):
            half = 0.5 * ob.yaw
            shape |= {"type": mujoco.mjtGeom.mjGEOM_BOX, "pos": list(ob.center)}
            shape |= {"size": list(ob.half), "quat": [math.cos(half), 0, 0, math.sin(half)]}
        else:
            raise ValueError(f"obstacles[{k}] must be a Sphere, a Cylinder or a Box, got {ob!r}")
        spec.worldbody.add_geom(contype=0, conaffinity=0, **shape)
    return spec.compile()


class Scene3DRenderer:
    """Renders the spatial vine among its obstacles, with goal, trail, floor and shadows.

    Args:
        obstacles: The scene's obstacles (world frame; checked by the env).
        base: The base pose (sets the camera's azimuth: :data:`AZIMUTH_OFFSET` from the
            heading's horizontal direction).
        robot_radius: The vine's radius r_r (m): its capsules' radius.
        goal_radius: The goal ball's radius (m; the env's ``d_max``).
        width: Frame width (pixels, 16..1280).
        height: Frame height (pixels, 16..960).

    Raises:
        ValueError: For a frame size out of range.
    """

    def __init__(
        self,
        obstacles: Sequence[SceneObstacle3D],
        base: BasePose3D,
        robot_radius: float,
        goal_radius: float,
        width: int = 640,
        height: int = 480,
    ) -> None:
        check_frame_size(width, height)
        self.width, self.height = width, height
        self.base, self.robot_radius = base, robot_radius
        self.model = scene_model(obstacles, base, goal_radius, shadow_size(width, height))
        self.data = mujoco.MjData(self.model)
        self._renderer: mujoco.Renderer | None = None
        self._fixed = np.vstack(
            [base.position[None, :]] + [obstacle_corners(ob) for ob in obstacles]
        )
        h = base.rotation[:, 0]
        heading = math.degrees(math.atan2(h[1], h[0])) if abs(h[2]) < 1 - 1e-9 else 0.0
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.camera.azimuth = heading + 90.0 + AZIMUTH_OFFSET
        self.camera.elevation = ELEVATION
        self._floor = math.inf
        self._framed = False

    def close(self) -> None:
        """Free the OpenGL context."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def restart(self) -> None:
        """Forget the camera and floor of the last episode (the next frame frames anew)."""
        self._floor = math.inf
        self._framed = False

    # --- framing -------------------------------------------------------------------------
    def _axes(self) -> tuple[NDArray, NDArray, NDArray]:
        """The camera's forward, right and up unit vectors (MuJoCo's free camera)."""
        az, el = math.radians(self.camera.azimuth), math.radians(self.camera.elevation)
        fwd = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
        right = np.array([math.sin(az), -math.cos(az), 0.0])
        return fwd, right, np.cross(right, fwd)

    def fit_distance(self, lookat: NDArray, points: NDArray) -> float:
        """The least camera distance (m) at which ``points`` fill at most :data:`MARGIN`."""
        fwd, right, up = self._axes()
        ty = math.tan(math.radians(0.5 * self.model.vis.global_.fovy)) * MARGIN
        tx = ty * self.width / self.height
        q = points - lookat
        need = np.maximum(np.abs(q @ right) / tx, np.abs(q @ up) / ty) - q @ fwd
        return float(max(need.max(), 0.5))

    def frame(self, points: NDArray) -> None:
        """Move the camera toward framing ``points`` (the first call frames them at once)."""
        lo, hi = points.min(axis=0), points.max(axis=0)
        target = 0.5 * (lo + hi)
        if self._framed:
            lookat = self.camera.lookat + SMOOTHING * (target - self.camera.lookat)
            dist = self.camera.distance
            dist += SMOOTHING * (self.fit_distance(target, points) - dist)
            dist = max(dist, self.fit_distance(lookat, points))
        else:
            lookat, dist = target, self.fit_distance(target, points)
        self.camera.lookat[:] = lookat
        self.camera.distance = dist
        self._framed = True

    def _light(self, points: NDArray) -> None:
        """Aim the sun's shadow map at ``points``.

        MuJoCo sizes a directional light's shadow map from the model's ``stat.extent``
        (times ``shadowclip``): set it to the points' diagonal and place the light
        upwind of their centre, so that every shadow falls inside the map.
        """
        m = self.model
        lo, hi = points.min(axis=0), points.max(axis=0)
        extent = max(float(np.linalg.norm(hi - lo)), 2.0)
        sun = m.light("sun").id
        direction = m.light_dir[sun] / np.linalg.norm(m.light_dir[sun])
        m.stat.extent = extent
        m.light_pos[sun] = 0.5 * (lo + hi) - 2.0 * extent * direction

    # --- drawing -------------------------------------------------------------------------
    def render(
        self, points: NDArray, goal: NDArray, trail: Sequence[NDArray] = ()
    ) -> NDArray[np.uint8]:
        """An RGB frame (height, width, 3) of the vine with backbone ``points``.

        Args:
            points: Segment ends (n + 1, 3), base first (world frame, m).
            goal: The goal (3,) (world frame, m).
            trail: Earlier tip positions (world frame, m), drawn as small spheres.
        """
        m, d = self.model, self.data
        points = np.asarray(points, dtype=float)
        goal = np.asarray(goal, dtype=float)
        r = self.robot_radius
        interest = np.vstack([self._fixed, points - r, points + r, goal[None, :]])
        self._floor = min(self._floor, float(interest[:, 2].min()) - FLOOR_GAP)
        floor = m.body_mocapid[m.body("floor").id]  # a mocap body: world geoms stay put
        d.mocap_pos[floor] = [*self.base.position[:2], self._floor]
        d.mocap_pos[m.body_mocapid[m.body("goal").id]] = goal
        self.frame(interest)
        self._light(interest)
        mujoco.mj_kinematics(m, d)
        mujoco.mj_camlight(m, d)  # the light's world pose (mj_kinematics leaves it)
        if self._renderer is None:
            self._renderer = mujoco.Renderer(m, height=self.height, width=self.width)
        self._renderer.update_scene(d, camera=self.camera)
        scene = self._renderer.scene
        floor_point = np.array([goal[0], goal[1], self._floor])
        self._add(scene, mujoco.mjtGeom.mjGEOM_CAPSULE, 0.012, goal, floor_point, STEM_RGBA)
        for a, b in zip(points[:-1], points[1:], strict=True):
            self._add(scene, mujoco.mjtGeom.mjGEOM_CAPSULE, r, a, b, VINE_RGBA)
        self._add(scene, mujoco.mjtGeom.mjGEOM_SPHERE, 0.6 * r, points[-1], None, TIP_RGBA)
        for p in list(trail)[-(scene.maxgeom - scene.ngeom) :]:
            self._add(scene, mujoco.mjtGeom.mjGEOM_SPHERE, 0.3 * r, p, None, TRAIL_RGBA)
        return self._renderer.render()

    @staticmethod
    def _add(scene, kind, size: float, a: NDArray, b: NDArray | None, rgba: NDArray) -> None:
        """Append one sphere (at ``a``) or capsule (``a`` to ``b``) to ``scene``, if room."""
        if scene.ngeom >= scene.maxgeom:
            return
        g = scene.geoms[scene.ngeom]
        pos = np.asarray(a, dtype=float)
        mujoco.mjv_initGeom(g, kind, np.array([size, 0, 0]), pos, np.eye(3).ravel(), rgba)
        if b is not None:
            mujoco.mjv_connector(g, kind, size, pos, np.asarray(b, dtype=float))
        scene.ngeom += 1


__all__ = [
    "Scene3DRenderer",
    "check_frame_size",
    "obstacle_corners",
    "scene_model",
    "shadow_size",
]
