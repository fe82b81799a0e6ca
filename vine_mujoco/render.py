"""Rollout videos: run a policy in :class:`~vine_mujoco.envs.VineNavEnv` and record it.

:func:`record_rollouts` records episodes of one env; :func:`record_scene_rollouts` one
episode in each of several scenes (``render --scenes``), each towards a goal its
planner reaches, in one video.
"""

from __future__ import annotations

from pathlib import Path

from vine_mujoco.config import Wall
from vine_mujoco.config.checks import check_int_at_least
from vine_mujoco.config.outputs import check_output_file
from vine_mujoco.envs.episodes import Policy, run_episode
from vine_mujoco.envs.goal_env import GoalVineNavEnv
from vine_mujoco.envs.nav import VineNavEnv
from vine_mujoco.report.video import write_video
from vine_mujoco.rl.evaluate import resolve_policy
from vine_mujoco.rl.policies import policy_env_options
from vine_mujoco.rl.scene_eval import clear_goals, first_reachable_goal

VIDEO_SUFFIXES = (".mp4", ".gif")


def _render_env(width: int, height: int, **env_kwargs) -> VineNavEnv:
    cls = GoalVineNavEnv if env_kwargs.get("observation") == "goal" else VineNavEnv
    return cls(render_mode="rgb_array", width=width, height=height, **env_kwargs)


def _episode_frames(
    env: VineNavEnv, policy: Policy, seed: int, max_steps: int, fps: int, frames: list
) -> dict:
    """Run one episode into ``frames`` (the last held half a second); its summary."""
    e = run_episode(
        env, policy, None, seed, max_steps, on_step=lambda e, i: frames.append(e.render())
    )
    frames.extend([frames[-1]] * max(1, fps // 2))  # hold the last frame
    return {"steps": e["steps"], "success": e["success"], "final_distance_m": e["final_distance_m"]}


def _check_counts(**counts: int) -> None:
    for name, value in counts.items():
        check_int_at_least(name, value, 0 if name == "seed" else 1)


def _bar(progress: bool, total: int, unit: str):
    if not progress:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc="render", unit=unit, leave=False)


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
    _check_counts(episodes=episodes, max_steps=max_steps, fps=fps, seed=seed)
    env = _render_env(width, height, **env_kwargs)
    frames: list = []
    summary = []
    bar = _bar(progress, episodes, "episode")
    try:
        for ep in range(episodes):
            summary.append(_episode_frames(env, policy, seed + ep, max_steps, fps, frames))
            if bar is not None:
                bar.update(1)
    finally:
        env.close()
        if bar is not None:
            bar.close()
    write_video(frames, out, fps)
    return {"video": str(out), "episodes": summary}


def record_scene_rollouts(
    policy: str,
    scenes: list[tuple[str, tuple]],
    out: str | Path,
    count: int | None = None,
    walled: bool = False,
    goals_per_scene: int = 20,
    seed: int = 0,
    max_steps: int = 200,
    fps: int = 10,
    width: int = 640,
    height: int = 480,
    progress: bool = True,
    backend: str = "mujoco",
) -> dict:
    """One episode of ``policy`` in each of ``count`` scenes, in one video.

    Scene ``i`` of ``scenes`` gets the goals of ``evaluate --scenes`` (``goals_per_scene``
    uniform goals outside its obstacles, from ``seed + i``); its episode (reset ``seed +
    i``) goes to the first of them the planner reaches within 200 steps, so every clip
    shows a goal some policy reaches. Scenes where the planner reaches none, and with
    ``walled`` scenes without a wall, are passed over; the first ``count`` others are
    shown, in order (fewer if fewer qualify).

    Args:
        policy: ``random``, ``greedy``, ``planner``, a shipped agent's name or an SB3 zip.
        scenes: Candidate scenes (source, obstacles), scene ``i`` seeded ``seed + i``.
        out: The video (``.mp4`` or ``.gif``), checked first and written atomically.
        count: Scenes shown (default all that qualify).
        walled: Show only scenes that hold a wall.
        goals_per_scene: Goals drawn per scene (>= 1).
        seed: Seed of scene 0 (>= 0).
        max_steps: Each episode's limit (>= 1).
        fps: Frames per second (>= 1).
        width: Frame width (pixels).
        height: Frame height (pixels).
        progress: Show a progress bar over the scenes.
        backend: Simulator backend of the episodes.

    Returns:
        ``{"video": path, "episodes": [...]}``: per episode ``scene`` (its index),
        ``source``, ``goal``, ``steps``, ``success`` and ``final_distance_m``.

    Raises:
        ValueError: For a bad argument, or when no scene qualifies.
    """
    out = check_output_file(out, "out", VIDEO_SUFFIXES)
    _check_counts(goals_per_scene=goals_per_scene, max_steps=max_steps, fps=fps, seed=seed)
    if count is not None:
        check_int_at_least("count", count, 1)
    options = policy_env_options(policy)
    if policy != "planner" and scenes:  # a model that does not fit fails before any search
        resolve_policy(policy, seed, scenes[0][1], max_steps, backend=backend, progress=False)
    wanted = len(scenes) if count is None else count
    frames: list = []
    rows = []
    bar = _bar(progress, wanted, "scene")
    try:
        for i, (source, obstacles) in enumerate(scenes):
            if len(rows) == wanted:
                break
            if walled and not any(isinstance(o, Wall) for o in obstacles):
                continue
            goals = clear_goals(obstacles, goals_per_scene, seed + i)
            k = first_reachable_goal(obstacles, goals, seed + i)
            if k is None:
                continue
            goal = tuple(float(v) for v in goals[k])
            act = resolve_policy(
                policy, seed + i, obstacles, max_steps, backend=backend, progress=False
            )
            env = _render_env(
                width, height, obstacles=obstacles, goal=goal, backend=backend, **options
            )
            try:
                clip = _episode_frames(env, act, seed + i, max_steps, fps, frames)
            finally:
                env.close()
            rows.append({"scene": i, "source": source, "goal": list(goal), **clip})
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    if not rows:
        raise ValueError(
            "scenes: no scene qualifies (one with a goal the planner reaches, and a wall "
            "with walled)"
        )
    write_video(frames, out, fps)
    return {"video": str(out), "episodes": rows}
