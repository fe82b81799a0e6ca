"""Planner labels at scale (``vine-mujoco distill``): what is labelled, scene by scene.

Scene ``i`` of a run is drawn from ``seed + i`` by the package's scene sampler
(:func:`~vine_mujoco.core.scenes.sample_scene`, clear of the start vine, as
:func:`~vine_mujoco.rl.scene_eval.preset_scenes` draws them), by default from
:data:`DISTILL_SCENES`; its ``goals_per_scene`` goals are
:func:`~vine_mujoco.envs.goals.clear_goals` of the same seed (uniform in x in [0, 4],
y in [-4, 4], outside every safe zone): a run over a preset's generator labels the very
scenes and goals that ``evaluate --scenes`` with that preset and seed scores, so training
and test sets must take disjoint seeds. The task is the default one (MuJoCo, the paper's
rates and limits, ``d_max`` 0.1 m).

:func:`label_scene` searches a scene once (:func:`~vine_mujoco.rl.planning.search`, up to
``max_steps``) and replays each goal's plan from the reset in the env: every state on it
is kept once (a node of the search tree) and labelled with the plan's action there. A
goal the search does not reach is labelled along the way to its closest approach (the
tree's node nearest it, as :meth:`~vine_mujoco.rl.planning.PlanTable.plan` follows); a
replay that does not end at the goal on its last step (or reaches it earlier) labels
nothing and is counted in ``replay_failures``. The run itself (folder, pool, resume,
summary) is :mod:`~vine_mujoco.rl.distill_run`.
"""

from __future__ import annotations

import contextlib
import math
import signal
import threading
import time
from collections.abc import Iterator
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np

from vine_mujoco.config.checks import check_int_at_least
from vine_mujoco.config.obstacles import Obstacle
from vine_mujoco.config.scene import RandomScene, Scene
from vine_mujoco.config.task import NavConfig
from vine_mujoco.core.scenes import sample_scene
from vine_mujoco.envs.make import make_env
from vine_mujoco.envs.states import pack_state
from vine_mujoco.reference.arcs import free_arc_points
from vine_mujoco.rl.labels import LabelSet, build_labels
from vine_mujoco.rl.planning import HOLD, config_key, planner_config, search

DISTILL_SCENES = RandomScene(
    circles=(2, 6), walls=(0, 2), radius=(0.2, 0.5), wall_length=(0.6, 1.5)
)
"""The test distribution of random scenes (issue 33): 2-6 circles of radius 0.2-0.5 m,
0-2 walls 0.6-1.5 m long, centres x in [0.6, 4], y in [-3.5, 3.5] (the other ranges
:class:`~vine_mujoco.config.scene.RandomScene`'s defaults)."""
FORMAT = 1
"""The shards' layout; a run of another format is not resumed."""


@dataclass(frozen=True)
class DistillSpec:
    """What a distill run labels (module docstring); checked on construction.

    Raises:
        ValueError: For a count or seed out of range, naming it.
    """

    scenes: int
    """Scenes (>= 1), scene ``i`` from ``seed + i``."""
    seed: int = 0
    """Seed of scene 0 (>= 0)."""
    goals_per_scene: int = 60
    """Goals per scene (>= 1)."""
    max_steps: int = 200
    """The search's depth limit, the episode limit (>= 1)."""
    generator: RandomScene = field(default=DISTILL_SCENES)
    """The random-scene generator."""
    source: str = "distill"
    """Name of the generator in each scene's ``source`` (``distill:SEED``)."""

    def __post_init__(self) -> None:
        check_int_at_least("scenes", self.scenes, 1)
        check_int_at_least("seed", self.seed, 0)
        check_int_at_least("goals_per_scene", self.goals_per_scene, 1)
        check_int_at_least("max_steps", self.max_steps, 1)
        if not isinstance(self.generator, RandomScene):
            raise ValueError(f"generator must be a RandomScene, got {self.generator!r}")

    def settings(self) -> dict[str, Any]:
        """The settings as JSON, with the dynamics' key (package and MuJoCo versions)."""
        doc = asdict(self)
        doc["generator"] = {
            k: list(v) if isinstance(v, tuple) else v for k, v in doc["generator"].items()
        }
        doc["dynamics"] = config_key(NavConfig(), self.max_steps)
        doc["format"] = FORMAT
        return doc


