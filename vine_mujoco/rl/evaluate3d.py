"""Evaluate a policy of :class:`~vine_mujoco.envs.nav3d.VineNav3DEnv` beside the 3D planner.

The 3D counterpart of :func:`vine_mujoco.rl.evaluate.evaluate`: the same episodes (one
episode loop, :func:`~vine_mujoco.envs.episodes.run_episode`, goals held, deterministic
resets ``seed + i``) and the same JSON keys (``policy``, ``planner``, ``episodes``,
``planner_episodes``; each summary with ``success_rate_reachable`` and
``step_ratio_to_planner``). A goal is *reachable* when the planner's plan
(:class:`~vine_mujoco.rl.planning3d.PlannerPolicy3D`) reaches it in the env.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.checks import check_int_at_least
from vine_mujoco.config.obstacles3d import SceneObstacle3D, obstacle3d_values
from vine_mujoco.config.task3d import Nav3DConfig, check_point3, scenario3d
from vine_mujoco.core.geometry3d import surface_distances
from vine_mujoco.rl.evaluate import run_beside_planner, summarize
from vine_mujoco.rl.planning3d import PlannerPolicy3D, cached_search3d, make_env3d
from vine_mujoco.rl.policies3d import make_policy3d, policy3d_env_options

MAX_STEPS3D = 100
"""The 3D evaluation's default episode limit: ``VineNav3D-v0``'s."""


def read_goal_lines3d(path: str | Path) -> tuple[NDArray[np.float64], list[str]]:
    """Goals from a CSV file with one ``x,y,z`` per line, and where each stands.

    A header line ``x,y,z`` and blank lines are allowed.

    Raises:
        ValueError: If the file is missing or empty, or a line is not three numbers (a
            planar ``x,y`` file names the fix).
    """
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"goals: {str(path)!r} is a folder, not a CSV file")
    if not path.is_file():
        raise ValueError(f"goals: file {str(path)!r} does not exist")
    goals, where = [], []
    with path.open(newline="") as f:
        for n, row in enumerate(csv.reader(f), start=1):
            if not row or all(not cell.strip() for cell in row):
                continue
            if [c.strip().lower() for c in row] == ["x", "y", "z"] and not goals:
                continue
            if len(row) != 3:
                raise ValueError(
                    f"goals: {path}:{n}: a 3D scenario takes 'x,y,z' rows, got "
                    f"{','.join(row)!r} ({len(row)} columns)"
                )
            try:
                point = tuple(float(v) for v in row)
            except ValueError:
                raise ValueError(f"goals: {path}:{n}: expected numbers, got {row!r}") from None
            try:
                goals.append(check_point3("goal", point))
            except ValueError as exc:
                raise ValueError(f"goals: {path}:{n}: {exc}") from None
            where.append(f"goals: {path}:{n}")
    if not goals:
        raise ValueError(f"goals: {str(path)!r} holds no goals")
    return np.array(goals, dtype=float), where


NEAR_BATCH = 4096
"""Goals drawn at once when sampling near the obstacles (then kept or drawn again)."""


def sample_goals3d(
    config: Nav3DConfig,
    n: int,
    seed: int,
    obstacles: tuple[SceneObstacle3D, ...] = (),
    near: float | None = None,
) -> NDArray[np.float64]:
    """``n`` goals uniform in the config's goal ranges (base frame), world frame, (n, 3).

    Goals within ``r_r`` of an obstacle's surface are drawn again (as the env draws them).
    With ``near`` (m, > r_r), only goals within ``near`` of some obstacle's surface are
    kept: uniform over that shell inside the goal ranges (where the vine must bend round
    an obstacle). The same ``seed`` gives other goals with and without ``near``.

    Raises:
        ValueError: For a ``near`` not above ``r_r``, or with no obstacles.
    """
    rng = np.random.default_rng(seed)
    ranges = (config.goal_x_range, config.goal_y_range, config.goal_z_range)
    rot, origin = config.base.rotation, config.base.position
    rr = config.vine.robot_radius
    if near is not None:
        if not obstacles:
            raise ValueError("near: goals near obstacles need a scenario with obstacles")
        if not (math.isfinite(near) and near > rr):
            raise ValueError(f"near must be a distance (m) > r_r = {rr:g}, got {near!r}")
        return _near_goals(rng, n, ranges, rot, origin, obstacles, rr, near)
    out: list[NDArray] = []
    while len(out) < n:
        g = origin + rot @ np.array([rng.uniform(*r) for r in ranges])
        if all(ob.surface_distance(g) > rr for ob in obstacles):
            out.append(g)
    return np.array(out, dtype=float).reshape(-1, 3)


def _near_goals(rng, n, ranges, rot, origin, obstacles, rr, near) -> NDArray[np.float64]:
    """:func:`sample_goals3d`'s goals within ``near`` of the obstacles (rejection sampling)."""
    lo, hi = np.array([r[0] for r in ranges]), np.array([r[1] for r in ranges])
    kept: list[NDArray] = []
    total, draws = 0, 0
    while total < n:
        draws += 1
        if draws > 10_000:
            raise ValueError(
                f"near: no goal within {near:g} m of an obstacle lies in the goal ranges"
            )
        g = origin + rng.uniform(lo, hi, (NEAR_BATCH, 3)) @ rot.T
        dist = surface_distances(g, obstacles)[0].min(axis=0)
        ok = (dist > rr) & (dist <= near)
        kept.append(g[ok])
        total += int(ok.sum())
    return np.concatenate(kept)[:n]


