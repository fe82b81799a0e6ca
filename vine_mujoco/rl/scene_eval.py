"""A policy over many scenes, beside the optimal planner of each (``evaluate --scenes``).

Scene ``i`` of a set (drawn by a preset's random-scene generator from ``seed + i``, or
the ``i``-th entry of a scene list) gets ``goals_per_scene`` goals uniform over the
task's goal ranges and outside every obstacle's safe zone, drawn from ``seed + i``; each
goal is one episode of :func:`~vine_mujoco.rl.evaluate.evaluate` (resets ``seed + i +
k``), the policy beside the planner of that scene (searched once and cached). A goal is
*reachable* when the planner reaches it. Pooled over the scenes: the share of reachable
goals the policy reached and its median step ratio to the planner over the goals both
reached.

A scene list is a YAML file with one key, ``scenes``, a list whose entries are a shipped
scene's name, a scene file (a relative path is read from the list's folder) or an
inline scene (a scene file's mapping)::

    scenes:
      - paper                          # a shipped scene
      - walls.yaml                     # a scene file beside this list
      - obstacles:                     # an inline scene
          - circle: [1.5, 2.0, 0.4]
          - wall: [2.0, -1.0, 3.0, 1.0, 0.05]
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from numpy.typing import NDArray

from vine_mujoco.config import SceneObstacle, VineConfig
from vine_mujoco.config.checks import check_int_at_least
from vine_mujoco.config.obstacles import check_obstacles, obstacle_values
from vine_mujoco.config.scene import Scene, as_scene
from vine_mujoco.config.yamlload import load_yaml, yaml_problem
from vine_mujoco.core.scenes import sample_scene
from vine_mujoco.envs.goals import clear_goals
from vine_mujoco.reference.arcs import free_arc_points
from vine_mujoco.rl.evaluate import evaluate
from vine_mujoco.rl.presets import load_preset

DEFAULT_SCENE_PRESET = "clutter"
"""The preset whose random-scene generator draws ``evaluate --scenes N``'s scenes."""
SceneSet = list[tuple[str, tuple[SceneObstacle, ...]]]
"""Scenes with where each came from (``clutter:5000``, a file, ``list.yaml: scenes[2]``)."""


def preset_scenes(preset: str, n: int, seed: int) -> SceneSet:
    """The ``n`` scenes of ``preset``'s random-scene generator, scene ``i`` from ``seed + i``.

    Each is drawn as training draws it: clear of the preset's start vine (``env.s0``,
    ``env.kappa0``) by the generator's ``start_clearance``.

    Args:
        preset: A shipped preset's name or a preset file with ``scene: random``.
        n: Scenes (>= 1).
        seed: Seed of scene 0 (>= 0).

    Raises:
        ValueError: For a bad preset, one without ``scene: random``, or ``n``/``seed``
            out of range.
    """
    check_int_at_least("scenes", n, 1)
    check_int_at_least("seed", seed, 0)
    try:
        cfg = load_preset(preset)
    except ValueError as exc:
        raise ValueError(f"scene_preset: {exc}") from None
    if cfg.scene != "random":
        raise ValueError(
            f"scene_preset: {preset!r} draws no random scenes (its scene is {cfg.scene!r}, "
            "not 'random')"
        )
    task = cfg.env
    start = free_arc_points(task.s0, task.kappa0, max(2, math.ceil(task.s0 / 0.05)))
    rr = task.vine.robot_radius
    name = Path(preset).stem
    return [
        (
            f"{name}:{seed + i}",
            sample_scene(cfg.random_scene, np.random.default_rng(seed + i), start, rr).obstacles,
        )
        for i in range(n)
    ]


