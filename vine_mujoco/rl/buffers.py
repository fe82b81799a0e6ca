"""Replay buffers: transitions stored with their mirror image."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer

from vine_mujoco.envs.nav import observation_kind

OBS_SIGN = np.array([1, -1, 1, -1, 1, -1, 1, -1, 1], dtype=np.float32)
"""[s, kappa, ds, dkappa, x_g, y_g, x_o, y_o, d] under y -> -y."""
MIRROR_ACTION = np.array([4, 5, 2, 3, 0, 1])
"""The mirror of each action of the paper's table."""
POSE_SIGN = np.array([1, -1, 1, -1, 1, -1], dtype=np.float32)
"""The goal in the tip's frame, cos and sin of the heading, the tip, under y -> -y."""
ZONE_SIGN = np.array([1, 1, -1, 1, -1, 1, 1], dtype=np.float32)
"""A listed zone (gap, ax, ay, bx, by, reach, present) under y -> -y."""


def mirror_observations(obs: np.ndarray, kind: str) -> np.ndarray:
    """Vector observations ``obs`` of ``kind`` (the last axis) mirrored in the x axis (float32).

    The paper's 9 as :data:`OBS_SIGN`; range readings (``"scene"``) reversed; nearest
    surfaces (``"surfaces"``) keep their order and change the sign of ``sin b``; the
    obstacle list (``"obstacles"``) changes the sign of every y in the tip's frame and of
    the heading's sine (:data:`POSE_SIGN`, :data:`ZONE_SIGN`).

    Raises:
        ValueError: For ``kind="goal"`` (a mapping).
    """
    if kind == "goal":
        raise ValueError("kind: a goal-conditioned mapping is not a vector observation")
    out = np.asarray(obs, dtype=np.float32).copy()
    out[..., :9] *= OBS_SIGN
    if kind == "surfaces":
        out[..., 11::3] *= -1.0
    elif kind == "obstacles":
        out[..., 9:15] *= POSE_SIGN
        out[..., 15:] *= np.tile(ZONE_SIGN, (out.shape[-1] - 15) // 7)
    elif kind == "scene":
        out[..., 9:] = out[..., 9:][..., ::-1]
    return out


class MirroredReplayBuffer(ReplayBuffer):
    """Replay buffer that also stores every transition mirrored in the x axis.

    The physics is symmetric under y -> -y: curvatures, curvature rates and the goal's
    and obstacle's y change sign, left and right turns swap (actions 0 <-> 4, 1 <-> 5),
    and distances, rewards and episode ends stay; a continuous action's steering
    changes sign. Without obstacles a mirrored
    transition is one of the same task, so each transition teaches both sides and the
    rare goals (loops near the base) are seen twice as often. With obstacles it is a
    true transition of the mirrored scene, which the agent tells apart by the obstacle
    centre in its observation (x_o, y_o). The range readings of ``observation="scene"``
    (after the 9) are mirrored by reversing their order: ray ``j`` leaves the tip at
    ``heading - pi + 2 pi (j + 1/2) / n``, the mirror of ray ``n - 1 - j``. The nearest
    surfaces of ``observation="surfaces"`` (triples ``gap, cos b, sin b``, told from
    rays by :func:`~vine_mujoco.envs.nav.observation_kind`) keep their order and change
    the sign of ``sin b``; the obstacle list as :func:`mirror_observations`.
    ``buffer_size`` counts both copies.
    """

    OBS_SIGN = OBS_SIGN
    """[s, kappa, ds, dkappa, x_g, y_g, x_o, y_o, d] under y -> -y."""
    ACTION = MIRROR_ACTION
    """The mirror of each action of the paper's table."""

    ACTION_SIGN = np.array([-1.0, 1.0], dtype=np.float32)
    """The mirror of a continuous action (steer, grow): the steering changes sign."""

    def mirror_observation(self, obs: np.ndarray) -> np.ndarray:
        """``obs`` (a batch, the last axis the observation) mirrored in the x axis."""
        return mirror_observations(obs, observation_kind(self.observation_space))

    def add(self, obs, next_obs, action, reward, done, infos) -> None:  # noqa: D102
        super().add(obs, next_obs, action, reward, done, infos)
        if isinstance(self.action_space, spaces.Box):
            mirrored = np.asarray(action) * self.ACTION_SIGN
        else:
            mirrored = self.ACTION[np.asarray(action)]
        super().add(
            self.mirror_observation(obs),
            self.mirror_observation(next_obs),
            mirrored,
            reward,
            done,
            infos,
        )
