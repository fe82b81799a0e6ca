"""The 3D planner's optimal actions from any lattice state: the labels of the 3D clones.

In free space the vine's state is its lattice node ``(m, i, j)`` (length, target indices;
:class:`~vine_mujoco.rl.lattice3d.Lattice3D`) and its tip the free arc's (paper Eq. 1-2),
and each action moves the indices by a fixed ``(dm, di, dj)``
(:func:`~vine_mujoco.rl.lattice3d.move_of`). So the fewest steps from a node to a goal
are, over the lattice nodes whose tip lies within ``d_max`` of the goal and whose length
is not shorter, the least :func:`~vine_mujoco.rl.lattice3d.fewest_moves` of the index
differences; an action is optimal when its child's count is one less. That is the
planner's own count (:func:`~vine_mujoco.rl.planning3d.search3d` from the start),
in closed form from every node: :class:`Expert3D` labels any state the learner reaches.

With obstacles (the table of a search among them) the closed form is a heuristic off the
planner's plan, the plan itself exact: on the nodes of the planner's path to the goal's
node, the label is the plan's action while the rest of the plan passes a simulated
(contact) node; elsewhere the candidates are the goal's closed-form (not simulated)
nodes, the children the free steps (:func:`~vine_mujoco.rl.lattice3d.free_steps`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.task3d import Nav3DConfig
from vine_mujoco.envs.spaces3d import ACTIONS3D
from vine_mujoco.rl.lattice3d import HOLD3D, Lattice3D, fewest_moves, free_steps, move_of
from vine_mujoco.rl.planning3d import PlanTable3D, planner_config3d

N_ACTIONS3D = len(ACTIONS3D)
"""The discrete actions (26)."""
MOVES = np.array([move_of(a) for a in range(N_ACTIONS3D)], dtype=np.int64)
"""``(dm, di, dj)`` of each action."""


class Expert3D:
    """Optimal action sets toward a goal from the lattice states of a planner's table.

    Args:
        table: The planner's search (:func:`~vine_mujoco.rl.planning3d.cached_search3d`)
            of ``config``'s task.
        config: The task (its obstacles; rates, start and limits set the lattice).
        max_steps: The episode limit the table was searched to.
    """

    def __init__(self, table: PlanTable3D, config: Nav3DConfig, max_steps: int = 100) -> None:
        c = planner_config3d(config)
        self.table, self.config = table, c
        self.lat = lat = Lattice3D.of(c, max_steps)
        self.cells = np.stack(
            [
                np.rint((table.s - lat.s0) / lat.ds).astype(np.int64),
                np.rint((table.k[:, 0] - lat.k0[0]) / lat.dk).astype(np.int64) + lat.i0,
                np.rint((table.k[:, 1] - lat.k0[1]) / lat.dk).astype(np.int64) + lat.j0,
            ],
            axis=1,
        )
        self.disk = lat.in_disk()
        self.steps = None
        if c.obstacles:
            _, self.steps, _ = free_steps(lat, c)
        self._goal: NDArray | None = None
        self._cand = np.zeros((0, 3), dtype=np.int64)
        self._plan: dict[tuple[int, int, int], int] = {}

    def set_goal(self, goal: NDArray) -> bool:
        """Aim at ``goal`` (x, y, z, world, m); whether the table reaches it."""
        t = self.table
        g = np.asarray(goal, dtype=float)
        self._goal = g
        hits = t.goal_hits(g)
        node = int(hits.min()) if hits.size else -1
        self._plan = {}
        if self.config.obstacles:
            if node >= 0:
                path = t.path(node)
                contact = np.asarray(t.simulated[path])
                for n, (a, b) in enumerate(zip(path[:-1], path[1:], strict=True)):
                    if contact[n + 1 :].any():
                        self._plan[tuple(self.cells[a].tolist())] = int(t.action[b])
            hits = hits[~t.simulated[hits]]
        self._cand = self.cells[hits]
        return node >= 0

    def cost(self, cells: NDArray) -> NDArray[np.int64]:
        """Fewest closed-form steps from each of ``cells`` (n, 3) to the goal (-1: none)."""
        cells = np.atleast_2d(cells)
        if not len(self._cand):
            return np.full(len(cells), -1, dtype=np.int64)
        d = self._cand[None, :, :] - cells[:, None, :]
        n = fewest_moves(d[..., 0], d[..., 1], d[..., 2])
        best = np.where(n >= 0, n, np.iinfo(np.int64).max).min(axis=1)
        return np.where(best == np.iinfo(np.int64).max, -1, best)

    def cell_of(self, s: float, k: tuple[float, float]) -> tuple[int, int, int] | None:
        """The lattice node of length ``s`` (m) and target ``k`` (1/m), or None off it."""
        return self.lat.index(float(s), (float(k[0]), float(k[1])))

    def optimal(self, cell: tuple[int, int, int]) -> NDArray[np.bool_] | None:
        """The optimal actions (26,) from ``cell`` toward the goal, or None without any.

        Raises:
            RuntimeError: Before :meth:`set_goal`.
        """
        if self._goal is None:
            raise RuntimeError("Expert3D: call set_goal() first")
        planned = self._plan.get(tuple(int(v) for v in cell))
        if planned is not None:
            mask = np.zeros(N_ACTIONS3D, dtype=bool)
            mask[planned] = True
            return mask
        lat = self.lat
        child = np.asarray(cell, dtype=np.int64)[None, :] + MOVES
        child[:, 0] = np.minimum(child[:, 0], lat.n_s - 1)  # growth stops at s_max
        ok = (
            (child[:, 1] >= 0)
            & (child[:, 1] < lat.n_k1)
            & (child[:, 2] >= 0)
            & (child[:, 2] < lat.n_k2)
        )
        ok[ok] &= self.disk[child[ok, 1], child[ok, 2]]
        if self.steps is not None:
            for a in np.flatnonzero(ok):
                if a != HOLD3D and not self.steps[a][tuple(cell)]:
                    ok[a] = False
        cost = np.full(N_ACTIONS3D, -1, dtype=np.int64)
        cost[ok] = self.cost(child[ok])
        ok &= cost >= 0
        if not ok.any():
            return None
        best = cost[ok].min()
        return ok & (cost == best)

    def action(self, cell: tuple[int, int, int]) -> int | None:
        """The lowest-numbered optimal action from ``cell``, or None without any."""
        mask = self.optimal(cell)
        return None if mask is None else int(np.flatnonzero(mask)[0])


__all__ = ["MOVES", "N_ACTIONS3D", "Expert3D"]
