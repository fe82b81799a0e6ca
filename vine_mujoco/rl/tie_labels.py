"""Set-valued planner labels of a scene: every optimal action, on and near the planner's paths.

:func:`search_states` is :func:`~vine_mujoco.rl.planning.search` that also keeps each
node's env state. :func:`scene_set_labels` labels a scene's goals with
:mod:`~vine_mujoco.rl.ties`' optimal sets: for each goal the search reaches, the states on
its planner path (the ones :func:`~vine_mujoco.rl.distill.label_scene` labels) and up to
``near`` other table nodes sampled among those on a route at most ``slack`` steps longer
than the fewest (``depth + cost <= fewest + slack``), each observed toward the goal in
``task``'s observation. A clone trains on them with
:func:`~vine_mujoco.rl.cloning.fit`'s ``sets``.

A node's state is the search's history to its key; in contact another history to that key
can differ (module docstring of :mod:`~vine_mujoco.rl.ties`): :func:`check_set_paths`
replays sampled set paths in the simulator and counts the sets that do not hold.
:func:`rollout_set_labels` labels the states a policy drives to with the sets of their
nodes: DAgger without a planner query.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.checks import check_int_at_least
from vine_mujoco.config.task import NavConfig
from vine_mujoco.envs.make import make_env
from vine_mujoco.envs.nav import VineNavEnv
from vine_mujoco.rl.planning import PlanTable, lattice_key, planner_config, search
from vine_mujoco.rl.ties import (
    UNREACHABLE,
    approach_sets,
    approach_value,
    cost_to_go,
    optimal_sets,
    replay_set_path,
    set_path,
    successor_nodes,
)

TIP_TOLERANCE = 0.01
"""How far (m) a simulated edge's tip may end from its node's for the edge to stand."""


def search_states(
    config: NavConfig, max_steps: int = 200
) -> tuple[PlanTable, list[tuple], NDArray[np.bool_]]:
    """:func:`~vine_mujoco.rl.planning.search` of ``config``, each node's state and contact.

    The table is the search's, array for array; ``states[i]`` is node ``i``'s
    ``save_state()`` in an env of ``planner_config(config)`` (it loads into any env of the
    scene) and ``contact[i]`` whether the vine touches an obstacle there.

    Raises:
        ValueError: For ``max_steps`` not an integer >= 1.
    """
    check_int_at_least("max_steps", max_steps, 1)
    states: list[tuple] = []
    contact: list[bool] = []

    def keep(env: VineNavEnv, info: dict) -> None:
        states.append(env.save_state())
        contact.append(bool(info["contacts"]))

    table = search(config, max_steps, on_node=keep)
    return table, states, np.array(contact, dtype=bool)


def checked_successors(
    table: PlanTable,
    states: list[tuple],
    contact: NDArray[np.bool_],
    config: NavConfig,
    tol: float = TIP_TOLERANCE,
) -> tuple[NDArray[np.int64], int]:
    """:func:`~vine_mujoco.rl.ties.successor_nodes`, each edge that touches contact simulated.

    An edge from node ``i`` to node ``j`` other than the search tree's own, where the vine
    touches an obstacle at ``i`` or ``j``, is stepped from ``i``'s state and kept only if
    the step is not blocked and ends with its tip within ``tol`` (m) of ``j``'s. Edges
    between contact-free nodes are kept unsimulated (the free tip is a function of the
    key).

    Returns:
        The successors (dropped edges -1) and the number of edges simulated.
    """
    succ = successor_nodes(table, config)
    env = make_env(planner_config(config))
    env.reset(seed=0)
    simulated = 0
    for i, a in zip(*np.nonzero(succ >= 0), strict=True):
        j = int(succ[i, a])
        if not (contact[i] or contact[j]):
            continue
        if table.parent[j] == i and table.action[j] == a:
            continue
        env.load_state(states[i])
        _, _, _, _, info = env.step(int(a))
        simulated += 1
        if info["blocked"] or np.linalg.norm(info["tip"] - table.tip[j]) > tol:
            succ[i, a] = -1
    env.close()
    return succ, simulated


@dataclass(frozen=True)
class SceneSets:
    """A scene's set-valued labels (:func:`scene_set_labels`), one row per label."""

    obs: NDArray[np.float32]
    """The observation toward the label's goal, ``task``'s kind: (n, D)."""
    sets: NDArray[np.bool_]
    """The optimal actions: (n, 6)."""
    action: NDArray[np.int64]
    """The planner's own action on its path; -1 off it."""
    prev: NDArray[np.int64]
    """The action that led to the state in the search tree (-1 at the reset)."""
    node: NDArray[np.int64]
    """The table node."""
    goal: NDArray[np.int64]
    """The goal's index in the scene's goals."""
    cost: NDArray[np.int64]
    """Steps left on a fewest-step route (>= 1); ``UNREACHABLE`` for an approach label
    (:func:`rollout_set_labels` with ``approach``)."""


