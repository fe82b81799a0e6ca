"""An optimal planner for :class:`~vine_mujoco.envs.VineNavEnv`: breadth-first search.

The dynamics are deterministic and the six actions move (s, kappa) on a lattice
(steps of ``growth_rate * dt`` and ``curvature_rate * dt``), so a breadth-first search
from the start state, stepping the same simulator the agent uses (saving and restoring
its state), finds the fewest steps to every lattice node, and with them to every goal
at once: the fewest steps to a goal is the smallest depth of a node whose tip lies
within ``d_max`` of it (no shallower node on that node's path is, or it would be
shallower itself).

Exact without obstacles: the tip is a function of (s, kappa). With obstacles the shape
also depends on the contact history (two paths to the same (s, kappa) can leave the
vine on different sides of an obstacle); the search keeps the first path to reach each
node, so it is exact for the paths it keeps and may miss goals only another history
reaches. A step whose growth is blocked (the tip stalled against an obstacle) would leave
the lattice and is not expanded: the search keeps to paths whose growth is never cut
short. Every plan it returns replays to the same tip, because it is that path.

Searches are cached on disk, in the user's cache folder
(:func:`~vine_mujoco.config.outputs.user_cache_dir`), by a hash of the task's dynamics,
the package's and MuJoCo's versions; a cache file that cannot be read (truncated, corrupt)
is searched again and replaced, and every cache file is written atomically.
"""

from __future__ import annotations

import warnings
import zipfile
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.outputs import atomic_path, user_cache_dir
from vine_mujoco.config.task import GoalCurriculum, NavConfig
from vine_mujoco.core.frames import to_vine
from vine_mujoco.envs.goals import sample_goals
from vine_mujoco.envs.make import make_env
from vine_mujoco.envs.nav import VineNavEnv
from vine_mujoco.reference.kinematics import planar_tip
from vine_mujoco.rl.search_keys import search_key

HOLD = 2
"""The action that changes nothing (dkappa = 0, ds = 0)."""
MOVES = (0, 1, 3, 4, 5)
"""The actions the search expands, in its order (``HOLD`` changes no lattice node)."""
CACHE_VERSION = 6
"""Bump when the simulator changes so that cached searches are recomputed."""


