"""The optimal planner of :class:`~vine_mujoco.envs.nav3d.VineNav3DEnv`: a lattice search.

The 3D counterpart of :mod:`vine_mujoco.rl.planning`. The 26 actions move ``(s, k1, k2)``
on a lattice of half steering steps (:mod:`vine_mujoco.rl.lattice3d`), about 800 times
the planar one (5.15 million nodes at the defaults). The search is breadth first from the
start state, level by level, in two parts:

* **Free nodes, in closed form.** A node whose free arc (paper Eq. 1-2) clears every
  obstacle, reached by a free step from a free node of the last level, needs no
  simulation: its tip is the arc's, its depth the level
  (:func:`~vine_mujoco.rl.lattice3d.fewest_moves` of its indices from the start's where
  nothing is in the way). A whole level is one vectorised
  step (:func:`~vine_mujoco.rl.lattice3d.free_level`).
* **Contact nodes, simulated.** Every other step — from a simulated node, or a step
  whose child or way touches an obstacle's safe zone (within
  :data:`~vine_mujoco.rl.lattice3d.FREE_MARGIN` of it) — is stepped in the env from its
  parent's state (a free parent is laid on its arc, :meth:`VineNav3DEnv.place_free`),
  and the first path to a node is kept, as in 2D. A blocked step, and one whose target
  would leave the disk (it ends on the rim, off the lattice), is not expanded.

Free nodes of a level come before its simulated nodes, so a node reached both ways is
free. Without obstacles the search is exact: the fewest steps to every node. With them it
is exact for the paths it keeps (a contact history another path leaves may reach goals
this one does not). Free tips are the MuJoCo vine's free rest in closed form
(:func:`~vine_mujoco.rl.lattice3d.chain_tips3d`: its segments along the arc's chords, up
to 0.9 mm off the arc's tip); replays reach them to the settle's tolerance.

Searches are cached on disk like the planar ones (:func:`cached_search3d`).
"""

from __future__ import annotations

import time
import warnings
import zipfile
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.outputs import atomic_path, user_cache_dir
from vine_mujoco.config.task3d import Nav3DConfig
from vine_mujoco.envs.nav3d import VineNav3DEnv
from vine_mujoco.rl.lattice3d import (
    HOLD3D,
    MOVES3D,
    Lattice3D,
    child_of,
    free_level,
    free_steps,
    free_tips3d,
    move_of,
    need_simulation,
)
from vine_mujoco.rl.search_keys import search_key

CACHE_VERSION3D = 5
"""Bump when the simulator or the search changes so that cached searches are redone
(version 3: free tips of the chain, not the arc; version 4: the settle's share follows
the turn of its steps, ``physics.settle3d``; version 5: the settle's cycle rule and the
continuation's last pieces' budget)."""


