"""Tie-aware planner labels: every node's cost-to-go on the plan table, and the optimal sets.

The breadth-first search (:func:`~vine_mujoco.rl.planning.search`) keeps one path per
lattice node, the first in :data:`~vine_mujoco.rl.planning.MOVES` order; many
interleavings of steering and growth reach a node in the same number of steps, so the
one action it labels at a state is often one of several optimal ones. This module gives
all of them:

- :func:`successor_nodes`: per table node and move, the node its (s, kappa) successor
  lands on (the env's :func:`~vine_mujoco.envs.actions.action_deltas`, keyed by
  :func:`~vine_mujoco.rl.planning.lattice_key`), where the table holds that key;
- :func:`cost_to_go`: per node, the fewest steps to a node whose tip lies within
  ``d_max`` of a goal, through those edges (a shortest path from the goal nodes over the
  reversed edges);
- :func:`optimal_sets`: per node, the moves whose successor's cost is one less (a
  boolean mask over the six actions; ``HOLD`` is never in it).

Exact without obstacles: the tip is a function of (s, kappa), so each edge is the step
the env takes, and the cost at the start node is the search's fewest steps. In contact
the table keeps one history per key, and a step from another history can stall or end
elsewhere: a set is then a prediction, which replay in the simulator tests
(:func:`replay_set_path`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from vine_mujoco.config.task import NavConfig
from vine_mujoco.envs.actions import action_deltas, action_rates
from vine_mujoco.envs.nav import VineNavEnv
from vine_mujoco.rl.planning import HOLD, MOVES, PlanTable, lattice_key

UNREACHABLE = -1
"""The cost-to-go of a node from which no goal node can be reached."""


def successor_nodes(table: PlanTable, config: NavConfig) -> NDArray[np.int64]:
    """Per node and move, the table node its successor key lands on.

    Args:
        table: A search of ``config``'s task.
        config: The task (its rates, ``dt``, ``s_max`` and ``kappa_max``).

    Returns:
        (n_nodes, 6) indices; -1 where the key is not in the table, for ``HOLD`` and for a
        move that leaves the node's own key (steering at ``kappa_max`` without growth).
    """
    rates = action_rates(config)
    index = {
        lattice_key(float(s), float(k)): i
        for i, (s, k) in enumerate(zip(table.s, table.kappa, strict=True))
    }
    out = np.full((table.n_nodes, 6), -1, dtype=np.int64)
    for i, (s, k) in enumerate(zip(table.s.tolist(), table.kappa.tolist(), strict=True)):
        for a in MOVES:
            ds, dk = action_deltas(config, rates, a, s, k)
            j = index.get(lattice_key(s + ds, k + dk), -1)
            out[i, a] = j if j != i else -1
    return out


def goal_mask(table: PlanTable, goal: Sequence[float]) -> NDArray[np.bool_]:
    """Per node, whether its tip lies within ``table.d_max`` of ``goal`` (strictly, m)."""
    g = np.asarray(goal, dtype=float).reshape(2)
    return np.linalg.norm(table.tip - g, axis=1) < table.d_max


def cost_to_go(
    table: PlanTable, successors: NDArray[np.int64], goal: Sequence[float]
) -> NDArray[np.int64]:
    """Per node, the fewest steps to a node within ``d_max`` of ``goal`` (module docstring).

    Args:
        table: The search.
        successors: :func:`successor_nodes` of ``table``.
        goal: The goal (x, y), m, world frame.

    Returns:
        (n_nodes,) steps: 0 at the goal's nodes, :data:`UNREACHABLE` where no edge path
        leads to one.

    Raises:
        ValueError: If ``successors`` is not (n_nodes, 6).
    """
    n = table.n_nodes
    if successors.shape != (n, 6):
        raise ValueError(f"successors must be ({n}, 6), the table's nodes, got {successors.shape}")
    hits = np.flatnonzero(goal_mask(table, goal))
    if hits.size == 0:
        return np.full(n, UNREACHABLE, dtype=np.int64)
    src, dst = np.nonzero(successors >= 0)
    dst = successors[src, dst]
    # reversed edges: from a successor back to its node, so distances from the goal nodes
    reverse = csr_matrix((np.ones(src.size), (dst, src)), shape=(n, n))
    dist = dijkstra(reverse, directed=True, indices=hits, min_only=True, unweighted=True)
    return np.where(np.isfinite(dist), dist, UNREACHABLE).astype(np.int64)


def optimal_sets(successors: NDArray[np.int64], cost: NDArray[np.int64]) -> NDArray[np.bool_]:
    """Per node, the actions that take one step along a fewest-step way to the goal.

    Args:
        successors: :func:`successor_nodes` of the table.
        cost: :func:`cost_to_go` of the goal.

    Returns:
        (n_nodes, 6) mask: action ``a`` at node ``i`` when its successor's cost is
        ``cost[i] - 1``; all False at the goal's nodes (cost 0) and where it is
        :data:`UNREACHABLE`.
    """
    nxt = np.where(successors >= 0, cost[np.maximum(successors, 0)], UNREACHABLE)
    ok = (nxt >= 0) & (nxt == cost[:, None] - 1) & (cost[:, None] > 0)
    return ok


def second_regret(
    successors: NDArray[np.int64], cost: NDArray[np.int64], nodes: NDArray[np.int64]
) -> NDArray[np.float64]:
    """At each of ``nodes``, the steps the best non-optimal action adds to the fewest.

    Args:
        successors: :func:`successor_nodes` of the table.
        cost: :func:`cost_to_go` of the goal.
        nodes: (N,) table nodes with a cost of 1 or more.

    Returns:
        (N,) ``cost[successor] + 1 - cost[node]`` of the cheapest action outside the
        optimal set (1 or more); ``inf`` where every such action loses the goal (its
        successor unreachable, or none: a blocked step), a state where one mistake is
        fatal.
    """
    c = np.where(cost >= 0, cost, np.inf).astype(float)
    succ = successors[nodes]
    nxt = np.where(succ >= 0, c[np.maximum(succ, 0)], np.inf)
    regret = nxt + 1 - c[nodes][:, None]
    regret[regret == 0] = np.inf  # the optimal actions (their successor costs one less)
    return regret.min(axis=1)


def approach_value(
    table: PlanTable, successors: NDArray[np.int64], goal: Sequence[float]
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Per node, the closest the tip can come to ``goal`` from it, and in how many steps.

    The closest approach is the least tip-goal distance over the nodes its successor
    edges reach, itself included; the steps are the fewest edges to such a node (0 at
    it). The episode's step limit is not counted: a node deep in the table may lie
    beyond an episode's remaining steps.

    Returns:
        ``(value, steps)``: (n_nodes,) metres and (n_nodes,) steps.
    """
    g = np.asarray(goal, dtype=float).reshape(2)
    dist = np.hypot(table.tip[:, 0] - g[0], table.tip[:, 1] - g[1])
    n = table.n_nodes
    src, a = np.nonzero(successors >= 0)
    dst = successors[src, a]
    order = np.argsort(dst, kind="stable")  # the reversed edges, grouped by their head
    parents, starts = src[order], np.searchsorted(dst[order], np.arange(n + 1))
    value, steps = np.full(n, np.nan), np.full(n, -1, dtype=np.int64)
    for node in np.argsort(dist, kind="stable"):  # nearest first: the first to reach wins
        if steps[node] >= 0:
            continue
        value[node], steps[node] = dist[node], 0
        level = [node]  # breadth first: every path to ``node`` runs through unassigned nodes
        while level:
            nxt = []
            for j in level:
                for i in parents[starts[j] : starts[j + 1]]:
                    if steps[i] < 0:
                        value[i], steps[i] = dist[node], steps[j] + 1
                        nxt.append(i)
            level = nxt
    return value, steps


