"""vine_mujoco: soft growing (vine) robots in MuJoCo, validated against the paper's models.

Layers, lowest first: :mod:`~vine_mujoco.config`; the analytic reference
(:mod:`~vine_mujoco.kinematics`, :mod:`~vine_mujoco.interaction`); the MuJoCo model
(:mod:`~vine_mujoco.mjcf`, :mod:`~vine_mujoco.sim`); where they meet
(:mod:`~vine_mujoco.shape`, :mod:`~vine_mujoco.fidelity`, :mod:`~vine_mujoco.envs`);
:mod:`~vine_mujoco.cli`. Importing the package registers ``vine_mujoco/VineNav-v0``.
"""

import os

# MuJoCo reads MUJOCO_GL when it is imported: render offscreen through EGL when the
# user chose nothing and there is no display.
if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"

from vine_mujoco.config import PAPER_OBSTACLE  # noqa: E402, Obstacle, ShapeQuery, SimConfig, VineConfig
from vine_mujoco.envs import ENV_ID, register_envs  # noqa: E402

register_envs()

__version__ = "0.1.0"

__all__ = [
    "ENV_ID",
    "PAPER_OBSTACLE",
    "Obstacle",
    "ShapeQuery",
    "SimConfig",
    "VineConfig",
    "__version__",
]
