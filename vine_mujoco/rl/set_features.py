"""A permutation-invariant reading of ``observation="obstacles"`` (DeepSets).

:class:`ObstacleSetFeatures` is an SB3 features extractor; a zip that uses it pickles this
module's path, so the class must stay importable here for the zip to load.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

from vine_mujoco.config.task import NavConfig
from vine_mujoco.envs.observations import POSE_ENTRIES, ZONE_ENTRIES, observation_kind
from vine_mujoco.rl.features import ObservationFeatures

ZONE_SCALE = 5.0
"""Metres per unit of the listed zones' lengths and of the pose's positions."""


class ObstacleSetFeatures(BaseFeaturesExtractor):
    """The paper's state with arc features, the pose, and a pooled code of the obstacle list.

    The paper's 9 go through :class:`~vine_mujoco.rl.features.ObservationFeatures`
    (``features``); the pose (goal in the tip's frame, heading, tip) is divided by
    :data:`ZONE_SCALE` (positions) or kept (cos, sin); each listed zone ``(gap, ax, ay,
    bx, by, reach, present)`` is scaled by :data:`ZONE_SCALE` and encoded by one shared
    MLP (``width`` units, two layers, ReLU); the codes of the present zones are pooled by
    their sum and their maximum (zeros without zones). The output does not change when
    the listed zones are permuted, and absent rows do not enter it.

    Args:
        observation_space: An ``observation="obstacles"`` space.
        features: ``ObservationFeatures``' features of the paper's 9 (``raw``, ``arc``,
            ``loop``, ``steps``).
        width: Units of the zone encoder (>= 1).
        dt: The task's step (s, > 0), for ``features="steps"`` and ``"lattice"``.
        d_max: The task's success radius (m, > 0), for ``features="lattice"``.

    Raises:
        ValueError: For another observation space or a bad ``features``/``width``.
    """

    def __init__(
        self,
        observation_space: gym.spaces.Space,
        features: str = "arc",
        width: int = 64,
        dt: float = NavConfig.dt,
        d_max: float = NavConfig.d_max,
    ) -> None:
        if not isinstance(observation_space, gym.spaces.Box) or (
            observation_kind(observation_space) != "obstacles"
        ):
            raise ValueError("observation_space: ObstacleSetFeatures reads observation 'obstacles'")
        if int(width) != width or width < 1:
            raise ValueError(f"width must be an integer >= 1, got {width!r}")
        n = observation_space.shape[0]
        paper = gym.spaces.Box(observation_space.low[:9], observation_space.high[:9])
        head = ObservationFeatures(paper, features, dt, d_max)
        super().__init__(observation_space, head.features_dim + POSE_ENTRIES + 2 * width)
        self.head = head
        self.slots = (n - 9 - POSE_ENTRIES) // ZONE_ENTRIES
        pose_scale = np.float32([ZONE_SCALE, ZONE_SCALE, 1, 1, ZONE_SCALE, ZONE_SCALE])
        zone_scale = np.float32([ZONE_SCALE] * 6 + [1])
        self.register_buffer("pose_scale", torch.as_tensor(pose_scale))
        self.register_buffer("zone_scale", torch.as_tensor(zone_scale))
        self.encoder = nn.Sequential(
            nn.Linear(ZONE_ENTRIES, width), nn.ReLU(), nn.Linear(width, width), nn.ReLU()
        )

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """Features of a batch of observations (B, 15 + 7 slots)."""
        start = 9 + POSE_ENTRIES
        zones = obs[:, start:].reshape(-1, self.slots, ZONE_ENTRIES)
        present = zones[..., -1:]  # (B, K, 1): 1 for a listed zone, 0 for padding
        code = self.encoder(zones / self.zone_scale) * present
        pooled_max = torch.where(present > 0, code, torch.zeros_like(code)).amax(dim=1)
        pose = obs[:, 9:start] / self.pose_scale
        return torch.cat([self.head(obs[:, :9]), pose, code.sum(dim=1), pooled_max], dim=1)


__all__ = ["ZONE_SCALE", "ObstacleSetFeatures"]
