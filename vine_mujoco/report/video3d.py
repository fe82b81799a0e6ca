"""Rollout videos of the spatial env: ``vine-mujoco render --3d``.

:func:`record_rollouts3d` runs a policy in :class:`~vine_mujoco.envs.VineNav3DEnv` with
``render_mode="rgb_array"`` (:mod:`~vine_mujoco.envs.rendering3d`'s perspective view)
and writes its frames as one ``.mp4`` or ``.gif``, or the last frame as a ``.png``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import imageio.v2 as imageio

from vine_mujoco.config.checks import check_int_at_least
from vine_mujoco.config.outputs import atomic_path, check_output_file
from vine_mujoco.envs.nav3d import VineNav3DEnv
from vine_mujoco.envs.rendering3d import check_frame_size
from vine_mujoco.render import VIDEO_SUFFIXES
from vine_mujoco.report.video import write_video
from vine_mujoco.rl.policies3d import make_policy3d, policy3d_env_options

OUTPUT_SUFFIXES3D = (*VIDEO_SUFFIXES, ".png")
"""``render --3d``'s outputs: a video (every frame), or a still (the last frame)."""
"""What ``render --3d`` writes: a video, or the last frame as a picture."""


def record_rollouts3d(
    policy: str,
    out: str | Path,
    episodes: int = 1,
    seed: int = 0,
    max_steps: int = 100,
    fps: int = 10,
    width: int = 640,
    height: int = 480,
    progress: bool = True,
    **env_kwargs: Any,
) -> dict:
    """Record ``episodes`` rollouts of ``policy`` in the 3D env into one file.

    Episode ``k`` resets with ``seed + k`` (the env's own goal: fixed, or drawn) and runs
    until it succeeds or ``max_steps``; one frame after the reset and after every step,
    the last held half a second. The output is checked before any work and written
    atomically (replacing a file already there, as the planar ``render`` does).

    Args:
        policy: ``greedy``, ``random``, a shipped 3D agent (``3d-obstacle``) or a path to
            an SB3 ``.zip`` trained on VineNav3D.
        out: ``.mp4`` or ``.gif`` (every frame), or ``.png`` (the last frame).
        episodes: Episodes recorded (>= 1).
        seed: The first reset's seed (>= 0); a random policy draws from it too.
        max_steps: Each episode's limit (>= 1).
        fps: Frames per second (>= 1).
        width: Frame width (pixels, 16..1280).
        height: Frame height (pixels, 16..960).
        progress: Show a progress bar over the episodes.
        **env_kwargs: :class:`~vine_mujoco.envs.VineNav3DEnv` options (``scene``,
            ``goal``, ``backend``, ``d_max``, ...); the policy sets the action space.

    Returns:
        ``{"video": path, "episodes": [...]}`` (``"image"`` instead of ``"video"`` for a
        ``.png``, a still): per episode ``goal`` (world, m), ``steps``, ``success`` and
        ``final_distance_m``.

    Raises:
        ValueError: One line, for a bad argument, policy or env option.
    """
    out = check_output_file(out, "out", OUTPUT_SUFFIXES3D)
    for name, value in {"episodes": episodes, "max_steps": max_steps, "fps": fps}.items():
        check_int_at_least(name, value, 1)
    check_int_at_least("seed", seed, 0)
    check_frame_size(width, height)
    options = policy3d_env_options(policy)
    env = VineNav3DEnv(render_mode="rgb_array", width=width, height=height, **env_kwargs, **options)
    frames: list = []
    rows = []
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=episodes, desc="render --3d", unit="episode", leave=False)
    try:
        act = make_policy3d(policy, seed, env)
        for ep in range(episodes):
            obs, info = env.reset(seed=seed + ep)
            frames.append(env.render())
            steps, done = 0, False
            while steps < max_steps and not done:
                obs, _, done, _, info = env.step(act(obs, env))
                steps += 1
                frames.append(env.render())
            frames.extend([frames[-1]] * max(1, fps // 2))
            rows.append(
                {
                    "goal": [float(v) for v in info["goal"]],
                    "steps": steps,
                    "success": bool(info["is_success"]),
                    "final_distance_m": float(info["distance"]),
                }
            )
            if bar is not None:
                bar.update(1)
    finally:
        env.close()
        if bar is not None:
            bar.close()
    if out.suffix.lower() == ".png":
        with atomic_path(out, name="out") as tmp:
            imageio.imwrite(tmp, frames[-1])
    else:
        write_video(frames, out, fps)
    key = "image" if out.suffix.lower() == ".png" else "video"
    return {key: str(out), "episodes": rows}


__all__ = ["OUTPUT_SUFFIXES3D", "record_rollouts3d"]
