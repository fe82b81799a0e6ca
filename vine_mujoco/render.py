"""Rollout videos: run a policy in :class:`~vine_mujoco.envs.VineNavEnv` and record it."""

from __future__ import annotations

from pathlib import Path

import imageio.v2 as imageio
import numpy as np

from vine_mujoco.envs.nav import VineNavEnv
from vine_mujoco.rl.policies import Policy

VIDEO_SUFFIXES = (".mp4", ".gif")


def record_rollouts(
    policy: Policy,
    out: str | Path,
    episodes: int = 1,
    seed: int = 0,
    max_steps: int = 200,
    fps: int = 10,
    width: int = 640,
    height: int = 480,
    progress: bool = True,
    **env_kwargs,
) -> dict:
    """Record ``episodes`` rollouts of ``policy`` into one video (``.mp4`` or ``.gif``).

    Returns:
        A summary: per episode ``steps``, ``success`` and ``final_distance_m``, and the
        video path.
    """
    out = Path(out)
    if out.suffix not in VIDEO_SUFFIXES:
        raise ValueError(f"out must end in one of {VIDEO_SUFFIXES}, got {str(out)!r}")
    for name, value in (("episodes", episodes), ("max_steps", max_steps), ("fps", fps)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
    env = VineNavEnv(render_mode="rgb_array", width=width, height=height, **env_kwargs)
    frames, summary = [], []
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=episodes, desc="render", unit="episode", leave=False)
    try:
        for ep in range(episodes):
            obs, info = env.reset(seed=seed + ep)
            frames.append(env.render())
            steps, terminated = 0, False
            while steps < max_steps and not terminated:
                obs, _, terminated, _, info = env.step(policy(obs, env))
                steps += 1
                frames.append(env.render())
            frames.extend([frames[-1]] * max(1, fps // 2))  # hold the last frame
            summary.append(
                {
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
    out.parent.mkdir(parents=True, exist_ok=True)
    if out.suffix == ".mp4":
        imageio.mimsave(out, np.asarray(frames), fps=fps, macro_block_size=16)
    else:
        imageio.mimsave(out, np.asarray(frames), duration=1000 / fps, loop=0)
    return {"video": str(out), "episodes": summary}