def read_scene_list(path: str | os.PathLike[str]) -> SceneSet:
    """The scenes of a scene list (YAML, see the module docstring), in its order.

    Raises:
        ValueError: ``"{path}: ..."`` for a missing or unreadable file, invalid YAML, a
            missing or empty ``scenes`` list, another key, or a bad entry (naming it,
            ``scenes[2]``, with the scene's own error).
    """
    path = Path(path)
    try:
        data = load_yaml(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise ValueError(f"{path}: cannot read the scene list ({reason})") from None
    except yaml.YAMLError as exc:
        raise ValueError(f"{path}: invalid YAML{yaml_problem(exc)}") from None
    if not isinstance(data, dict) or set(data) != {"scenes"}:
        raise ValueError(f"{path}: a scene list is a mapping with the one key 'scenes'")
    entries = data["scenes"]
    if not isinstance(entries, list) or not entries:
        raise ValueError(f"{path}: scenes must be a non-empty list")
    out: SceneSet = []
    rr = VineConfig().robot_radius
    for i, entry in enumerate(entries):
        where = f"{path}: scenes[{i}]"
        try:
            if isinstance(entry, dict):
                source, scene = where, Scene.from_mapping(entry, "inline scene")
            elif isinstance(entry, str) and entry.strip():
                bare = "/" not in entry and not entry.lower().endswith((".yaml", ".yml"))
                source = entry if bare else str(path.parent / entry)
                scene = as_scene(source)
            else:
                raise ValueError("must be a shipped scene's name, a scene file or a mapping")
            if not scene.base.identity:
                raise ValueError(
                    f"a scene list takes scenes without a base pose (this one's base is "
                    f"{[scene.base.x, scene.base.y, scene.base.heading]}); evaluate it alone "
                    "with --scene"
                )
            out.append((source, check_obstacles(scene.obstacles, rr)))
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from None
    return out


def evaluate_scenes(
    policy: str,
    scenes: SceneSet,
    goals_per_scene: int = 20,
    seed: int = 0,
    max_steps: int = 200,
    backend: str = "mujoco",
    success_radius: float | None = None,
    self_contact: bool = False,
    cache_dir: str | Path | None = None,
    progress: bool = True,
) -> dict[str, Any]:
    """Evaluate ``policy`` over ``scenes`` beside each scene's planner (module docstring).

    Args:
        policy: ``random``, ``greedy``, ``planner``, a shipped agent's name or an SB3 zip.
        scenes: The scenes (:func:`preset_scenes`, :func:`read_scene_list`); scene ``i``'s
            goals and resets come from ``seed + i``.
        goals_per_scene: Goals per scene (>= 1).
        seed: Seed of scene 0's goals (>= 0).
        max_steps: Episode limit, for the planner too (>= 1).
        backend: Simulator backend.
        success_radius: Success radius R (m; default the env's 0.1), for the planner too.
        self_contact: The vine collides with itself, for the planner too.
        cache_dir: Where planner searches are cached (default the user cache folder).
        progress: Show a progress bar over the scenes.

    Returns:
        ``pooled``: ``goals``, ``reachable_goals``, ``reached`` (of those),
        ``success_rate_reachable`` (None without reachable goals) and
        ``step_ratio_to_planner`` (median over the goals both reached, None without);
        ``scenes``: per scene ``scene`` (its index), ``source``, ``obstacles``, ``goals``,
        ``reachable`` and ``reached``; and the settings.

    Raises:
        ValueError: For a bad policy, count, seed or setting (before any episode).
    """
    check_int_at_least("goals_per_scene", goals_per_scene, 1)
    check_int_at_least("seed", seed, 0)
    if not scenes:
        raise ValueError("scenes: give at least one scene")
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(scenes), desc=f"evaluate {Path(policy).name}", unit="scene")
    rows, hits, reach, ratios = [], 0, 0, []
    try:
        for i, (source, obstacles) in enumerate(scenes):
            goals = clear_goals(obstacles, goals_per_scene, seed + i)
            res = evaluate(
                policy,
                scenario=None,
                obstacles=obstacles,
                goals=goals,
                max_steps=max_steps,
                seed=seed + i,
                backend=backend,
                success_radius=success_radius,
                self_contact=self_contact,
                cache_dir=cache_dir,
                progress=False,
                keep_trajectories=False,
            )
            runs, plans = res["episodes"], res["planner_episodes"]
            ok = [r["success"] for r, q in zip(runs, plans, strict=True) if q["success"]]
            hits, reach = hits + sum(ok), reach + len(ok)
            ratios += [
                r["steps"] / q["steps"]
                for r, q in zip(runs, plans, strict=True)
                if r["success"] and q["success"] and q["steps"] > 0
            ]
            rows.append(
                {
                    "scene": i,
                    "source": source,
                    "obstacles": [obstacle_values(o) for o in obstacles],
                    "goals": len(goals),
                    "reachable": len(ok),
                    "reached": int(sum(ok)),
                }
            )
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return {
        "policy_name": policy,
        "seed": seed,
        "goals_per_scene": goals_per_scene,
        "max_steps": max_steps,
        "backend": backend,
        "success_radius": res["success_radius"],
        "self_contact": self_contact,
        "pooled": {
            "goals": sum(r["goals"] for r in rows),
            "reachable_goals": reach,
            "reached": int(hits),
            "success_rate_reachable": hits / reach if reach else None,
            "step_ratio_to_planner": float(np.median(ratios)) if ratios else None,
        },
        "scenes": rows,
    }


def first_reachable_goal(
    obstacles: tuple[SceneObstacle, ...],
    goals: NDArray[np.float64],
    seed: int,
    max_steps: int = 200,
) -> int | None:
    """The index of the first of ``goals`` the planner reaches within ``max_steps``, or None.

    The planner's episodes are :func:`evaluate_scenes`' (resets ``seed + k``, MuJoCo).
    """
    plans = evaluate(
        "planner",
        scenario=None,
        obstacles=obstacles,
        goals=goals,
        max_steps=max_steps,
        seed=seed,
        progress=False,
        keep_trajectories=False,
    )["planner_episodes"]
    return next((k for k, q in enumerate(plans) if q["success"]), None)