def draw_scene(generator: RandomScene, seed: int) -> Scene:
    """Scene ``seed`` of ``generator``, clear of the default start vine (as ``preset_scenes``)."""
    task = NavConfig()
    start = free_arc_points(task.s0, task.kappa0, max(2, math.ceil(task.s0 / 0.05)))
    return sample_scene(generator, np.random.default_rng(seed), start, task.vine.robot_radius)


def label_scene(
    scene: Scene, goals: np.ndarray, max_steps: int, index: int, source: str = ""
) -> LabelSet:
    """Search ``scene`` once and label every goal's plan (module docstring).

    Args:
        scene: The obstacles (the default base pose).
        goals: (K, 2) goals, m.
        max_steps: The search's depth limit (>= 1).
        index: The scene's index in the labels (its seed).
        source: Where it came from (``distill:SEED``).

    Returns:
        The labels; ``scenes[index]`` holds ``scene``, ``source``, ``circles``, ``walls``,
        ``goals``, ``goal_steps`` (fewest steps, -1 unreachable), ``replay_failures``
        (goal indices), ``nodes``, ``search_seconds`` and ``replay_seconds``.
    """
    task = NavConfig(obstacles=scene.obstacles)
    t0 = time.perf_counter()
    table = search(task, max_steps)
    t1 = time.perf_counter()
    goals = np.asarray(goals, dtype=float).reshape(-1, 2)
    hit = table.goal_nodes(goals, max_steps)
    near = table.nearest_nodes(goals, max_steps)
    env = make_env(replace(planner_config(task), goal=None, d_max=task.d_max))
    rows, state_meta, labels, failed = [], [], [], []
    state_of: dict[int, int] = {}  # search node -> state row

    def keep(node: int, step: int) -> int:
        if node not in state_of:
            p = int(table.parent[node])
            state_of[node] = len(rows)
            rows.append(pack_state(env.save_state()))
            parent = state_of[p] if p >= 0 else -1
            state_meta.append((index, parent, int(table.action[node]), step))
        return state_of[node]

    for k, g in enumerate(goals):
        reach = bool(hit[k] >= 0)
        path = table.path(int(hit[k] if reach else near[k]))
        actions = table.actions_to(path[-1])
        env.reset(seed=0, options={"goal": (float(g[0]), float(g[1]))})
        mine = [keep(path[0], 0)]
        ok = True
        for t, a in enumerate(actions):
            _, _, terminated, _, _ = env.step(a)
            if terminated != (reach and t == len(actions) - 1):
                ok = False
                break
            mine.append(keep(path[t + 1], t + 1))
        if not ok:
            failed.append(k)
            continue
        goal = (float(g[0]), float(g[1]))
        if not actions:
            labels.append((mine[0], goal, HOLD, 0, reach))
        for t, a in enumerate(actions):
            labels.append((mine[t], goal, a, len(actions) - t, reach))
    env.close()
    steps = np.where(hit >= 0, table.depth[np.maximum(hit, 0)], -1)
    meta = {
        "scene": scene.to_mapping(),
        "source": source,
        "circles": sum(isinstance(o, Obstacle) for o in scene.obstacles),
        "walls": sum(not isinstance(o, Obstacle) for o in scene.obstacles),
        "goals": goals.tolist(),
        "goal_steps": steps.tolist(),
        "replay_failures": failed,
        "nodes": table.n_nodes,
        "search_seconds": t1 - t0,
        "replay_seconds": time.perf_counter() - t1,
    }
    return build_labels({index: meta}, rows, state_meta, labels)


@contextlib.contextmanager
def deferred_interrupt() -> Iterator[None]:
    """Hold Ctrl-C (SIGINT) until the block ends, then raise it as ``KeyboardInterrupt``.

    For work a signal must not cut short, such as numba's first compile (an interrupt
    inside its callbacks leaves a half-built kernel). Outside the main thread the block
    runs as it is.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    received: list[int] = []
    old = signal.signal(signal.SIGINT, lambda signum, frame: received.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)
    if received:
        raise KeyboardInterrupt


def warm_up() -> None:
    """Load the compiled kernels (one short episode) so that no scene's timing holds it.

    A Ctrl-C meanwhile waits for the kernels (:func:`deferred_interrupt`).
    """
    with deferred_interrupt():
        env = make_env(NavConfig(obstacles=((1.0, 1.0, 0.3),), goal=(2.0, 0.0)))
        env.reset(seed=0)
        env.step(1)
        env.close()


__all__ = [
    "DISTILL_SCENES",
    "FORMAT",
    "DistillSpec",
    "deferred_interrupt",
    "draw_scene",
    "label_scene",
    "warm_up",
]
