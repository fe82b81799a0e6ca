"""Rollout videos: run a policy in :class:`~vine_mujoco.envs.VineNavEnv` and record it."""

from __future__ import annotations

from pathlib import Path

import imageio.v2 as imageio
import numpy as np

from vine_mujoco.config.checks import check_int_at_least
from vine_mujoco.config.outputs import atomic_path, check_output_file
from vine_mujoco.envs.episodes import Policy, run_episode
from vine_mujoco.envs.goal_env import GoalVineNavEnv
from vine_mujoco.envs.nav import VineNavEnv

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

    Episode ``k`` resets with ``seed + k`` (the env's own goal: fixed, or sampled). The
    output path is checked before the rollouts and the video written atomically.

    Returns:
        A summary: per episode ``steps``, ``success`` and ``final_distance_m``, and the
        video path.
    """
    out = check_output_file(out, "out", VIDEO_SUFFIXES)
    for name, value in (("episodes", episodes), ("max_steps", max_steps), ("fps", fps)):
        check_int_at_least(name, value, 1)
    check_int_at_least("seed", seed, 0)
    cls = GoalVineNavEnv if env_kwargs.get("observation") == "goal" else VineNavEnv
    env = cls(render_mode="rgb_array", width=width, height=height, **env_kwargs)
    frames, summary = [], []
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=episodes, desc="render", unit="episode", leave=False)
    try:
        for ep in range(episodes):
            e = run_episode(
                env,
                policy,
                None,
                seed + ep,
                max_steps,
                on_step=lambda e, i: frames.append(e.render()),
            )
            frames.extend([frames[-1]] * max(1, fps // 2))  # hold the last frame
            summary.append(
                {
                    "steps": e["steps"],
                    "success": e["success"],
                    "final_distance_m": e["final_distance_m"],
                }
            )
            if bar is not None:
                bar.update(1)
    finally:
        env.close()
        if bar is not None:
            bar.close()
    with atomic_path(out, name="out") as tmp:
        if out.suffix.lower() == ".mp4":
            imageio.mimsave(tmp, np.asarray(frames), fps=fps, macro_block_size=16)
        else:
            imageio.mimsave(tmp, np.asarray(frames), duration=1000 / fps, loop=0)
    return {"video": str(out), "episodes": summary}
