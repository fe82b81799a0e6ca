"""vine_mujoco: soft growing (vine) robots in MuJoCo, validated against the paper's models.

Layers, lowest first: :mod:`~vine_mujoco.config`; the analytic reference
(:mod:`~vine_mujoco.kinematics`, :mod:`~vine_mujoco.interaction`); the MuJoCo model
(:mod:`~vine_mujoco.mjcf`, :mod:`~vine_mujoco.sim`); where they meet
(:mod:`~vine_mujoco.shape`, :mod:`~vine_mujoco.fidelity`, :mod:`~vine_mujoco.envs`);
:mod:`~vine_mujoco.cli`. Importing the package registers ``vine_mujoco/VineNav-v0``.
"""

from vine_mujoco.config import PAPER_OBSTACLE, Obstacle, ShapeQuery, SimConfig, VineConfig
from vine_mujoco.envs import ENV_ID, register_envs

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