@dataclass(frozen=True)
class PlanTable3D:
    """The search tree: one row per lattice node reached, in breadth-first order."""

    s: NDArray[np.float64]
    """Length of each node (m)."""
    k: NDArray[np.float64]
    """Target curvature vector of each node (1/m), shape (n, 2)."""
    depth: NDArray[np.int64]
    """Fewest steps from the start state (of the paths kept)."""
    parent: NDArray[np.int64]
    """Index of the node it was first reached from (-1 for the start)."""
    action: NDArray[np.int64]
    """Action taken from the parent (-1 for the start)."""
    tip: NDArray[np.float64]
    """Tip position (x, y, z) of each node, world frame (m), shape (n, 3)."""
    simulated: NDArray[np.bool_]
    """Whether the node was simulated (else its tip is the free arc's)."""
    d_max: float
    """Success radius of the task (m)."""
    max_steps: int
    """Depth limit of the search."""
    seconds: float = 0.0
    """Wall time the search took (s)."""

    @property
    def n_nodes(self) -> int:
        """Number of nodes reached."""
        return int(self.s.size)

    def goal_nodes(self, goals: NDArray, max_steps: int | None = None) -> NDArray[np.int64]:
        """Per goal (rows x, y, z), the shallowest node within ``d_max`` (-1 if none)."""
        limit = self.max_steps if max_steps is None else max_steps
        goals = np.atleast_2d(np.asarray(goals, dtype=float))
        out = np.full(len(goals), -1, dtype=np.int64)
        for n, hits in enumerate(self._tree().query_ball_point(goals, self.d_max)):
            hits = self._within(hits, goals[n], limit)
            if hits.size:
                out[n] = int(hits.min())  # breadth-first order: the shallowest
        return out

    def goal_hits(self, goal: NDArray) -> NDArray[np.int64]:
        """Every node whose tip lies within ``d_max`` of ``goal`` (x, y, z, m), unordered."""
        g = np.asarray(goal, dtype=float)
        return self._within(self._tree().query_ball_point(g, self.d_max), g, self.max_steps)

    def _within(self, hits: list[int], goal: NDArray, limit: int) -> NDArray[np.int64]:
        """The ball query's ``hits`` nearer than ``d_max`` to ``goal``, at most ``limit`` deep."""
        hits = np.asarray(hits, dtype=np.int64)
        if not hits.size:
            return hits
        d = np.linalg.norm(self.tip[hits] - goal, axis=1)
        return hits[(d < self.d_max) & (self.depth[hits] <= limit)]

    def nearest_nodes(self, goals: NDArray, max_steps: int | None = None) -> NDArray[np.int64]:
        """Per goal, the node nearest to it within the step limit (shallowest among ties)."""
        limit = self.max_steps if max_steps is None else max_steps
        goals = np.atleast_2d(np.asarray(goals, dtype=float))
        ok = np.nonzero(self.depth <= limit)[0]
        out = []
        for g in goals:
            d = np.linalg.norm(self.tip[ok] - g, axis=1)
            out.append(int(ok[np.argmin(d)]))
        return np.array(out, dtype=np.int64)

    def nearest_distance(self, goals: NDArray) -> NDArray[np.float64]:
        """Distance (m) of each goal (rows x, y, z) to the nearest node's tip, any depth."""
        return self._tree().query(np.atleast_2d(np.asarray(goals, dtype=float)))[0]

    def _tree(self):
        tree = self.__dict__.get("_kdtree")
        if tree is None:
            from scipy.spatial import cKDTree

            tree = cKDTree(self.tip)
            object.__setattr__(self, "_kdtree", tree)
        return tree

    def fewest_steps(self, goal: tuple[float, float, float], max_steps: int | None = None):
        """Fewest steps to within ``d_max`` of ``goal``, or None if unreachable."""
        node = int(self.goal_nodes(np.array([goal]), max_steps)[0])
        return None if node < 0 else int(self.depth[node])

    def actions_to(self, node: int) -> list[int]:
        """The action sequence from the start state to ``node``."""
        actions = []
        while self.parent[node] >= 0:
            actions.append(int(self.action[node]))
            node = int(self.parent[node])
        return actions[::-1]

    def path(self, node: int) -> list[int]:
        """Node indices from the start to ``node``."""
        nodes = [node]
        while self.parent[nodes[-1]] >= 0:
            nodes.append(int(self.parent[nodes[-1]]))
        return nodes[::-1]

    def plan(self, goal: tuple[float, float, float], max_steps: int | None = None) -> list[int]:
        """Actions to ``goal``: the fewest-step plan, or the way to the nearest node."""
        node = int(self.goal_nodes(np.array([goal]), max_steps)[0])
        if node < 0:
            node = int(self.nearest_nodes(np.array([goal]), max_steps)[0])
        return self.actions_to(node)

    def save(self, path: str | Path) -> None:
        """Write the table as ``.npz`` (atomically: never a truncated file)."""
        data = {k: np.asarray(v) for k, v in asdict(self).items()}
        with atomic_path(path, name="planner cache") as tmp:
            np.savez_compressed(tmp, **data)

    @classmethod
    def load(cls, path: str | Path) -> PlanTable3D:
        """Read a table written by :meth:`save`."""
        with np.load(path) as z:
            return cls(
                s=z["s"],
                k=z["k"],
                depth=z["depth"],
                parent=z["parent"],
                action=z["action"],
                tip=z["tip"],
                simulated=z["simulated"],
                d_max=float(z["d_max"]),
                max_steps=int(z["max_steps"]),
                seconds=float(z["seconds"]),
            )


def planner_config3d(config: Nav3DConfig) -> Nav3DConfig:
    """The task's dynamics: discrete actions, no goal, the default rewards and radius.

    None of what is reset here changes which states the actions reach; searches at every
    success radius share one (the table is given the caller's).

    Raises:
        ValueError: For a ``random_scene`` (the search needs the obstacles fixed).
    """
    if config.random_scene is not None:
        raise ValueError("random_scene: the planner needs fixed obstacles, not a generator")
    d = Nav3DConfig()
    return replace(
        config,
        action_space="discrete",
        goal=None,
        d_max=d.d_max,
        surfaces=d.surfaces,
        ray_range=d.ray_range,
        goal_x_range=d.goal_x_range,
        goal_y_range=d.goal_y_range,
        goal_z_range=d.goal_z_range,
        goal_weight=d.goal_weight,
        distance_weight=d.distance_weight,
        distance_reward=d.distance_reward,
        success_reward=d.success_reward,
        potential_discount=d.potential_discount,
    )


KEY_OMITS_AT = {"self_contact": False}
"""Config fields that enter the cache key only away from these values (fields added after
the first 3D searches: the searches cached before them keep their keys)."""


