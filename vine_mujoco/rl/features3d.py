"""The 3D network's input: VineNav3D's observation scaled, with 3D arc features (Eq. 1-2).

The 3D counterpart of :class:`~vine_mujoco.rl.features.ObservationFeatures`'s ``steps``:
closed-form quantities of the constant-curvature model, computed from the observation
alone (no simulator at run time).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

from vine_mujoco.rl.features import STEP_CLIP

ARC3D_ENTRIES = 14
"""Features :class:`Arc3DFeatures` appends to the scaled observation."""


def arc_tip3d(s: torch.Tensor, k: torch.Tensor) -> torch.Tensor:
    """Tips (n, 3) of the free arcs of lengths ``s`` (n,) and curvature vectors ``k`` (n, 2).

    Eq. 1-2 in the base's frame: ``(s sin t / t, s^2 k (1 - cos t) / t^2)``, ``t = |k| s``.
    """
    t = torch.linalg.vector_norm(k, dim=1) * s
    small = t < 1e-3
    safe = torch.where(small, torch.ones_like(t), t)
    a = torch.where(small, 1 - t * t / 6, torch.sin(safe) / safe)
    b = torch.where(small, 0.5 - t * t / 24, (1 - torch.cos(safe)) / (safe * safe))
    return torch.cat([(s * a)[:, None], (s * s * b)[:, None] * k], dim=1)


def goal_arc3d(goal: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """The free arc from the base (at the origin, heading +x) whose tip is ``goal`` (n, 3).

    The circle through the base, tangent to its heading, and through the goal: curvature
    vector ``2 (g_y, g_z) / |g|^2`` (1/m) and length ``|g| phi / sin phi`` (m), ``phi``
    the goal's angle from the heading (``|g|`` on the axis). Returns ``(s, k)``; lengths
    are clipped to [0, 10] m (goals behind the base have none under 2 pi).
    """
    r2 = (goal * goal).sum(dim=1).clamp_min(1e-12)
    r = torch.sqrt(r2)
    lateral = torch.linalg.vector_norm(goal[:, 1:], dim=1)
    phi = torch.atan2(lateral, goal[:, 0])
    sin_phi = torch.sin(phi)
    small = phi < 1e-4
    ratio = torch.where(small, torch.ones_like(phi), phi / torch.where(small, 1.0, sin_phi))
    return (r * ratio).clamp(0, 10), 2 * goal[:, 1:] / r2[:, None]


class Arc3DFeatures(BaseFeaturesExtractor):
    """Scale VineNav3D's observation by its bounds and append :data:`ARC3D_ENTRIES` features.

    From the observation's length ``s``, target ``k`` (2) and goal (``goal - tip`` plus
    ``tip``, base frame), by the free arc (Eq. 1-2): the free tip of ``(s, k)`` (3, /5 m),
    the goal relative to it (3, /5 m), the goal arc (:func:`goal_arc3d`) relative to
    ``(s, k)`` (length /5 m, curvature (2) clipped to +-4, /2 1/m), and the same counted in
    steps, clipped to +-:data:`~vine_mujoco.rl.features.STEP_CLIP` and divided by it: the
    growth steps ``(s_goal - s) / (growth_rate dt)``, the steering steps (2)
    ``(k_goal - k) / (curvature_rate dt)``, the largest of the three (the free lattice
    distance), and the tip-goal distance in growth steps.

    Args:
        observation_space: VineNav3D's observation space (its bounds scale the inputs).
        growth_step: Length (m) one full growth step adds (``growth_rate dt``, > 0).
        steer_step: Curvature (1/m) one full steering step adds (``curvature_rate dt``, > 0).

    Raises:
        ValueError: For a step that is not > 0 or an observation of other than 16 + 4 n
            entries.
    """

    def __init__(
        self, observation_space: gym.spaces.Box, growth_step: float = 0.1, steer_step: float = 0.02
    ) -> None:
        for name, v in (("growth_step", growth_step), ("steer_step", steer_step)):
            if not np.isfinite(v) or not v > 0:
                raise ValueError(f"{name} must be > 0, got {v!r}")
        n = int(np.prod(observation_space.shape))
        if n < 20 or (n - 16) % 4:
            raise ValueError(f"observation_space: expected 16 + 4 n entries, got {n}")
        super().__init__(observation_space, features_dim=n + ARC3D_ENTRIES)
        scale = np.maximum(np.abs(observation_space.low), np.abs(observation_space.high))
        self.register_buffer("scale", torch.as_tensor(scale, dtype=torch.float32))
        self.growth_step, self.steer_step = float(growth_step), float(steer_step)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """Features (n, D + 14) of a batch of observations (n, D)."""
        s, k = obs[:, 0], obs[:, 1:3]
        goal = obs[:, 6:9] + obs[:, 9:12]
        tip = arc_tip3d(s, k)
        s_goal, k_goal = goal_arc3d(goal)
        dk = (k_goal - k).clamp(-4, 4)
        grow = (s_goal - s) / self.growth_step
        steer = dk / self.steer_step
        most = torch.maximum(grow.abs(), steer.abs().max(dim=1).values)
        steps = torch.cat(
            [grow[:, None], steer, most[:, None], obs[:, 15:16] / self.growth_step], dim=1
        )
        extra = torch.cat(
            [
                tip / 5,
                (goal - tip) / 5,
                ((s_goal - s) / 5)[:, None],
                dk / 2,
                steps.clamp(-STEP_CLIP, STEP_CLIP) / STEP_CLIP,
            ],
            dim=1,
        )
        return torch.cat([obs / self.scale, extra], dim=1)


__all__ = ["ARC3D_ENTRIES", "Arc3DFeatures", "arc_tip3d", "goal_arc3d"]
