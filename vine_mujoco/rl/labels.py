"""Planner labels as data: visited states, the planner's action at each, shards on disk.

A :class:`LabelSet` holds *states* and *labels*. A state is an env state packed as a
row (:func:`~vine_mujoco.envs.states.pack_state`: the vine's joint angles, s, kappa, the
last rates, the tip), with its scene and the step and action it was reached by from the
scene's reset (``state_parent``, ``state_action``: :meth:`LabelSet.history` gives the
actions from the reset). A label is a state, a goal (x, y, m, world frame) and the
planner's action there, with the plan's remaining length and whether it reaches the
goal (else it is the closest approach, :mod:`~vine_mujoco.rl.state_search`). The
observation is not stored: :func:`label_observations` computes it for any observation
kind (the paper's state, range readings, surfaces, ...) by loading each state into an
env of its scene toward the label's goal, so later code can try several.

A shard is one :class:`LabelSet` as ``.npz`` (:meth:`LabelSet.save`, atomically);
:func:`load_labels` reads a folder of them (``scene-*.npz``, in name order) into one set.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.outputs import atomic_path
from vine_mujoco.config.scene import Scene
from vine_mujoco.config.task import NavConfig
from vine_mujoco.envs.make import make_env
from vine_mujoco.envs.states import STATE_HEAD, stack_states, unpack_state

SHARD_GLOB = "scene-*.npz"
"""The shards :func:`load_labels` reads from a folder."""


@dataclass(frozen=True)
class LabelSet:
    """States and the planner's labels at them (module docstring); arrays in SI units."""

    scenes: dict[int, dict[str, Any]]
    """Per scene index: ``scene`` (the scene file's mapping) and what made it (JSON)."""
    states: NDArray[np.float64]
    """Packed env states, one per row, NaN-padded: (n_states, W)."""
    state_scene: NDArray[np.int64]
    """The scene index of each state."""
    state_parent: NDArray[np.int64]
    """The state it was reached from in one step (-1: the scene's reset state)."""
    state_action: NDArray[np.int64]
    """The action from the parent (-1 at a reset)."""
    state_step: NDArray[np.int64]
    """Steps from the scene's reset."""
    label_state: NDArray[np.int64]
    """The state of each label (a row of ``states``)."""
    goal: NDArray[np.float64]
    """The goal of each label (x, y), m, world frame: (n_labels, 2)."""
    action: NDArray[np.int64]
    """The planner's action (0-5)."""
    steps_left: NDArray[np.int64]
    """The plan's length from the state (0: an empty plan, labelled ``HOLD``)."""
    reachable: NDArray[np.bool_]
    """Whether the plan reaches the goal (else the closest approach)."""

    @property
    def n_states(self) -> int:
        """Number of states."""
        return int(self.states.shape[0])

    @property
    def n_labels(self) -> int:
        """Number of labels."""
        return int(self.label_state.size)

    @property
    def scene(self) -> NDArray[np.int64]:
        """The scene index of each label."""
        return self.state_scene[self.label_state]

    @property
    def step(self) -> NDArray[np.int64]:
        """The episode step of each label's state (steps from the reset)."""
        return self.state_step[self.label_state]

    def obstacles(self, scene: int) -> tuple:
        """The obstacles of scene ``scene`` (``KeyError`` for a scene not in the set)."""
        return Scene.from_mapping(self.scenes[scene]["scene"], f"scene {scene}").obstacles

    def state(self, i: int) -> tuple:
        """State ``i`` as an env's ``save_state()`` tuple, for ``load_state``."""
        return unpack_state(self.states[i])

    def history(self, i: int) -> list[int]:
        """The actions from the scene's reset to state ``i``, through its parents."""
        out = []
        while self.state_parent[i] >= 0:
            out.append(int(self.state_action[i]))
            i = int(self.state_parent[i])
        return out[::-1]

    def state_keys(self) -> list[bytes]:
        """Each state's identity: its scene and its action history from the reset (a digest).

        Not its numbers: the MuJoCo chain keeps its constants per length rounded to
        1e-9 m, so one history replayed after other episodes of an env can end 1e-15 m
        away in the last bits; the history names the state exactly.
        """
        keys: list[bytes | None] = [None] * self.n_states
        for i in range(self.n_states):
            chain = [i]
            while keys[chain[-1]] is None and self.state_parent[chain[-1]] >= 0:
                chain.append(int(self.state_parent[chain[-1]]))
            top = chain[-1]
            if keys[top] is None:  # a reset state (no parent)
                keys[top] = _digest(b"reset", int(self.state_scene[top]))
            for j in reversed(chain[:-1]):
                parent = keys[int(self.state_parent[j])]
                keys[j] = _digest(parent, int(self.state_action[j]))
        return keys  # type: ignore[return-value]

    def label_keys(self) -> list[bytes]:
        """Each label's identity: its state's key and its goal, to the bit (a digest)."""
        keys = self.state_keys()
        return [
            hashlib.sha1(keys[s] + self.goal[k].tobytes()).digest()
            for k, s in enumerate(self.label_state)
        ]

    def save(self, path: str | Path, name: str = "shard") -> None:
        """Write the set as ``.npz`` atomically (never a truncated file at ``path``)."""
        arrays = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "scenes"}
        scenes = json.dumps({str(k): v for k, v in self.scenes.items()}, sort_keys=True)
        with atomic_path(path, name=name) as tmp:
            np.savez_compressed(tmp, scenes=np.array(scenes), **arrays)

    @classmethod
    def read(cls, path: str | Path) -> LabelSet:
        """A set written by :meth:`save`.

        Raises:
            ValueError: For a file that cannot be read or is not such a set, naming it.
        """
        try:
            with np.load(path, allow_pickle=False) as z:
                data = {f.name: z[f.name] for f in fields(cls) if f.name != "scenes"}
                scenes = {int(k): v for k, v in json.loads(str(z["scenes"])).items()}
        except (OSError, ValueError, KeyError, EOFError) as exc:
            raise ValueError(f"{path}: not a label shard ({type(exc).__name__}: {exc})") from None
        n_s, n_l = len(data["states"]), len(data["label_state"])
        sizes = {len(v) for k, v in data.items() if k.startswith("state_")} | {n_s}
        sizes_l = {len(data[k]) for k in ("goal", "action", "steps_left", "reachable")} | {n_l}
        if len(sizes) != 1 or len(sizes_l) != 1 or data["states"].ndim != 2:
            raise ValueError(f"{path}: not a label shard (arrays of unequal lengths)")
        return cls(scenes=scenes, **data)

    @classmethod
    def empty(cls, width: int = STATE_HEAD) -> LabelSet:
        """A set without states or labels."""
        i = np.zeros(0, dtype=np.int64)
        return cls({}, np.zeros((0, width)), i, i, i, i, i, np.zeros((0, 2)), i, i, i.astype(bool))