def scene_set_labels(
    table: PlanTable,
    states: list[tuple],
    succ: NDArray[np.int64],
    task: NavConfig,
    goals: NDArray[np.float64],
    near: int = 0,
    slack: int = 0,
    seed: int = 0,
) -> SceneSets:
    """Set labels of ``goals`` on their planner paths and at ``near`` nodes beside (module doc).

    Args:
        table: :func:`search_states` of ``task``'s scene.
        states: Its node states.
        succ: Its successors (:func:`checked_successors`).
        task: The scene (``obstacles``) and the observation to record.
        goals: (K, 2) goals, m; the ones the search does not reach within
            ``table.max_steps`` are skipped.
        near: Extra nodes per goal (>= 0), drawn without replacement among the nodes off
            the path with ``1 <= cost`` and ``depth + cost <= fewest + slack``.
        slack: Steps beyond the fewest a near node's route may take (>= 0).
        seed: Seed of the near nodes' draw.

    Raises:
        ValueError: For a negative ``near`` or ``slack``, or ``states`` not one per node.
    """
    check_int_at_least("near", near, 0)
    check_int_at_least("slack", slack, 0)
    if len(states) != table.n_nodes:
        raise ValueError(f"states: give one per node ({table.n_nodes}), got {len(states)}")
    goals = np.asarray(goals, dtype=float).reshape(-1, 2)
    hit = table.goal_nodes(goals, table.max_steps)
    rng = np.random.default_rng(seed)
    rows: list[tuple[int, int, int, int]] = []  # (node, goal, action, cost)
    masks = []
    for k, h in enumerate(hit):
        if h < 0:
            continue
        cost = cost_to_go(table, succ, goals[k])
        sets = optimal_sets(succ, cost)
        path = table.path(int(h))
        acts = table.actions_to(int(h))
        for node, a in zip(path[:-1], acts, strict=True):
            if cost[node] > 0:
                rows.append((node, k, a, int(cost[node])))
                masks.append(sets[node])
        if near:
            fewest = int(table.depth[h])
            ok = (cost >= 1) & (table.depth + cost <= fewest + slack)
            ok[path] = False
            pick = np.flatnonzero(ok)
            pick = rng.choice(pick, size=min(near, pick.size), replace=False)
            for node in np.sort(pick):
                rows.append((int(node), k, -1, int(cost[node])))
                masks.append(sets[node])
    env = make_env(replace(task, goal=None))
    env.reset(seed=0)
    order = sorted(range(len(rows)), key=lambda i: rows[i][0])
    last = -1
    out_obs: list[NDArray[np.float32] | None] = [None] * len(rows)
    for i in order:
        node, k = rows[i][0], rows[i][1]
        if node != last:
            env.load_state(states[node])
            last = node
        out_obs[i] = env.observe_toward(goals[k])
    env.close()
    obs = np.stack(out_obs) if rows else np.zeros((0, env.observation_space.shape[0]))
    r = np.array(rows, dtype=np.int64).reshape(-1, 4)
    return SceneSets(
        obs=obs.astype(np.float32),
        sets=np.array(masks, dtype=bool).reshape(-1, 6),
        action=r[:, 2].copy(),
        prev=table.action[r[:, 0]].copy(),
        node=r[:, 0].copy(),
        goal=r[:, 1].copy(),
        cost=r[:, 3].copy(),
    )


