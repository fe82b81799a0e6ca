"""vine_mujoco: soft growing (vine) robots in MuJoCo, validated against the paper's models.

One folder per layer, lowest first; a module imports only from its layer or below
(``tests/test_layers.py``):

0. :mod:`~vine_mujoco.config`: frozen, validated configuration;
1. :mod:`~vine_mujoco.core`: what both models share (geometry, safe zones, the growth
   rule, the contact record);
2. :mod:`~vine_mujoco.reference` (the paper's analytic models) and
   :mod:`~vine_mujoco.physics` (the MuJoCo model), which never import each other;
3. :mod:`~vine_mujoco.envs`: the Gymnasium environments, where the two models meet;
4. :mod:`~vine_mujoco.rl`: presets, training, evaluation, the planner, policies;
5. :mod:`~vine_mujoco.validation`: shape, fidelity, stress and bench;
6. :mod:`~vine_mujoco.render` and :mod:`~vine_mujoco.report`;
7. :mod:`~vine_mujoco.cli`.

Importing the package registers ``vine_mujoco/VineNav-v2`` and ``vine_mujoco/VineNavGoal-v2``.
"""

import os

# MuJoCo reads MUJOCO_GL when it is imported: render offscreen through EGL when the
# user chose nothing and there is no display.
if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"

from vine_mujoco.config import (  # noqa: E402
    PAPER_OBSTACLE,
    Obstacle,
    Scene,
    ShapeQuery,
    SimConfig,
    VineConfig,
    Wall,
)
from vine_mujoco.envs import ENV_ID, VineNavEnv, register_envs  # noqa: E402

register_envs()

__version__ = "0.15.0.dev0"

__all__ = [
    "ENV_ID",
    "PAPER_OBSTACLE",
    "Obstacle",
    "Scene",
    "ShapeQuery",
    "SimConfig",
    "VineConfig",
    "VineNavEnv",
    "Wall",
    "__version__",
]