def approach_sets(
    successors: NDArray[np.int64], value: NDArray[np.float64], steps: NDArray[np.int64]
) -> NDArray[np.bool_]:
    """Per node, the moves one step along a fewest-step way to its closest approach.

    Args:
        successors: :func:`successor_nodes` of the table.
        value: :func:`approach_value`'s closest approach of the goal (m).
        steps: Its steps to that approach.

    Returns:
        (n_nodes, 6) mask; ``HOLD`` alone at a node that is its own closest approach:
        stay there.
    """
    ok_succ = np.maximum(successors, 0)
    ok = (
        (successors >= 0)
        & (value[ok_succ] == value[:, None])
        & (steps[ok_succ] == steps[:, None] - 1)
    )
    ok[steps == 0, :] = False
    ok[steps == 0, HOLD] = True
    return ok


def set_path(
    successors: NDArray[np.int64],
    cost: NDArray[np.int64],
    start: int,
    rng: np.random.Generator | None = None,
) -> list[int]:
    """A fewest-step action sequence from node ``start`` through the optimal sets.

    At each node it takes the set's first action in :data:`~vine_mujoco.rl.planning.MOVES`
    order, or with ``rng`` a uniformly random one of the set.

    Raises:
        ValueError: If the goal cannot be reached from ``start``.
    """
    if cost[start] == UNREACHABLE:
        raise ValueError(f"start: node {start} cannot reach the goal")
    sets = optimal_sets(successors, cost)
    node, out = start, []
    while cost[node] > 0:
        options = [a for a in MOVES if sets[node, a]]
        a = options[0] if rng is None else options[int(rng.integers(len(options)))]
        out.append(a)
        node = int(successors[node, a])
    return out


def replay_set_path(env: VineNavEnv, state: tuple, actions: Sequence[int]) -> int | None:
    """The step on which ``actions``, stepped from ``state``, end the episode in success.

    ``env`` must have been reset toward the goal; ``state`` is loaded first. None if the
    episode ends otherwise or does not end within ``actions``.
    """
    env.load_state(state)
    for t, a in enumerate(actions, start=1):
        _, _, terminated, truncated, info = env.step(int(a))
        if terminated or truncated:
            return t if info["is_success"] else None
    return None


__all__ = [
    "UNREACHABLE",
    "approach_sets",
    "approach_value",
    "cost_to_go",
    "goal_mask",
    "optimal_sets",
    "replay_set_path",
    "second_regret",
    "set_path",
    "successor_nodes",
]