def evaluate3d(
    policy: str = "greedy",
    scenario: str = "3d-varying-goal",
    goal: tuple[float, float, float] | None = None,
    goals: NDArray | None = None,
    goal_labels: list[str] | None = None,
    episodes: int | None = None,
    max_steps: int = MAX_STEPS3D,
    seed: int = 0,
    backend: str = "mujoco",
    success_radius: float | None = None,
    cache_dir: str | Path | None = None,
    progress: bool = True,
    keep_trajectories: bool = True,
    near: float | None = None,
) -> dict[str, Any]:
    """Evaluate ``policy`` (``planner``, ``greedy``, ``random`` or an SB3 ``.zip``) in 3D.

    Args:
        policy: The policy; a model must have been trained on VineNav3D.
        scenario: ``3d-varying-goal`` or ``3d-obstacle`` (:data:`SCENARIOS3D`).
        goal: One goal (x, y, z) in metres, for every episode.
        goals: Goals (n, 3), one episode each (then ``episodes`` must be None).
        goal_labels: Where each of ``goals`` came from (``goals: file:line``), for errors.
        episodes: Sampled goals from ``seed`` (default 100), or the fixed goal repeated
            (default 1).
        max_steps: Episode limit (default 100, VineNav3D-v0's), the planner's depth too.
        seed: Seeds the goal sample and each episode's reset (``seed + i``).
        backend: ``mujoco`` or ``analytic``, for the policy and the planner alike.
        success_radius: The success radius (the env's ``d_max``, default 0.1 m).
        cache_dir: Where planner searches are cached.
        progress: Show progress bars.
        keep_trajectories: Keep per-episode actions and distances.
        near: Sample the goals within ``near`` m of an obstacle's surface
            (:func:`sample_goals3d`); not with ``goal`` or ``goals``.

    Returns:
        The planar evaluation's JSON keys (without the planar lower bound).

    Raises:
        ValueError: One line, for a bad argument, before any episode.
    """
    check_int_at_least("max_steps", max_steps, 1)
    check_int_at_least("seed", seed, 0)
    if episodes is not None:
        check_int_at_least("episodes", episodes, 1)
    if goal is not None and goals is not None:
        raise ValueError("goal and goals: give at most one (a fixed goal, or a goal set)")
    if goals is not None and episodes is not None:
        raise ValueError("episodes and goals: the goal set gives one episode per goal")
    if near is not None and (goal is not None or goals is not None):
        raise ValueError("near: it samples the goals; not with a fixed goal or a goal set")
    sc = scenario3d(scenario)
    radius = {} if success_radius is None else {"d_max": success_radius}
    options = {} if policy == "planner" else policy3d_env_options(policy)
    try:
        config = Nav3DConfig(
            backend=backend,
            obstacles=sc.obstacles,
            goal_x_range=sc.goal_x_range,
            goal_y_range=sc.goal_y_range,
            goal_z_range=sc.goal_z_range,
            **options,
            **radius,
        )
    except ValueError as exc:
        raise ValueError(str(exc).replace("d_max", "success_radius", 1)) from None
    rr = config.vine.robot_radius
    if goal is not None:
        goal_list = np.tile(np.array(check_point3("goal", goal)), (episodes or 1, 1))
        goal_labels = ["goal"] * len(goal_list)
    elif goals is not None:
        goal_list = np.atleast_2d(np.asarray(goals, dtype=float))
    else:
        goal_list = sample_goals3d(config, episodes or 100, seed, config.obstacles, near)
    for i, g in enumerate(goal_list):
        for ob in config.obstacles:
            if ob.surface_distance(g) <= rr:
                where = goal_labels[i] if goal_labels else f"goals[{i}]"
                raise ValueError(
                    f"{where}: goal {g.tolist()} lies in an obstacle's safe zone (within "
                    f"r_r = {rr:g} m of its surface)"
                )
    env = make_env3d(config)
    act = None if policy == "planner" else make_policy3d(policy, seed, env)
    plan_config = Nav3DConfig(
        backend=backend, obstacles=sc.obstacles, action_space="discrete", **radius
    )
    table = cached_search3d(plan_config, max_steps, cache_dir, progress=progress)
    plan_env = env if act is None else make_env3d(plan_config)
    planner = PlannerPolicy3D(table)
    runs, plans = run_beside_planner(
        env, act, plan_env, planner, goal_list, seed, max_steps, progress, Path(policy).name
    )
    for r, p in zip(runs, plans, strict=True):
        node = int(table.goal_nodes(np.array([p["goal"]]), max_steps)[0])
        r["planner_steps"] = p["planner_steps"] = None if node < 0 else int(table.depth[node])
    reachable = np.array([p["success"] for p in plans], dtype=bool)
    both = [
        r["steps"] / p["steps"]
        for r, p in zip(runs, plans, strict=True)
        if r["success"] and p["success"] and p["steps"] > 0
    ]
    if not keep_trajectories:
        for e in runs + plans:
            e.pop("actions", None)
            e.pop("distances", None)
    ratio = float(np.median(both)) if both else None
    return {
        "policy_name": policy,
        "scenario": scenario,
        "dimension": 3,
        "backend": backend,
        "seed": seed,
        "max_steps": max_steps,
        "success_radius": config.d_max,
        "action_space": config.action_space,
        "obstacles": [dict([obstacle3d_values(o)]) for o in config.obstacles],
        "fixed_goal": list(map(float, goal)) if goal is not None else None,
        "near_m": near,
        "reachable_goals": int(reachable.sum()),
        "policy": {**summarize(runs, reachable), "step_ratio_to_planner": ratio},
        "planner": {
            **summarize(plans, reachable),
            "step_ratio_to_planner": 1.0 if reachable.any() else None,
        },
        "planner_nodes": table.n_nodes,
        "planner_simulated_nodes": int(table.simulated.sum()),
        "episodes": runs,
        "planner_episodes": plans,
    }


__all__ = ["MAX_STEPS3D", "evaluate3d", "read_goal_lines3d", "sample_goals3d"]