def config_key3d(config: Nav3DConfig, max_steps: int, version: int = CACHE_VERSION3D) -> str:
    """A hash of everything the search depends on, the package's and MuJoCo's versions too.

    ``version``: the cache version the key is for (default the current one).
    """
    c = planner_config3d(config)
    kept = (
        f
        for f in fields(c)
        if f.name not in KEY_OMITS_AT or getattr(c, f.name) != KEY_OMITS_AT[f.name]
    )
    text = ", ".join(f"{f.name}={getattr(c, f.name)!r}" for f in kept)
    return search_key(text, max_steps, version)


def make_env3d(config: Nav3DConfig) -> VineNav3DEnv:
    """A VineNav3D env of ``config``."""
    return VineNav3DEnv(**{f.name: getattr(config, f.name) for f in fields(config)})


class _Table:
    """The growing node table (arrays, one row per node) and its grid index (node per cell)."""

    def __init__(self, lat: Lattice3D) -> None:
        self.lat = lat
        self.index = np.full(lat.shape, -1, dtype=np.int64)
        cap = int(lat.in_disk().sum()) * lat.n_s  # every node at most once
        self.cols = np.zeros((6, cap), dtype=np.int64)  # m, i, j, depth, parent, action
        self.tips = np.zeros((cap, 3))
        self.simulated = np.zeros(cap, dtype=bool)
        self.n = 0

    def add(
        self,
        cell: tuple[int, int, int],
        depth: int,
        parent: int,
        action: int,
        tip: NDArray,
        simulated: bool,
    ) -> int:
        """Append one node; its number."""
        n = self.n
        self.index[cell] = n
        self.cols[:, n] = (*cell, depth, parent, action)
        self.tips[n] = tip
        self.simulated[n] = simulated
        self.n += 1
        return n

    def cell(self, node: int) -> tuple[int, int, int]:
        """The grid index of ``node``."""
        m, i, j = self.cols[:3, node].tolist()
        return (m, i, j)

    def add_free(
        self, cells: NDArray, depth: int, parents: NDArray, actions: NDArray, tips: NDArray
    ) -> NDArray[np.int64]:
        """Append a level's free nodes (``cells`` (n, 3) in grid order); their numbers."""
        n0, n1 = self.n, self.n + len(cells)
        self.index[tuple(cells.T)] = np.arange(n0, n1)
        self.cols[:3, n0:n1] = cells.T
        self.cols[3, n0:n1] = depth
        self.cols[4, n0:n1] = parents
        self.cols[5, n0:n1] = actions
        self.tips[n0:n1] = tips
        self.n = n1
        return np.arange(n0, n1)


def search3d(
    config: Nav3DConfig,
    max_steps: int = 100,
    progress: bool = False,
    simulate_all: bool = False,
) -> PlanTable3D:
    """Breadth-first search over ``(s, k1, k2)`` from the start state, up to ``max_steps``.

    Args:
        config: The task (its goal, rewards and observation are ignored).
        max_steps: Depth limit (the evaluation's episode length; VineNav3D-v0's is 100).
        progress: Show a progress bar over depths.
        simulate_all: Simulate every step (no closed form): the reference the closed form
            is tested against, slow beyond a few levels.

    Raises:
        ValueError: For ``max_steps`` not an integer >= 1, or a ``random_scene``.
    """
    if isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1:
        raise ValueError(f"max_steps must be an integer >= 1, got {max_steps!r}")
    t0 = time.perf_counter()
    c = planner_config3d(config)
    lat = Lattice3D.of(c, max_steps)
    env = make_env3d(c)
    env.reset(seed=0)
    _, steps, valid = free_steps(lat, c)
    if simulate_all:
        steps = {a: np.zeros_like(v) for a, v in steps.items()}
    table = _Table(lat)
    seen = np.zeros(lat.shape, dtype=bool)
    seen[lat.start] = True
    table.add(lat.start, 0, -1, -1, env.sim.tip(), False)
    frontier = np.zeros(lat.shape, dtype=bool)
    frontier[lat.start] = True
    sim_frontier: list[tuple[int, tuple]] = []  # (node, saved state) of the last level
    free_prev = np.array([0])  # node numbers of the last level's free nodes
    moves = np.array([move_of(a) for a in range(max(MOVES3D) + 1)], dtype=np.int64)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=max_steps, desc="planner 3d", unit="depth", leave=False)
    for level in range(1, max_steps + 1):
        # free nodes: one vectorised step from the last level's free nodes
        new, act = free_level(lat, steps, seen, frontier)
        cells = np.argwhere(new)
        acts = act[new].astype(np.int64)
        parents = table.index[tuple((cells - moves[acts]).T)] if len(cells) else np.zeros(0, int)
        s = lat.s_of(cells[:, 0])
        k = lat.k_of(cells[:, 1], cells[:, 2])
        tips = free_tips3d(c, s, k) if len(cells) else np.zeros((0, 3))
        free_now = table.add_free(cells, level, parents, acts, tips)
        seen |= new
        # simulated nodes: the other steps from the last level, breadth first
        nxt: list[tuple[int, tuple]] = []
        need = need_simulation(lat, steps, valid, seen, frontier)
        for node, state, free in _expanding(env, table, free_prev, need, sim_frontier):
            cell = table.cell(node)
            for a in MOVES3D:
                if free and (steps[a][cell] or not valid[a][cell] or seen[child_of(cell, a)]):
                    continue  # a free step (closed form), off the lattice, or seen
                target = lat.index(*env.successor(state, a))
                if target is None or seen[target]:
                    continue
                env.load_state(state)
                *_, info = env.step(a)
                if info["blocked"]:
                    continue
                got = lat.index(env.length, env.target_curvature)
                if got is None or seen[got]:
                    continue
                seen[got] = True
                n = table.add(got, level, node, a, info["tip"], True)
                nxt.append((n, env.save_state()))
        frontier = new
        free_prev = free_now
        sim_frontier = nxt
        if bar is not None:
            bar.update(1)
            bar.set_postfix(nodes=table.n, simulated=int(table.simulated[: table.n].sum()))
        if not frontier.any() and not sim_frontier:
            break
    if bar is not None:
        bar.close()
    env.close()
    m, i, j, depth, parent, action = table.cols[:, : table.n]
    return PlanTable3D(
        s=lat.s_of(m),
        k=lat.k_of(i, j).reshape(-1, 2),
        depth=depth.copy(),
        parent=parent.copy(),
        action=action.copy(),
        tip=table.tips[: table.n].copy(),
        simulated=table.simulated[: table.n].copy(),
        d_max=config.d_max,
        max_steps=max_steps,
        seconds=time.perf_counter() - t0,
    )


