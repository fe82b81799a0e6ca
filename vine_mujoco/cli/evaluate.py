"""``vine-mujoco evaluate``: a policy beside the optimal planner, in one scene or many."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from vine_mujoco.cli.common import (
    BACKEND_CHOICES,
    GOALS_PER_SCENE,
    add_command,
    add_json_out,
    add_no_progress,
    add_obstacle_args,
    add_scene_set_args,
    base_from,
    count,
    finite,
    hint_3d_agent,
    need,
    obstacles_from,
    path,
    refuse_3d_agent,
    refuse_with,
    seed,
    write_json_doc,
)
from vine_mujoco.config.outputs import check_output_file
from vine_mujoco.config.task import POLICIES, SCENARIOS
from vine_mujoco.config.task3d import SCENARIOS3D


def register_evaluate(sub: argparse._SubParsersAction) -> None:
    """Add ``evaluate`` to the subparsers ``sub``."""
    ev = add_command(
        sub,
        "evaluate",
        run_evaluate,
        aliases=lambda args: {
            "policy": "--model" if args.model is not None else "--policy",
            "d_max": "--success-radius",
        },
        help="evaluate a policy beside the optimal planner",
        description="Runs deterministic episodes (goals held, 200-step limit; --backend, "
        "default mujoco) and prints JSON: for the policy and for the planner on the same "
        "goals at the same --success-radius, success_rate, success_rate_reachable, steps "
        "(median, p90), return (median), final_distance_m (median) and "
        "step_ratio_to_planner; without obstacles also each episode's lower_bound_steps (the "
        "fewest steps any policy within the rate limits needs), step_ratio_to_lower_bound "
        "and success_rate_arc_reachable. The JSON's scenario is --scenario's, varying-goal "
        "with no goals or obstacles given, else null (custom goals or obstacles: scene names "
        "--scene, obstacles lists them). --scenes N evaluates over N random scenes of "
        "--scene-preset's generator (scene i and its --goals-per-scene goals from --seed + "
        "i), --scenes FILE over a scene list (YAML: scenes: a list of shipped names, scene "
        "files or inline obstacles: mappings); its JSON holds the pooled share of the "
        "planner-reachable goals reached, the median step ratio to the planner and a row "
        "per scene. --scenario 3d-varying-goal or 3d-obstacle evaluates the spatial env "
        "VineNav3D instead (goals x in [0, 4], y and z in [-4, 4] m; the 3D lattice planner; "
        "--goal X Y Z, --goals with x,y,z rows; 100-step limit; docs/env3d.md).",
    )
    src = ev.add_mutually_exclusive_group(required=True)
    src.add_argument(
        "--model",
        type=path,
        default=None,
        help="a saved agent .zip (DQN, SAC, TD3, DDPG, TQC) or a shipped agent's name "
        "(obstacle, varying-goal, clutter, continuous-obstacle, ...)",
    )
    src.add_argument(
        "--policy",
        choices=POLICIES,
        default=None,
        help="a built-in policy: optimal search, one-step look-ahead, uniform",
    )
    ev.add_argument(
        "--scenario",
        choices=(*SCENARIOS, *SCENARIOS3D),
        default=None,
        help="the paper's task: its goal (fixed-goal) and obstacles (obstacle); default "
        "varying-goal; 3d-varying-goal and 3d-obstacle (a sphere of radius 0.5 m about "
        "(1, 2, 0)): the spatial env",
    )
    goals = ev.add_mutually_exclusive_group()
    goals.add_argument(
        "--goal",
        type=finite,
        nargs="+",
        metavar="C",
        default=None,
        help="a fixed goal X Y (m; with a 3d- scenario X Y Z), for every episode",
    )
    goals.add_argument(
        "--goals", type=path, default=None, help="CSV, one x,y per line (3d-: x,y,z)"
    )
    goals.add_argument(
        "--near",
        type=finite,
        default=None,
        metavar="D",
        help="with a 3d- scenario that has obstacles: sample the goals within D m of an "
        "obstacle's surface (D > r_r = 0.05), where the vine must bend round it",
    )
    goals.add_argument(
        "--goal-grid",
        type=finite,
        default=None,
        metavar="STEP",
        help="goals on a grid of spacing STEP m (0.01-4) over x in [0, 4], y in [-4, 4], "
        "those inside an obstacle's safe zone left out (report --heatmap draws its JSON)",
    )
    add_obstacle_args(
        ev,
        without="there are no obstacles, but for --scenario obstacle: a scene agent too acts "
        "in an empty plane)",
    )
    ev.add_argument(
        "--episodes",
        type=count,
        default=None,
        help="episodes: uniform goals from --seed (default 100), or the fixed goal (default 1)",
    )
    add_scene_set_args(
        ev,
        "evaluate over N random scenes of --scene-preset's generator, or over the scenes of "
        "a scene list (YAML), beside each scene's planner",
    )
    ev.add_argument(
        "--max-steps", type=count, default=None, help="episode limit (steps; 200, in 3D 100)"
    )
    ev.add_argument(
        "--success-radius",
        type=finite,
        default=None,
        metavar="R",
        help="success radius (the env's d_max, default 0.1 m), for the planner too",
    )
    ev.add_argument(
        "--self-contact",
        action="store_true",
        help="the vine collides with itself (NavConfig.self_contact), for the planner too",
    )
    ev.add_argument(
        "--seed",
        type=seed,
        default=0,
        help="goal sample and resets (episode i: seed + i; with --scenes, scene i: seed + i)",
    )
    ev.add_argument(
        "--backend", choices=BACKEND_CHOICES, default="mujoco", help="simulator backend"
    )
    add_json_out(ev)
    add_no_progress(ev)


def run_evaluate(args: argparse.Namespace) -> int:
    """Evaluate; write the whole JSON, print it without the episodes (or scene rows)."""
    from vine_mujoco.rl.evaluate import evaluate, goal_grid, read_goal_lines

    if args.scenario in SCENARIOS3D:
        return _run_evaluate3d(args)
    if args.goal is not None and len(args.goal) != 2:
        raise ValueError(f"--goal: give X Y (with a 3d- scenario X Y Z), got {len(args.goal)}")
    if args.near is not None:
        raise ValueError(f"--near: with a 3d- scenario only, got --scenario {args.scenario}")
    if args.max_steps is None:
        args.max_steps = 200
    if args.model is not None:
        refuse_3d_agent(str(args.model), "--model", "give a 3D scenario")
    if args.scenes is not None:
        return _run_scenes(args)
    need(
        "--scenes", {"--goals-per-scene": args.goals_per_scene, "--scene-preset": args.scene_preset}
    )
    if args.json is not None:
        check_output_file(args.json, "--json")
    policy = str(args.model) if args.model is not None else args.policy
    goal_set = read_goal_lines(args.goals) if args.goals is not None else None
    obstacles = obstacles_from(args) if args.obstacle or args.scene else None
    base = base_from(args)
    if args.goal_grid is not None:
        if args.episodes is not None:
            raise ValueError("--episodes and --goal-grid: the grid gives one episode per goal")
        scenario_obstacles = SCENARIOS[args.scenario].obstacles if args.scenario else ()
        keep_out = obstacles if obstacles is not None else scenario_obstacles
        goal_set = (goal_grid(args.goal_grid, keep_out, base), None)
    custom = args.goal is not None or goal_set is not None or obstacles is not None
    scenario = args.scenario
    if scenario is None and not custom:
        scenario = "varying-goal"
    with hint_3d_agent("give a 3d- scenario"):
        result = evaluate(
            policy,
            scenario=scenario,
            goal=tuple(args.goal) if args.goal else None,
            obstacles=obstacles,
            goals=goal_set[0] if goal_set else None,
            goal_labels=goal_set[1] if goal_set else None,
            episodes=args.episodes,
            max_steps=args.max_steps,
            seed=args.seed,
            backend=args.backend,
            success_radius=args.success_radius,
            progress=not args.no_progress,
            self_contact=args.self_contact,
            base=base,
        )
    result["scene"] = args.scene  # the scene's file or name as given (its obstacles listed)
    if args.goal_grid is not None:
        result["goal_grid"] = args.goal_grid
    write_json_doc(result, args.json)
    short = {k: v for k, v in result.items() if k not in ("episodes", "planner_episodes")}
    print(json.dumps(short, indent=2))
    return 0


def _run_evaluate3d(args: argparse.Namespace) -> int:
    """``evaluate --scenario 3d-...``: the spatial env beside the 3D planner."""
    from vine_mujoco.rl.evaluate3d import MAX_STEPS3D, evaluate3d, read_goal_lines3d

    refuse_with(
        args,
        f"--scenario {args.scenario}",
        {
            "--goal-grid": args.goal_grid,
            "--obstacle": args.obstacle,
            "--scene": args.scene,
            "--scenes": args.scenes,
            "--scene-preset": args.scene_preset,
            "--goals-per-scene": args.goals_per_scene,
            "--self-contact": args.self_contact,
        },
    )
    if args.goal is not None and len(args.goal) != 3:
        raise ValueError(f"--goal: a 3D scenario takes X Y Z, got {len(args.goal)} values")
    if args.json is not None:
        check_output_file(args.json, "--json")
    policy = str(args.model) if args.model is not None else args.policy
    goal_set = read_goal_lines3d(args.goals) if args.goals is not None else None
    result = evaluate3d(
        policy,
        scenario=args.scenario,
        goal=tuple(args.goal) if args.goal else None,
        goals=goal_set[0] if goal_set else None,
        goal_labels=goal_set[1] if goal_set else None,
        episodes=args.episodes,
        max_steps=args.max_steps or MAX_STEPS3D,
        seed=args.seed,
        backend=args.backend,
        success_radius=args.success_radius,
        progress=not args.no_progress,
        near=args.near,
    )
    write_json_doc(result, args.json)
    short = {k: v for k, v in result.items() if k not in ("episodes", "planner_episodes")}
    print(json.dumps(short, indent=2))
    return 0


def _run_scenes(args: argparse.Namespace) -> int:
    """``evaluate --scenes``: pooled over the scenes, a row per scene."""
    from vine_mujoco.rl.scene_eval import (
        DEFAULT_SCENE_PRESET,
        evaluate_scenes,
        preset_scenes,
        read_scene_list,
    )

    refuse_with(
        args,
        "--scenes",
        {
            "--scenario": args.scenario,
            "--goal": args.goal,
            "--goals": args.goals,
            "--goal-grid": args.goal_grid,
            "--obstacle": args.obstacle,
            "--scene": args.scene,
            "--episodes": args.episodes,
        },
    )
    if isinstance(args.scenes, Path):
        refuse_with(args, "--scenes FILE", {"--scene-preset": args.scene_preset})
    if args.json is not None:
        check_output_file(args.json, "--json")
    policy = str(args.model) if args.model is not None else args.policy
    preset = None
    if isinstance(args.scenes, Path):
        scenes = read_scene_list(args.scenes)
    else:
        preset = args.scene_preset or DEFAULT_SCENE_PRESET
        scenes = preset_scenes(preset, args.scenes, args.seed)
    doc = evaluate_scenes(
        policy,
        scenes,
        goals_per_scene=args.goals_per_scene or GOALS_PER_SCENE,
        seed=args.seed,
        max_steps=args.max_steps,
        backend=args.backend,
        success_radius=args.success_radius,
        self_contact=args.self_contact,
        progress=not args.no_progress,
    )
    doc = {
        "policy_name": doc.pop("policy_name"),
        "scene_preset": preset,
        "scene_list": str(args.scenes) if preset is None else None,
        "scene_count": len(scenes),
        **doc,
    }
    write_json_doc(doc, args.json)
    print(json.dumps({k: v for k, v in doc.items() if k != "scenes"}, indent=2))
    return 0