def rollout_set_labels(
    policy: Callable[[NDArray[np.float32]], int],
    table: PlanTable,
    succ: NDArray[np.int64],
    task: NavConfig,
    goals: NDArray[np.float64],
    approach: bool = False,
) -> SceneSets:
    """DAgger's labels without a planner query: the sets at the states a policy drives to.

    For each goal the search reaches, ``policy`` drives one episode from the reset (at
    most ``table.max_steps`` steps) in an env of ``task``; each state it visits whose
    (s, kappa) key is a table node with a cost ``c >= 1`` that still fits the episode
    (``t + c <= max_steps``) is labelled with that node's optimal set, observed as the
    policy saw it. The episode's labels end at its first state without one (off the
    lattice: a stalled growth; or out of reach), from which none follows. The node's
    state is the search's history to that key: in contact the policy's vine there can
    differ, and so can its true set.

    Args:
        policy: Observation to action (0..5), e.g. a deterministic ``model.predict``.
        table: The scene's search.
        succ: Its successors (:func:`checked_successors`).
        task: The scene (``obstacles``) and the policy's observation.
        goals: (K, 2) goals, m.
        approach: Also label the states from which the goal is out of reach (and every
            goal the search does not reach) with the moves that keep the closest
            approach in reach (:func:`~vine_mujoco.rl.ties.approach_sets`), ``cost``
            :data:`~vine_mujoco.rl.ties.UNREACHABLE`; the episode's labels then end only
            off the lattice.

    Returns:
        The labels (``action`` -1; ``prev`` the policy's previous action, -1 at the reset).
    """
    index = {
        lattice_key(s, k): i
        for i, (s, k) in enumerate(zip(table.s.tolist(), table.kappa.tolist(), strict=True))
    }
    goals = np.asarray(goals, dtype=float).reshape(-1, 2)
    hit = table.goal_nodes(goals, table.max_steps)
    env = make_env(replace(task, goal=None))
    obs_rows, masks, rows = [], [], []
    for k, h in enumerate(hit):
        if h < 0 and not approach:
            continue
        cost = cost_to_go(table, succ, goals[k])
        sets = optimal_sets(succ, cost)
        near = approach_sets(succ, *approach_value(table, succ, goals[k])) if approach else None
        obs, _ = env.reset(seed=0, options={"goal": (float(goals[k, 0]), float(goals[k, 1]))})
        prev = -1
        for t in range(table.max_steps):
            node = index.get(lattice_key(env.length, env.target_curvature), -1)
            if node < 0 or cost[node] == 0:
                break
            lost = cost[node] < 0 or t + cost[node] > table.max_steps
            if lost and near is None:
                break
            obs_rows.append(obs)
            masks.append(near[node] if lost else sets[node])
            rows.append((node, k, prev, UNREACHABLE if lost else int(cost[node])))
            prev = int(policy(obs))
            obs, _, terminated, truncated, _ = env.step(prev)
            if terminated or truncated:
                break
    width = env.observation_space.shape[0]
    env.close()
    r = np.array(rows, dtype=np.int64).reshape(-1, 4)
    return SceneSets(
        obs=np.array(obs_rows, dtype=np.float32).reshape(-1, width),
        sets=np.array(masks, dtype=bool).reshape(-1, 6),
        action=np.full(len(r), -1, dtype=np.int64),
        prev=r[:, 2].copy(),
        node=r[:, 0].copy(),
        goal=r[:, 1].copy(),
        cost=r[:, 3].copy(),
    )


@dataclass(frozen=True)
class SetCheck:
    """What :func:`check_set_paths` found."""

    paths: int
    """Set paths replayed."""
    held: int
    """Those that ended in success on exactly their predicted step."""
    early: int
    """Those that succeeded earlier than predicted."""
    failed: int
    """Those that did not succeed within their length (a longer way, a stall, a miss)."""


def check_set_paths(
    table: PlanTable,
    states: list[tuple],
    succ: NDArray[np.int64],
    task: NavConfig,
    goals: NDArray[np.float64],
    starts: int = 1,
    seed: int = 0,
) -> SetCheck:
    """Replay random fewest-step set paths to each reachable goal in the simulator.

    For each goal the search reaches, from the reset and from ``starts - 1`` random nodes
    with a finite cost, a path is drawn that takes a uniformly random action of the
    optimal set at each node (:func:`~vine_mujoco.rl.ties.set_path`) and is replayed from
    the node's state in an env reset toward the goal.

    Raises:
        ValueError: For ``starts`` < 1.
    """
    check_int_at_least("starts", starts, 1)
    goals = np.asarray(goals, dtype=float).reshape(-1, 2)
    hit = table.goal_nodes(goals, table.max_steps)
    rng = np.random.default_rng(seed)
    env = make_env(replace(task, goal=None))
    held = early = failed = paths = 0
    for k, h in enumerate(hit):
        if h < 0:
            continue
        g = (float(goals[k, 0]), float(goals[k, 1]))
        cost = cost_to_go(table, succ, g)
        finite = np.flatnonzero((cost >= 1) & (table.depth + cost <= table.max_steps))
        extra = rng.choice(finite, size=min(starts - 1, finite.size), replace=False)
        for start in [0, *extra.tolist()]:
            if cost[start] == UNREACHABLE or cost[start] == 0:
                continue
            actions = set_path(succ, cost, int(start), rng=rng)
            env.reset(seed=0, options={"goal": g})
            end = replay_set_path(env, states[start], actions)
            paths += 1
            if end == len(actions):
                held += 1
            elif end is not None:
                early += 1
            else:
                failed += 1
    env.close()
    return SetCheck(paths=paths, held=held, early=early, failed=failed)


__all__ = [
    "TIP_TOLERANCE",
    "SceneSets",
    "SetCheck",
    "check_set_paths",
    "checked_successors",
    "rollout_set_labels",
    "scene_set_labels",
    "search_states",
]