def _expanding(env: VineNav3DEnv, table: _Table, free_prev, need, sim_frontier):
    """The last level's nodes to expand by simulation: ``(node, state, free)``.

    The free nodes with a step to simulate (``need``) first, laid on their arcs; then the
    simulated nodes with their saved states.
    """
    lat = table.lat
    for node in free_prev.tolist():
        cell = table.cell(node)
        if not need[cell]:
            continue
        k = lat.k_of(cell[1], cell[2])
        env.place_free(float(lat.s_of(cell[0])), (float(k[0]), float(k[1])))
        yield node, env.save_state(), True
    for node, state in sim_frontier:
        yield node, state, False


def cache_path3d(config: Nav3DConfig, max_steps: int, cache_dir: str | Path | None = None) -> Path:
    """Where :func:`cached_search3d` keeps the search of ``config`` to ``max_steps``."""
    folder = Path(cache_dir) if cache_dir is not None else user_cache_dir() / "planner"
    return folder / f"planner3d-{config_key3d(config, max_steps)}.npz"


def cached_search3d(
    config: Nav3DConfig,
    max_steps: int = 100,
    cache_dir: str | Path | None = None,
    progress: bool = False,
) -> PlanTable3D:
    """:func:`search3d`, read from ``cache_dir`` when this configuration was searched before.

    ``cache_dir`` defaults to ``planner/`` in :func:`~vine_mujoco.config.outputs.user_cache_dir`;
    an unreadable cache file is searched again and replaced.
    """
    path = cache_path3d(config, max_steps, cache_dir)
    if path.is_file():
        try:
            return replace(PlanTable3D.load(path), d_max=config.d_max)
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
            warnings.warn(
                f"planner cache {str(path)!r} is unreadable ({type(exc).__name__}: {exc}); "
                "searching again",
                stacklevel=2,
            )
    table = search3d(config, max_steps, progress=progress)
    table.save(path)
    return table


class PlannerPolicy3D:
    """Follow the 3D planner's fewest-step plan to the episode's goal, then hold.

    The plan is made at the start state (the first call after a reset, recognised by the
    start's length and target).
    """

    def __init__(self, table: PlanTable3D) -> None:
        self.table = table
        self._queue: list[int] = []

    def __call__(self, obs: NDArray, env: VineNav3DEnv) -> int:
        """The next planned action (:data:`~vine_mujoco.rl.lattice3d.HOLD3D` once done)."""
        base = env.unwrapped if hasattr(env, "unwrapped") else env
        c = base.config
        if base.length == c.s0 and tuple(base.target_curvature) == tuple(c.k0):
            goal = base.goal
            self._queue = self.table.plan(tuple(float(v) for v in goal))
        return self._queue.pop(0) if self._queue else HOLD3D


__all__ = [
    "CACHE_VERSION3D",
    "PlanTable3D",
    "PlannerPolicy3D",
    "cache_path3d",
    "cached_search3d",
    "config_key3d",
    "make_env3d",
    "planner_config3d",
    "search3d",
]