def concat(sets: list[LabelSet]) -> LabelSet:
    """One set of ``sets`` in order (state indices renumbered; scenes merged).

    Raises:
        ValueError: If two sets give one scene index different scenes.
    """
    if not sets:
        return LabelSet.empty()
    scenes: dict[int, dict[str, Any]] = {}
    for ls in sets:
        for k, v in ls.scenes.items():
            if k in scenes and scenes[k]["scene"] != v["scene"]:
                raise ValueError(f"scenes: scene {k} differs between two label sets")
            scenes.setdefault(k, v)
    width = max(ls.states.shape[1] for ls in sets)
    offsets = np.cumsum([0] + [ls.n_states for ls in sets[:-1]])
    parents = [
        np.where(ls.state_parent >= 0, ls.state_parent + o, -1)
        for ls, o in zip(sets, offsets, strict=True)
    ]
    return LabelSet(
        scenes=scenes,
        states=np.concatenate([_widen(ls.states, width) for ls in sets]),
        state_scene=np.concatenate([ls.state_scene for ls in sets]),
        state_parent=np.concatenate(parents),
        state_action=np.concatenate([ls.state_action for ls in sets]),
        state_step=np.concatenate([ls.state_step for ls in sets]),
        label_state=np.concatenate(
            [ls.label_state + o for ls, o in zip(sets, offsets, strict=True)]
        ),
        goal=np.concatenate([ls.goal for ls in sets]),
        action=np.concatenate([ls.action for ls in sets]),
        steps_left=np.concatenate([ls.steps_left for ls in sets]),
        reachable=np.concatenate([ls.reachable for ls in sets]),
    )


