"""Configuration: frozen dataclasses that validate themselves, parsed once and passed down.

* :mod:`~vine_mujoco.config.checks`: the validators (``ValueError`` naming the value);
* :mod:`~vine_mujoco.config.physical`: the vine (:class:`VineConfig`), the MuJoCo
  solver (:class:`SimConfig`) and shape queries;
* :mod:`~vine_mujoco.config.obstacles`: circles and walls, the base pose
  (:class:`BasePose`) and their checks;
* :mod:`~vine_mujoco.config.scene`: scenes of circles and walls (:class:`Scene`), read
  from and written to YAML, and the shipped ones (``paper``);
* :mod:`~vine_mujoco.config.obstacles3d` and :mod:`~vine_mujoco.config.scene3d`: spheres,
  cylinders and boxes, the 3D base pose (:class:`~vine_mujoco.config.obstacles3d.BasePose3D`)
  and 3D scene files (``dimension: 3``);
* :mod:`~vine_mujoco.config.task`: the navigation task (:class:`NavConfig`) and its
  goal curriculum;
* :mod:`~vine_mujoco.config.training`: training presets (:class:`TrainingConfig`);
* :mod:`~vine_mujoco.config.trial`: recorded trials of a vine (:class:`Trial`), and
  :mod:`~vine_mujoco.config.trial_files` their files (the public DiffVine format, an npz
  format of ours);
* :mod:`~vine_mujoco.config.schema`: typed parsing of YAML mappings into these
  dataclasses, with errors naming the key path (``eval.frequency``);
* :mod:`~vine_mujoco.config.outputs`: output paths checked before the work, files
  written atomically.

Every physical quantity is in SI units (m, 1/m, rad, s). Nothing is clamped.
"""

from vine_mujoco.config.checks import (
    check_finite,
    check_int_at_least,
    check_length,
    check_nonnegative,
    check_positive,
)
from vine_mujoco.config.obstacles import (
    PAPER_OBSTACLE,
    BasePose,
    Obstacle,
    SceneObstacle,
    Wall,
    as_obstacles,
    check_obstacles_clear_of_base,
)
from vine_mujoco.config.physical import (
    ShapeQuery,
    SimConfig,
    VineConfig,
    edge_lengths,
    segments_for_length,
)
from vine_mujoco.config.scene import Scene, as_scene, load_scene

__all__ = [
    "PAPER_OBSTACLE",
    "BasePose",
    "Obstacle",
    "Scene",
    "SceneObstacle",
    "ShapeQuery",
    "SimConfig",
    "VineConfig",
    "Wall",
    "as_obstacles",
    "as_scene",
    "check_finite",
    "check_int_at_least",
    "check_nonnegative",
    "check_obstacles_clear_of_base",
    "check_length",
    "check_positive",
    "edge_lengths",
    "load_scene",
    "segments_for_length",
]
