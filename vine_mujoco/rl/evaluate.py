"""Evaluate a policy on the paper's scenarios, side by side with the optimal planner.

Evaluation always uses deterministic policies, goals fixed for the whole episode
(``goal_change_prob = 0``: the planner's plans are made from the start state) and a
200-step limit. Goals come from ``--goals FILE.csv``, a fixed goal, or a seeded uniform
sample over x in [0, 4], y in [-4, 4]; the same seed gives the same JSON.
"""

from __future__ import annotations

import csv
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import SceneObstacle
from vine_mujoco.config.checks import check_int_at_least
from vine_mujoco.config.obstacles import BasePose, as_base, obstacle_values, point_axis_distance
from vine_mujoco.config.task import NavConfig, check_goal, check_goal_clear
from vine_mujoco.config.task import scenario as get_scenario
from vine_mujoco.core.frames import to_world
from vine_mujoco.envs.episodes import run_episode
from vine_mujoco.envs.goals import sample_goals
from vine_mujoco.envs.make import make_env
from vine_mujoco.rl.planning import (
    PAPER_OBSERVATION,
    PlannerPolicy,
    cached_search,
    lower_bound_steps,
)
from vine_mujoco.rl.policies import Policy, make_policy, policy_env_options


def read_goal_lines(path: str | Path) -> tuple[NDArray[np.float64], list[str]]:
    """Goals from a CSV file of ``x,y`` lines, and where each stands (``goals: file:line``).

    A header line ``x,y`` and blank lines are allowed (another header is refused: its
    columns would be read as x, y all the same).

    Raises:
        ValueError: If the file is missing, empty or has a malformed line.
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
            if len(row) != 2:
                raise ValueError(f"goals: {path}:{n}: expected 'x,y', got {','.join(row)!r}")
            try:
                x, y = float(row[0]), float(row[1])
            except ValueError:
                header = [cell.strip().lower() for cell in row]
                if n == 1 and not goals and header == ["x", "y"]:
                    continue
                if n == 1 and not goals:
                    raise ValueError(
                        f"goals: {path}:1: the header must be 'x,y' (goals are x, then y), "
                        f"got {','.join(row)!r}"
                    ) from None
                raise ValueError(f"goals: {path}:{n}: expected numbers, got {row!r}") from None
            try:
                goals.append(check_goal((x, y)))
            except ValueError as exc:
                raise ValueError(f"goals: {path}:{n}: {exc}") from None
            where.append(f"goals: {path}:{n}")
    if not goals:
        raise ValueError(f"goals: {str(path)!r} holds no goals")
    return np.array(goals, dtype=float), where


def read_goals(path: str | Path) -> NDArray[np.float64]:
    """Goals from a CSV file with one ``x,y`` per line (see :func:`read_goal_lines`)."""
    return read_goal_lines(path)[0]


GRID_STEP_RANGE = (0.01, 4.0)
"""Allowed spacing of :func:`goal_grid` (m)."""


def goal_grid(
    step: float, obstacles: tuple[SceneObstacle, ...] = (), base: Any = None
) -> NDArray[np.float64]:
    """Goals on a square grid over the paper's workspace, x in [0, 4], y in [-4, 4] (m).

    The grid lies in the vine's frame: at a ``base`` pose (``(x, y, heading)``, default
    the origin) its goals are placed into the world by the pose (and rounded there).

    Goals go x-major (x = 0, 0, ..., then x = step, ...), each coordinate rounded to
    0.1 mm (as a CSV of ``%.4f`` values reads back). Goals inside an obstacle's safe zone
    (where no tip can be) are left out.

    Args:
        step: Grid spacing (m), in :data:`GRID_STEP_RANGE`.
        obstacles: Obstacles (world frame) whose safe zones hold no goal.
        base: The base pose (:func:`~vine_mujoco.config.obstacles.as_base`'s forms).

    Returns:
        (N, 2) goals.

    Raises:
        ValueError: ``goal_grid must be in [0.01, 4] m`` for another ``step``.
    """
    low, high = GRID_STEP_RANGE
    if not (isinstance(step, (int, float)) and low <= step <= high):
        raise ValueError(f"goal_grid must be in [{low:g}, {high:g}] m, got {step!r}")
    rr = NavConfig().vine.robot_radius
    pose = as_base(base)
    xs = np.arange(0.0, 4.0 + 1e-9, step)
    ys = np.arange(-4.0, 4.0 + 1e-9, step)
    out = []
    for x in xs:
        for y in ys:
            wx, wy = to_world(np.array([x, y]), pose).tolist()
            g = (float(f"{wx:.4f}"), float(f"{wy:.4f}"))
            if all(point_axis_distance(*g, o) > o.radius + rr for o in obstacles):
                out.append(g)
    return np.array(out, dtype=float).reshape(-1, 2)


def resolve_policy(
    name: str,
    seed: int = 0,
    obstacles: tuple = (),
    max_steps: int = 200,
    backend: str = "mujoco",
    cache_dir: str | Path | None = None,
    progress: bool = True,
    base: BasePose | tuple[float, float, float] | None = None,
) -> Policy:
    """``random``, ``greedy``, ``planner`` (searched for these obstacles) or an SB3 ``.zip``.

    A model is checked against the env's spaces (a zip trained for other actions is a
    ``ValueError``). ``progress``: the planner's search shows a progress bar. ``base``:
    the base pose the planner searches from (``NavConfig.base``; obstacles in the world).
    """
    config = NavConfig(
        backend=backend,
        obstacles=tuple(obstacles),
        base=as_base(base),
        **policy_env_options(name),
    )
    if name != "planner":
        return make_policy(name, seed, env=make_env(config))
    return PlannerPolicy(cached_search(config, max_steps, cache_dir, progress=progress))


def summarize(episodes: list[dict], reachable: NDArray[np.bool_]) -> dict[str, Any]:
    """The JSON fields of one policy over its episodes (and its step ratio to the bound)."""
    success = np.array([e["success"] for e in episodes], dtype=bool)
    steps = np.array([e["steps"] for e in episodes], dtype=float)
    ok_steps = steps[success]
    n_reach = int(reachable.sum())
    return {
        "episodes": len(episodes),
        "success_rate": float(success.mean()),
        "success_rate_reachable": float(success[reachable].mean()) if n_reach else None,
        "steps": {
            "median": float(np.median(ok_steps)) if ok_steps.size else None,
            "p90": float(np.percentile(ok_steps, 90)) if ok_steps.size else None,
            "over": "successful episodes",
        },
        "return": {"median": float(np.median([e["return"] for e in episodes]))},
        "final_distance_m": {"median": float(np.median([e["final_distance_m"] for e in episodes]))},
        "step_ratio_to_lower_bound": _ratio_to_bound(episodes),
        "success_rate_arc_reachable": _arc_success(episodes),
    }


def _arc_success(episodes: list[dict]) -> float | None:
    """Success over the goals some state reaches in time (a lower bound within the limit)."""
    ok = [e["success"] for e in episodes if e.get("lower_bound_steps") is not None]
    return float(np.mean(ok)) if ok else None


def _ratio_to_bound(episodes: list[dict]) -> float | None:
    """Median of steps / ``lower_bound_steps`` over successful episodes with a bound > 0."""
    ratios = [
        e["steps"] / e["lower_bound_steps"]
        for e in episodes
        if e["success"] and e.get("lower_bound_steps")
    ]
    return float(np.median(ratios)) if ratios else None


def run_beside_planner(
    env: Any,
    act: Policy | None,
    plan_env: Any,
    planner: Policy,
    goals: Any,
    seed: int,
    max_steps: int,
    progress: bool,
    label: str,
) -> tuple[list[dict], list[dict]]:
    """Episode ``i`` toward ``goals[i]`` (reset seed ``seed + i``), by ``act`` and by the planner.

    The planner's plan is replayed through the same episode loop in ``plan_env`` (a plan
    from the start state; an unreachable goal: to the nearest node, then hold); with
    ``act`` None the planner's episodes are the policy's too. Both envs are closed on
    return. Returns ``(runs, plans)``: the policy's and the planner's episode summaries.
    """
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(goals), desc=f"evaluate {label}", unit="episode")
    runs, plans = [], []
    try:
        for i, g in enumerate(goals):
            plans.append(run_episode(plan_env, planner, g, seed + i, max_steps))
            runs.append(plans[-1] if act is None else run_episode(env, act, g, seed + i, max_steps))
            if bar is not None:
                bar.update(1)
    finally:
        env.close()
        plan_env.close()
        if bar is not None:
            bar.close()
    return runs, plans


def evaluate(
    policy: str = "greedy",
    scenario: str | None = "varying-goal",
    goal: tuple[float, float] | None = None,
    obstacles: tuple[SceneObstacle, ...] | list | None = None,
    goals: NDArray | None = None,
    goal_labels: list[str] | None = None,
    episodes: int | None = None,
    max_steps: int = 200,
    seed: int = 0,
    backend: str = "mujoco",
    success_radius: float | None = None,
    cache_dir: str | Path | None = None,
    progress: bool = True,
    keep_trajectories: bool = True,
    self_contact: bool = False,
    base: BasePose | tuple[float, float, float] | None = None,
) -> dict[str, Any]:
    """Evaluate ``policy`` (``random``, ``greedy``, ``planner`` or an SB3 ``.zip``).

    Args:
        policy: The policy to evaluate.
        scenario: One of :data:`SCENARIOS`, or None with explicit goal/obstacles.
        goal: A fixed goal (overrides the scenario's).
        obstacles: Obstacles (override the scenario's).
        goals: Explicit goals, one episode each (then ``episodes`` must be None); a goal
            inside an obstacle's safe circle is refused.
        goal_labels: Where each of ``goals`` came from (``goals: file:line``), for errors.
        episodes: Number of episodes: goals sampled from ``seed`` (default 100), or the
            fixed goal repeated (default 1: its episode is deterministic).
        max_steps: Episode limit (200 in the paper's evaluations).
        seed: Seeds the goal sample and each episode's reset (``seed + i``).
        backend: Simulator backend (``mujoco`` for every reported number).
        success_radius: The success radius R (the env's ``d_max``, default 0.1 m) of the
            policy and the planner alike.
        cache_dir: Where planner searches are cached.
        progress: Show a progress bar.
        keep_trajectories: Keep per-episode actions and distances in the result.
        self_contact: The vine collides with itself (``NavConfig.self_contact``), for the
            policy and the planner alike (the planner's search has its own cache entry;
            the arc lower bound is then not given: coiled shapes are not arcs).
        base: The base pose (``NavConfig.base``; default the origin, heading +x), for
            the policy and the planner alike: ``goal``, ``goals`` and ``obstacles`` are
            in the world frame, sampled goals relative to the base, and the result's
            goals and tips are in the world frame.

    Returns:
        ``{"policy": {...}, "planner": {...}, ...}``; each of the two holds
        ``success_rate``, ``success_rate_reachable``, ``steps`` (median, p90 over
        successful episodes), ``return`` (median), ``final_distance_m`` (median) and
        ``step_ratio_to_planner`` (median over goals both reach). Without obstacles each
        episode also has ``lower_bound_steps`` (:func:`lower_bound_steps`: the fewest
        steps any policy within the rate limits needs; None where no state reaches the
        goal within ``max_steps``) and each summary ``step_ratio_to_lower_bound`` (median
        over its successful episodes) and ``success_rate_arc_reachable`` (success over the
        goals with a bound: the goals some arc reaches in time).
    """
    check_int_at_least("max_steps", max_steps, 1)
    if episodes is not None:
        check_int_at_least("episodes", episodes, 1)
    check_int_at_least("seed", seed, 0)
    if goal is not None and goals is not None:
        raise ValueError("goal and goals: give at most one (a fixed goal, or a goal set)")
    if goals is not None and episodes is not None:
        raise ValueError("episodes and goals: the goal set gives one episode per goal")
    sc = get_scenario(scenario) if scenario is not None else None
    fixed = sc.goal if sc else None
    if goal is not None:
        fixed = check_goal(goal)
    if goals is not None:
        fixed = None  # the goal set replaces the scenario's fixed goal
    radius = {} if success_radius is None else {"d_max": success_radius}
    try:
        config = NavConfig(
            backend=backend,
            goal=fixed,
            obstacles=tuple(obstacles) if obstacles is not None else (sc.obstacles if sc else ()),
            goal_change_prob=0.0,
            self_contact=self_contact,
            base=as_base(base),
            **policy_env_options(policy),
            **radius,
        )
    except ValueError as exc:
        raise ValueError(str(exc).replace("d_max", "success_radius", 1)) from None
    if goals is not None:
        goal_list = np.atleast_2d(np.asarray(goals, dtype=float))
        for i, g in enumerate(goal_list):
            try:
                check_goal_clear(
                    (float(g[0]), float(g[1])), config.obstacles, config.vine.robot_radius
                )
            except ValueError as exc:
                where = goal_labels[i] if goal_labels else f"goals[{i}]"
                raise ValueError(f"{where}: {exc}") from None
    elif config.goal is not None:
        goal_list = np.tile(np.array(config.goal), (episodes or 1, 1))
    else:
        goal_list = sample_goals(config, episodes or 100, seed)
    # A bad model path fails here, before the (cached) planner search.
    env = make_env(config)
    act: Policy | None = None if policy == "planner" else make_policy(policy, seed, env=env)
    table = cached_search(replace(config, goal=None), max_steps, cache_dir, progress=progress)
    planner = PlannerPolicy(table)
    plan_env = env  # the planner steps the six actions (a continuous env's box corners)
    if (config.action_space, config.observation) != ("discrete", "paper"):
        plan_env = make_env(replace(config, action_space="discrete", **PAPER_OBSERVATION))
    runs, plans = run_beside_planner(
        env, act, plan_env, planner, goal_list, seed, max_steps, progress, Path(policy).name
    )
    if not config.obstacles and not config.self_contact:
        for r, p in zip(runs, plans, strict=True):
            bound = lower_bound_steps(config, tuple(p["goal"]))
            if bound is not None and bound > max_steps:
                bound = None  # no policy reaches it within the episode limit
            r["lower_bound_steps"] = p["lower_bound_steps"] = bound
    reachable = np.array([p["success"] for p in plans], dtype=bool)
    both = [
        r["steps"] / p["steps"]
        for r, p in zip(runs, plans, strict=True)
        if r["success"] and p["success"] and p["steps"] > 0
    ]
    if not keep_trajectories:
        for e in runs + plans:  # the planner's own runs are its plans: each once
            e.pop("actions", None)
            e.pop("distances", None)
    ratio = float(np.median(both)) if both else None
    return {
        "policy_name": policy,
        "scenario": scenario,
        "backend": backend,
        "seed": seed,
        "max_steps": max_steps,
        "success_radius": config.d_max,
        "action_space": config.action_space,
        "observation": config.observation,
        "self_contact": config.self_contact,
        "obstacles": [obstacle_values(o) for o in config.obstacles],
        **(
            {}
            if config.base.identity
            else {"base": [config.base.x, config.base.y, config.base.heading]}
        ),
        "fixed_goal": list(config.goal) if config.goal else None,
        "reachable_goals": int(reachable.sum()),
        "policy": {**summarize(runs, reachable), "step_ratio_to_planner": ratio},
        "planner": {
            **summarize(plans, reachable),
            "step_ratio_to_planner": 1.0 if reachable.any() else None,
        },
        "planner_nodes": table.n_nodes,
        "episodes": runs,
        "planner_episodes": plans,
    }