def build_labels(
    scenes: dict[int, dict[str, Any]],
    rows: list[NDArray[np.float64]],
    state_meta: list[tuple[int, int, int, int]],
    labels: list[tuple[int, tuple[float, float], int, int, bool]],
) -> LabelSet:
    """A set from lists (each state's and each label's fields in one tuple).

    Args:
        scenes: Per scene index, its entry (:attr:`LabelSet.scenes`).
        rows: Packed states (:func:`~vine_mujoco.envs.states.pack_state`).
        state_meta: Per state ``(scene, parent, action, step)``.
        labels: Per label ``(state, goal, action, steps_left, reachable)``.
    """
    meta = np.array(state_meta, dtype=np.int64).reshape(-1, 4)
    lab_i = np.array([(s, a, n) for s, _, a, n, _ in labels], dtype=np.int64).reshape(-1, 3)
    return LabelSet(
        scenes=dict(scenes),
        states=stack_states(rows),
        state_scene=meta[:, 0].copy(),
        state_parent=meta[:, 1].copy(),
        state_action=meta[:, 2].copy(),
        state_step=meta[:, 3].copy(),
        label_state=lab_i[:, 0].copy(),
        goal=np.array([g for _, g, _, _, _ in labels], dtype=np.float64).reshape(-1, 2),
        action=lab_i[:, 1].copy(),
        steps_left=lab_i[:, 2].copy(),
        reachable=np.array([r for *_, r in labels], dtype=bool),
    )


def load_labels(folder: str | Path) -> LabelSet:
    """Every shard (``scene-*.npz``) of ``folder`` as one set, in name order.

    Raises:
        ValueError: For a folder that is missing or holds no shard, or an unreadable shard.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise ValueError(f"labels: {str(folder)!r} is not a folder")
    paths = sorted(folder.glob(SHARD_GLOB))
    if not paths:
        raise ValueError(f"labels: {str(folder)!r} holds no label shard ({SHARD_GLOB})")
    return concat([LabelSet.read(p) for p in paths])


def label_observations(
    labels: LabelSet, indices: NDArray[np.int64] | None = None, **options: Any
) -> NDArray[np.float32] | dict[str, NDArray[np.float32]]:
    """The env's observation at each label: its state, scene and goal, in the task ``options``.

    Args:
        labels: The set.
        indices: The labels to observe (default all), in this order.
        **options: :class:`NavConfig` fields of the observation (``observation``,
            ``rays``, ``ray_range``, ``surfaces``; default the paper's 9-D state); not
            ``obstacles``, ``random_scene`` or ``goal`` (the label's are used).

    Returns:
        (len(indices), D) float32, or for ``observation="goal"`` a dict of such arrays.

    Raises:
        ValueError: For a refused or bad option.
    """
    taken = {"obstacles", "random_scene", "goal", "scene"} & set(options)
    if taken:
        raise ValueError(f"options: {sorted(taken)[0]} is the label's own, not an option")
    idx = np.arange(labels.n_labels) if indices is None else np.asarray(indices, dtype=np.int64)
    out: list[Any] = [None] * len(idx)
    scene_of = labels.scene[idx]
    for scene in np.unique(scene_of):
        env = make_env(NavConfig(obstacles=labels.obstacles(int(scene)), **options))
        mine = np.flatnonzero(scene_of == scene)
        goals = labels.goal[idx[mine]]
        order = np.lexsort((goals[:, 1], goals[:, 0]))  # one reset per goal
        last = None
        for j in mine[order]:
            g = tuple(labels.goal[idx[j]].tolist())
            if g != last:
                env.reset(seed=0, options={"goal": g})
                last = g
            env.load_state(labels.state(int(labels.label_state[idx[j]])))
            out[j] = env.observe()
        env.close()
    if out and isinstance(out[0], dict):
        return {k: np.stack([o[k] for o in out]) for k in out[0]}
    return np.stack(out) if out else np.zeros((0, 0), dtype=np.float32)


def _digest(head: bytes, value: int) -> bytes:
    return hashlib.sha1(head + np.int64(value).tobytes()).digest()


def _widen(a: NDArray[np.float64], width: int) -> NDArray[np.float64]:
    if a.shape[1] == width:
        return a
    out = np.full((a.shape[0], width), np.nan)
    out[:, : a.shape[1]] = a
    return out


__all__ = ["SHARD_GLOB", "LabelSet", "build_labels", "concat", "label_observations", "load_labels"]
