"""Set-label shards: one scene's optimal-set labels (and its search) in one ``.npz``.

A shard ``scene-SEED.npz`` of random scene ``SEED`` (``rl.distill.DISTILL_SCENES``; of a
scenario chain, the paper's scene with the goals of ``SEED``) holds
:class:`~vine_mujoco.rl.tie_labels.SceneSets`' arrays (``obs``, ``sets``, ``action``,
``prev``, ``cost``, ``goal``, ``node``; ``cost`` -1 marks an approach label), ``source``
per label (0: on or near the planner's paths, 1: a state a clone drove to), the scene's
search (``table_*``) and checked successors (``succ``), so that a later stage drives on
it without a search, and ``info`` (JSON: seed, labels, rollout and approach labels,
search nodes, circles, walls, seconds). It
is written atomically: a shard that exists is whole.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.obstacles import Obstacle
from vine_mujoco.config.outputs import atomic_path
from vine_mujoco.config.task import NavConfig, scenario
from vine_mujoco.envs.goals import clear_goals
from vine_mujoco.rl.distill import DISTILL_SCENES, draw_scene
from vine_mujoco.rl.planning import PlanTable
from vine_mujoco.rl.tie_labels import (
    checked_successors,
    rollout_set_labels,
    scene_set_labels,
    search_states,
)

SET_FIELDS = ("obs", "sets", "action", "prev", "cost", "goal", "node")
"""The label arrays of a shard (:class:`~vine_mujoco.rl.tie_labels.SceneSets`'), one row a label."""
TABLE_FIELDS = ("s", "kappa", "depth", "parent", "action", "tip")
"""The :class:`~vine_mujoco.rl.planning.PlanTable` arrays a shard keeps (``table_*``)."""


def set_shard_path(folder: str | Path, seed: int) -> Path:
    """The shard of scene ``seed`` in ``folder``."""
    return Path(folder) / f"scene-{seed:07d}.npz"


def scene_task(observation: str, seed: int, scenario_name: str = "") -> NavConfig:
    """Random scene ``seed``'s task as a clone of ``observation`` sees it (``CloneSpec.task``).

    With ``scenario_name`` (``observation="paper"``): that paper scene's task, whatever
    the seed.
    """
    from vine_mujoco.rl.cloning import CloneSpec

    if scenario_name:
        return NavConfig(obstacles=scenario(scenario_name).obstacles)
    scene = draw_scene(DISTILL_SCENES, seed)
    return replace(CloneSpec(observation=observation).task, obstacles=scene.obstacles)


def write_set_shard(
    path: str | Path,
    observation: str,
    seed: int,
    goals: int,
    near: int,
    slack: int,
    max_steps: int = 200,
    policy: Callable[[NDArray[np.float32]], int] | None = None,
    reuse: str | Path | None = None,
    scenario_name: str = "",
    reuse_seed: int | None = None,
    approach: bool = False,
) -> dict[str, Any]:
    """Label random scene ``seed`` and write its shard at ``path``; its ``info``.

    Args:
        path: The shard file (``.npz``; written atomically).
        observation: The clone observation the labels are observed in.
        seed: The scene (``draw_scene(DISTILL_SCENES, seed)``), its goals
            ``clear_goals(.., goals, seed)`` and the near nodes' sampling.
        goals: Goals per scene (>= 1).
        near: Off-path nodes labelled per goal (``scene_set_labels``).
        slack: Their step slack over the fewest steps.
        max_steps: The planner's depth and the episode limit.
        policy: Observation to action: adds the sets of the states it drives to (DAgger).
        reuse: A shard folder of the same scene whose search ``policy`` drives on; no
            search then, and the shard holds ``policy``'s labels only.
        scenario_name: Label this paper scene (``scene_task``) instead; ``seed`` draws
            the goals.
        reuse_seed: The seed of the reused shard (default ``seed``).
        approach: ``policy``'s episodes are labelled past the states the goal is out of
            reach from too (``rollout_set_labels``).

    Raises:
        ValueError: For ``reuse`` without ``policy``, or a ``reuse`` folder without
            this scene's shard.
    """
    t0 = time.perf_counter()
    task = scene_task(observation, seed, scenario_name)
    scene_goals = clear_goals(task.obstacles, goals, seed)
    parts: list[tuple[int, Any]] = []
    if reuse is not None:
        if policy is None:
            raise ValueError("reuse: give a policy to drive on the reused search")
        old = set_shard_path(reuse, seed if reuse_seed is None else reuse_seed)
        if not old.is_file():
            raise ValueError(f"reuse: {str(old)!r} does not exist")
        table, succ = read_shard_search(old, task.d_max, max_steps)
    else:
        table, states, contact = search_states(task, max_steps)
        succ, _ = checked_successors(table, states, contact, task)
        sets = scene_set_labels(table, states, succ, task, scene_goals, near, slack, seed)
        parts.append((0, sets))
    t_search = time.perf_counter() - t0
    circles = sum(isinstance(o, Obstacle) for o in task.obstacles)
    if policy is not None:
        rollout = rollout_set_labels(policy, table, succ, task, scene_goals, approach)
        parts.append((1, rollout))
    cat = {k: np.concatenate([getattr(p, k) for _, p in parts]) for k in SET_FIELDS}
    source = np.concatenate([np.full(len(p.action), s, dtype=np.int64) for s, p in parts])
    info = {
        "seed": seed,
        "labels": int(source.size),
        "rollout_labels": int((source == 1).sum()),
        "approach_labels": int((cat["cost"] < 0).sum()),
        "nodes": int(table.n_nodes),
        "circles": circles,
        "walls": len(task.obstacles) - circles,
        "search_seconds": t_search,
        "seconds": time.perf_counter() - t0,
    }
    tables = {f"table_{f}": getattr(table, f) for f in TABLE_FIELDS}
    with atomic_path(Path(path), "shard") as tmp, open(tmp, "wb") as fh:
        np.savez(fh, **cat, source=source, succ=succ, **tables, info=np.array(json.dumps(info)))
    return info


def read_shard_search(
    path: str | Path, d_max: float, max_steps: int
) -> tuple[PlanTable, NDArray[np.int64]]:
    """The search a shard keeps: its table (``d_max`` m, ``max_steps``) and successors.

    Raises:
        KeyError: For a shard written before shards kept their search.
    """
    with np.load(path) as z:
        arrays = {f: z[f"table_{f}"] for f in TABLE_FIELDS}
        succ = z["succ"]
    return PlanTable(**arrays, d_max=d_max, max_steps=max_steps), succ


def read_set_info(path: str | Path) -> dict[str, Any] | None:
    """A shard's ``info``, or None where it does not read back (to be labelled again)."""
    try:
        with np.load(path) as z:
            return json.loads(str(z["info"]))
    except (OSError, ValueError, KeyError):
        return None


def load_set_shards(folders: Sequence[str | Path], first: int | None = None) -> dict[str, Any]:
    """The shards of ``folders`` (of each its first ``first`` in name order) as arrays.

    Returns:
        ``obs``, ``sets``, ``action``, ``prev``, ``cost``, ``source`` concatenated,
        ``scene`` (each label's shard number) and ``info`` (each shard's).

    Raises:
        ValueError: If the folders hold no shard.
    """
    paths = [p for f in folders for p in sorted(Path(f).glob("scene-*.npz"))[:first]]
    if not paths:
        raise ValueError(f"labels: {[str(f) for f in folders]!r} hold no shard")
    parts = [dict(np.load(p)) for p in paths]
    for p in parts:
        p.setdefault("source", np.zeros(len(p["action"]), dtype=np.int64))
    keys = ("obs", "sets", "action", "prev", "cost", "source")
    out: dict[str, Any] = {k: np.concatenate([p[k] for p in parts]) for k in keys}
    out["scene"] = np.concatenate([np.full(len(p["action"]), i) for i, p in enumerate(parts)])
    out["info"] = [json.loads(str(p["info"])) for p in parts]
    return out


def set_targets(d: dict[str, Any]) -> tuple[NDArray[np.int64], NDArray[np.bool_]]:
    """A set-loss fit's labels and sets: the planner's action where known, else the set's first."""
    act, sets = d["action"], d["sets"]
    return np.where(act >= 0, act, np.argmax(sets, axis=1)), sets


__all__ = [
    "SET_FIELDS",
    "TABLE_FIELDS",
    "load_set_shards",
    "read_set_info",
    "read_shard_search",
    "scene_task",
    "set_shard_path",
    "set_targets",
    "write_set_shard",
]