@dataclass(frozen=True)
class PlanTable:
    """The search tree: one row per lattice node reached, in breadth-first order."""

    s: NDArray[np.float64]
    """Length of each node (m)."""
    kappa: NDArray[np.float64]
    """Target curvature of each node (1/m)."""
    depth: NDArray[np.int64]
    """Fewest steps from the start state."""
    parent: NDArray[np.int64]
    """Index of the node it was first reached from (-1 for the start)."""
    action: NDArray[np.int64]
    """Action taken from the parent (-1 for the start)."""
    tip: NDArray[np.float64]
    """Tip position (x, y) of each node (m), shape (n, 2)."""
    d_max: float
    """Success radius of the task (m)."""
    max_steps: int
    """Depth limit of the search."""

    @property
    def n_nodes(self) -> int:
        """Number of nodes reached."""
        return int(self.s.size)

    def _distance_chunks(self, goals: NDArray):
        """Goal-by-node distance matrices for chunks of 64 goals (bounded memory)."""
        goals = np.atleast_2d(np.asarray(goals, dtype=float))
        for chunk in np.array_split(goals, max(1, len(goals) // 64)):
            yield np.linalg.norm(self.tip[None, :, :] - chunk[:, None, :], axis=2)

    def goal_nodes(self, goals: NDArray, max_steps: int | None = None) -> NDArray[np.int64]:
        """Per goal, the shallowest node within ``d_max`` of it (-1 if none within the limit)."""
        limit = self.max_steps if max_steps is None else max_steps
        out = []
        for dist in self._distance_chunks(goals):
            ok = (dist < self.d_max) & (self.depth[None, :] <= limit)
            # Nodes are in breadth-first order: the first hit is the shallowest.
            first = np.argmax(ok, axis=1)
            out.append(np.where(ok.any(axis=1), first, -1))
        return np.concatenate(out).astype(np.int64)

    def nearest_nodes(self, goals: NDArray, max_steps: int | None = None) -> NDArray[np.int64]:
        """Per goal, the node nearest to it within the step limit (shallowest among ties)."""
        limit = self.max_steps if max_steps is None else max_steps
        out = []
        for dist in self._distance_chunks(goals):
            dist = np.where(self.depth[None, :] <= limit, dist, np.inf)
            out.append(np.argmin(dist, axis=1))
        return np.concatenate(out).astype(np.int64)

    def fewest_steps(self, goal: tuple[float, float], max_steps: int | None = None) -> int | None:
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

    def plan(self, goal: tuple[float, float], max_steps: int | None = None) -> list[int]:
        """Actions to ``goal``: the fewest-step plan, or the way to the nearest node."""
        node = int(self.goal_nodes(np.array([goal]), max_steps)[0])
        if node < 0:
            node = int(self.nearest_nodes(np.array([goal]), max_steps)[0])
        return self.actions_to(node)

    def save(self, path: str | Path) -> None:
        """Write the table as ``.npz`` (atomically: never a truncated file)."""
        with atomic_path(path, name="planner cache") as tmp:
            np.savez_compressed(tmp, **{k: np.asarray(v) for k, v in asdict(self).items()})

    @classmethod
    def load(cls, path: str | Path) -> PlanTable:
        """Read a table written by :meth:`save`."""
        with np.load(path) as z:
            return cls(
                s=z["s"],
                kappa=z["kappa"],
                depth=z["depth"],
                parent=z["parent"],
                action=z["action"],
                tip=z["tip"],
                d_max=float(z["d_max"]),
                max_steps=int(z["max_steps"]),
            )


PAPER_OBSERVATION = {
    "observation": "paper",
    "rays": NavConfig.rays,
    "ray_range": NavConfig.ray_range,
    "surfaces": NavConfig.surfaces,
}
"""``NavConfig`` fields that turn any observation into the paper's (its parameters reset)."""


def planner_config(config: NavConfig) -> NavConfig:
    """The task's dynamics: no goal, no goal changes, no curriculum, the paper's reward.

    The search steps the six discrete actions (a continuous env's box corners give the
    same steps), so a continuous task shares the discrete task's search; the success
    radius ``d_max`` does not change which states are reached either, so searches at
    every radius share one (the table is given the caller's radius).

    The goal, the reward and the goal sampling do not change which states the actions
    reach; with the goal fixed at the base (outside every obstacle; at ``config.base``,
    in the world frame) the env never samples one. The base pose is part of the
    dynamics' key: the table's tips are the env's ``info["tip"]``, in the world frame.
    """
    return replace(
        config,
        action_space="discrete",  # the lattice is the six actions' (a continuous env's corners)
        **PAPER_OBSERVATION,
        d_max=NavConfig.d_max,  # the table carries the caller's success radius
        goal=(config.base.x, config.base.y),
        goal_change_prob=0.0,
        reachable_goals_only=False,
        goal_weight=1.0,
        distance_weight=1.0,
        distance_reward="paper",
        curriculum=GoalCurriculum(),
    )


def _dynamics_text(c: NavConfig) -> str:
    """``repr(c)``, without the base pose where it is the default (keys from before it)."""
    items = [
        f"{f.name}={getattr(c, f.name)!r}"
        for f in fields(c)
        if f.repr and not (f.name == "base" and c.base.identity)
    ]
    return f"{type(c).__qualname__}({', '.join(items)})"


def config_key(config: NavConfig, max_steps: int) -> str:
    """A hash of everything the search depends on, the package's and MuJoCo's versions too.

    The base pose is part of it; at the default pose the key is the one before
    :attr:`NavConfig.base` existed (cached searches stay valid).
    """
    return search_key(_dynamics_text(planner_config(config)), max_steps, CACHE_VERSION)


def lattice_key(s: float, kappa: float) -> tuple[int, int]:
    """The lattice node of (s, kappa): both rounded to 1e-6 (m, 1/m), as integers."""
    return (round(s * 1e6), round(kappa * 1e6))


def expand_lattice(
    env: VineNavEnv, state: tuple, max_steps: int, on_level: Callable[[], None] | None = None
) -> Iterator[tuple[int, int, int, dict]]:
    """Breadth-first expansion of the action lattice from ``state``, the planner's one rule.

    Nodes are numbered in the order they are made, ``state`` 0. From each node of a
    level, in order, each of :data:`MOVES` is stepped unless its unblocked successor's
    :func:`lattice_key` was seen (nothing is simulated then); a blocked step (off the
    lattice: a stalled tip is not expanded) and a step to a seen key are dropped.

    Args:
        env: An env of the task; it must hold ``state`` (``env.load_state(state)``).
        state: The start, a ``save_state()`` of ``env``.
        max_steps: Depth limit.
        on_level: Called after each level.

    Yields:
        ``(level, parent, action, info)`` for each new node, ``env`` holding its state
        (read it before resuming the generator); the node's number is one more than the
        last one yielded.
    """
    seen = {lattice_key(env.length, env.target_curvature)}
    frontier = [(0, state)]
    made = 0
    for level in range(1, max_steps + 1):
        nxt = []
        for node, st in frontier:
            for a in MOVES:
                if lattice_key(*env.successor(st, a)) in seen:
                    continue
                env.load_state(st)
                _, _, _, _, info = env.step(a)
                if info["blocked"]:
                    continue
                key = lattice_key(env.length, env.target_curvature)
                if key in seen:
                    continue
                seen.add(key)
                made += 1
                saved = env.save_state()
                yield level, node, a, info
                nxt.append((made, saved))
        frontier = nxt
        if on_level is not None:
            on_level()
        if not frontier:
            break


def search(
    config: NavConfig,
    max_steps: int = 200,
    progress: bool = False,
    on_node: Callable[[VineNavEnv, dict], None] | None = None,
) -> PlanTable:
    """Breadth-first search over (s, kappa) from the start state, up to ``max_steps``.

    Args:
        config: The task (its goal and goal changes are ignored).
        max_steps: Depth limit (the evaluation's episode length).
        progress: Show a progress bar over depths.
        on_node: Called for every node in the table's order (the start first) with the
            search's env holding the node's state and the info of the step (of the reset)
            that reached it.
    """
    if isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1:
        raise ValueError(f"max_steps must be an integer >= 1, got {max_steps!r}")
    c = planner_config(config)
    env = make_env(c)
    _, info = env.reset(seed=0)
    s, kappa, depth, parent, action = [env.length], [env.target_curvature], [0], [-1], [-1]
    tip = [info["tip"]]
    if on_node is not None:
        on_node(env, info)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=max_steps, desc="planner", unit="depth", leave=False)

    def on_level() -> None:
        if bar is not None:
            bar.update(1)
            bar.set_postfix(nodes=len(s))

    for level, node, a, info in expand_lattice(env, env.save_state(), max_steps, on_level):
        s.append(env.length)
        kappa.append(env.target_curvature)
        depth.append(level)
        parent.append(node)
        action.append(a)
        tip.append(info["tip"])
        if on_node is not None:
            on_node(env, info)
    if bar is not None:
        bar.close()
    env.close()
    return PlanTable(
        s=np.array(s),
        kappa=np.array(kappa),
        depth=np.array(depth, dtype=np.int64),
        parent=np.array(parent, dtype=np.int64),
        action=np.array(action, dtype=np.int64),
        tip=np.array(tip, dtype=float).reshape(-1, 2),
        d_max=config.d_max,
        max_steps=max_steps,
    )


def cached_search(
    config: NavConfig,
    max_steps: int = 200,
    cache_dir: str | Path | None = None,
    progress: bool = False,
) -> PlanTable:
    """:func:`search`, read from ``cache_dir`` when this configuration was searched before.

    ``cache_dir`` defaults to ``planner/`` in :func:`~vine_mujoco.config.outputs.user_cache_dir`.
    """
    folder = Path(cache_dir) if cache_dir is not None else user_cache_dir() / "planner"
    path = folder / f"planner-{config_key(config, max_steps)}.npz"
    if path.is_file():
        try:
            return replace(PlanTable.load(path), d_max=config.d_max)
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
            warnings.warn(
                f"planner cache {str(path)!r} is unreadable ({type(exc).__name__}: {exc}); "
                "searching again",
                stacklevel=2,
            )
    table = search(config, max_steps, progress=progress)
    table.save(path)
    return table


class PlannerPolicy:
    """Follow the planner's fewest-step plan to the episode's goal, then hold.

    The plan is made at the start state; a goal that moves mid-episode keeps the
    current plan (the table only knows paths from the start).
    """

    def __init__(self, table: PlanTable) -> None:
        self.table = table
        self._queue: list[int] = []

    def __call__(self, obs: NDArray, env: VineNavEnv) -> int:
        """The next planned action (``HOLD`` once the plan is done)."""
        base = env.unwrapped if hasattr(env, "unwrapped") else env
        c = base.config
        if base.length == c.s0 and base.target_curvature == c.kappa0:
            goal = base.goal
            self._queue = self.table.plan((float(goal[0]), float(goal[1])))
        return self._queue.pop(0) if self._queue else HOLD


def hard_goal_pool(
    config: NavConfig,
    min_steps: int,
    max_steps: int = 200,
    n_candidates: int = 20_000,
    seed: int = 0,
    cache_dir: str | Path | None = None,
    progress: bool = True,
) -> NDArray[np.float64]:
    """Goals of the config's distribution that the optimal planner needs >= ``min_steps`` for.

    ``n_candidates`` goals are drawn as the environment draws them (reachable only when it
    samples reachable goals) and kept when the planner (:mod:`vine_mujoco.rl.planning`,
    searched once and cached) reaches them within ``max_steps`` but in no fewer than
    ``min_steps``: the long loops near the base and the goals behind an obstacle.

    Raises:
        ValueError: If no candidate is that hard.
    """
    table = cached_search(replace(config, goal=None), max_steps, cache_dir, progress=progress)
    goals = sample_goals(config, n_candidates, seed, reachable_only=config.reachable_goals_only)
    nodes = table.goal_nodes(goals, max_steps)
    steps = np.where(nodes >= 0, table.depth[np.maximum(nodes, 0)], -1)
    pool = goals[steps >= min_steps]
    if not len(pool):
        raise ValueError(f"hard_goal_steps: no goal needs {min_steps} or more planner steps")
    return pool


def lower_bound_steps(
    config: NavConfig, goal: tuple[float, float], radius: float | None = None
) -> int | None:
    """The fewest steps any policy within the rate limits needs to put the tip within R.

    A continuous bound for goals without obstacles: each step changes the curvature by
    at most ``curvature_rate * dt`` and grows by 0 to ``growth_rate * dt`` (up to
    ``s_max``, ``|kappa| <= kappa_max``), and the free tip is a function of (s, kappa)
    (Eq. 1-2), so after n steps the states within reach are exactly the box
    ``s in [s0, s0 + n ds]``, ``kappa in [kappa0 - n dk, kappa0 + n dk]`` (clipped to the
    limits), and the bound is the smallest n whose box holds a tip within ``radius``
    (strictly, as the env's success) of ``goal``. The boxes grow with n, so n is found by
    bisection; each box's nearest tip by a grid of starts, the goal's own arcs among
    them, refined by L-BFGS-B.

    Args:
        config: The task (its rates, limits, start and ``d_max``).
        goal: The goal (x, y) in metres, in the world frame (mapped into the vine's by
            ``config.base``).
        radius: The success radius R (default ``config.d_max``).

    Returns:
        The bound, at least 1 (success is judged after a step, so a goal the start tip
        already reaches takes one), or None when no state reaches it.
    """
    from scipy.optimize import minimize

    c = config
    r = c.d_max if radius is None else float(radius)
    g = to_vine(np.asarray(goal, dtype=float), c.base)
    ds, dk = c.growth_rate * c.dt, c.curvature_rate * c.dt

    def box(n: int) -> tuple[tuple[float, float], tuple[float, float]]:
        s_hi = min(c.s_max, c.s0 + n * ds)
        return (c.s0, s_hi), (
            max(-c.kappa_max, c.kappa0 - n * dk),
            min(c.kappa_max, c.kappa0 + n * dk),
        )

    # the goal's own arcs: kappa = 2 y / (x^2 + y^2), at every pass of the circle
    r2 = float(g @ g)
    k_star = 2.0 * g[1] / r2 if r2 > 0 else 0.0
    exact = []
    if abs(k_star) > 1e-9:
        period = 2 * np.pi / abs(k_star)
        first = 2.0 * np.arctan2(abs(g[1]), g[0]) / abs(k_star)  # the arc turns by 2 phi
        exact = [(first + k * period, k_star) for k in range(int(c.s_max / period) + 2)]
    elif g[1] == 0.0:
        exact = [(g[0], 0.0)]

    def nearest(n: int) -> float:
        (s_lo, s_hi), (k_lo, k_hi) = box(n)
        ss, kk = np.meshgrid(np.linspace(s_lo, s_hi, 48), np.linspace(k_lo, k_hi, 48))
        starts = np.stack([ss.ravel(), kk.ravel()], axis=1)
        if exact:
            clipped = np.clip(np.array(exact), [s_lo, k_lo], [s_hi, k_hi])
            starts = np.concatenate([starts, clipped])
        d2 = np.sum((planar_tip(starts[:, 0], starts[:, 1]) - g) ** 2, axis=1)
        best = float(d2.min())
        if s_hi - s_lo < 1e-12 and k_hi - k_lo < 1e-12:
            return float(np.sqrt(best))
        for x0 in starts[np.argsort(d2)[:6]]:
            res = minimize(
                lambda p: float(np.sum((planar_tip(p[0], p[1]) - g) ** 2)),
                x0,
                method="L-BFGS-B",
                bounds=[(s_lo, s_hi), (k_lo, k_hi)],
            )
            best = min(best, float(res.fun))
        return float(np.sqrt(best))

    # the box stops growing once both ranges reach their limits
    full = int(np.ceil(max((c.s_max - c.s0) / ds, (c.kappa_max + abs(c.kappa0)) / dk))) + 1
    if nearest(full) >= r:
        return None
    lo, hi = 0, full  # nearest(lo) >= r or lo = 0 (the reset: no success there), nearest(hi) < r
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if nearest(mid) < r:
            hi = mid
        else:
            lo = mid
    return hi
