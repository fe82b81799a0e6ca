"""Measures the 3D lattice planner: what a search costs, and how strong it is.

    .venv/bin/python benchmarks/planner3d.py search [--max-steps 100] [--obstacle]
        [--save-cache]
    .venv/bin/python benchmarks/planner3d.py target [--goals 2000] [--seed 0]
    .venv/bin/python benchmarks/planner3d.py replay [--goals 20] [--seed 0]
    .venv/bin/python benchmarks/planner3d.py planar [--goals 2000] [--seed 0]

``search``: one search (``vine_mujoco.rl.planning3d.search3d``) of VineNav3D's default
task, without obstacles or with ``--obstacle`` (the ``3d-obstacle`` scenario's sphere of
radius 0.5 m about (1, 2, 0)); prints its nodes, simulated nodes and seconds as JSON
(``--save-cache``: the table is also written where ``cached_search3d`` reads it).

``target``: the issue's target for the free planner. Goals are uniform in x in [0, 4],
y and z in [-4, 4] m (the ``3d-varying-goal`` scenario, ``--seed``); a goal is
*arc-reachable* when a constant-curvature arc of length in [1, 5] m and curvature at
most 2 1/m puts its tip within 0.1 m of it (exact up to the optimiser: an arc bending
toward the goal's side is best, so the test is planar in (x, sqrt(y^2 + z^2)); a grid
of arcs, then bounded L-BFGS-B from the nearest). Prints the share of arc-reachable goals
the free planner (100 steps) reaches, from the table.

``replay``: goals 0.03 m outside the tips of ``--goals`` random simulated (contact) nodes
of the ``3d-obstacle`` search (away from the sphere's centre), evaluated with the planner
(``evaluate3d``): how many of its plans reach their goal in the env, in the steps the
table gives.

``planar``: goals uniform in x in [0, 4], y in [-4, 4] m at z = 0, the planar planner
(``rl.planning.cached_search``, the default ``NavConfig``) and the free 3D planner, both
to 100 steps: how many goals each reaches and how many the 3D planner reaches in more
steps than the planar one. Public APIs only; one process.
"""

import argparse
import json
import time

import numpy as np
from scipy.optimize import minimize
from scipy.spatial import cKDTree

from vine_mujoco.config.task3d import SCENARIOS3D, Nav3DConfig
from vine_mujoco.reference.kinematics import planar_tip
from vine_mujoco.rl.evaluate3d import evaluate3d, sample_goals3d
from vine_mujoco.rl.planning3d import cache_path3d, cached_search3d, search3d

ARC_S = (1.0, 5.0)
ARC_KAPPA = 2.0
RADIUS = 0.1


def arc_distance(goals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least distance (m) of each goal (n, 3) to a tip of the arcs of the module docstring.

    Returns ``(distance, arc)``: the distances (n,) and the nearest arc's ``(s, kappa)``
    (n, 2).
    """
    ss, kk = np.meshgrid(np.linspace(*ARC_S, 401), np.linspace(0.0, ARC_KAPPA, 401))
    grid = np.stack([ss.ravel(), kk.ravel()], 1)
    tips = planar_tip(grid[:, 0], grid[:, 1])
    tree = cKDTree(tips)
    planar = np.stack([goals[:, 0], np.hypot(goals[:, 1], goals[:, 2])], 1)
    d, idx = tree.query(planar, k=4)
    best = d[:, 0].copy()
    arc = grid[idx[:, 0]].copy()
    for n in np.nonzero(best < RADIUS + 0.1)[0]:
        g = planar[n]
        for x0 in grid[idx[n]]:
            res = minimize(
                lambda p, g=g: float(np.sum((planar_tip(p[0], p[1]) - g) ** 2)),
                x0,
                method="L-BFGS-B",
                bounds=[ARC_S, (0.0, ARC_KAPPA)],
            )
            if np.sqrt(res.fun) < best[n]:
                best[n], arc[n] = float(np.sqrt(res.fun)), res.x
    return best, arc


def run_search(max_steps: int, obstacle: bool, save: bool) -> dict:
    """One search's nodes and seconds (module docstring)."""
    sc = SCENARIOS3D["3d-obstacle" if obstacle else "3d-varying-goal"]
    config = Nav3DConfig(obstacles=sc.obstacles)
    t0 = time.perf_counter()
    table = search3d(config, max_steps)
    seconds = time.perf_counter() - t0
    if save:
        table.save(cache_path3d(config, max_steps))
    return {
        "scenario": "3d-obstacle" if obstacle else "3d-varying-goal",
        "max_steps": max_steps,
        "nodes": table.n_nodes,
        "simulated_nodes": int(table.simulated.sum()),
        "free_nodes": int((~table.simulated).sum()),
        "seconds": round(seconds, 1),
    }


def run_target(n_goals: int, seed: int) -> dict:
    """The share of arc-reachable goals the free planner reaches (module docstring)."""
    sc = SCENARIOS3D["3d-varying-goal"]
    config = Nav3DConfig(
        goal_x_range=sc.goal_x_range, goal_y_range=sc.goal_y_range, goal_z_range=sc.goal_z_range
    )
    goals = sample_goals3d(config, n_goals, seed)
    dist, best = arc_distance(goals)
    arc = dist < RADIUS
    table = cached_search3d(Nav3DConfig(), 100)
    reached = table.goal_nodes(goals) >= 0
    missed = arc & ~reached
    gap = table.nearest_distance(goals[missed]) if missed.any() else np.zeros(0)

    def span(v: np.ndarray) -> list[float] | None:
        return [round(float(v.min()), 3), round(float(v.max()), 3)] if v.size else None

    return {
        "goals": n_goals,
        "seed": seed,
        "arc_reachable": int(arc.sum()),
        "planner_reaches": int(reached.sum()),
        "planner_reaches_arc_reachable": int((reached & arc).sum()),
        "share_of_arc_reachable": float((reached & arc).sum() / max(1, arc.sum())),
        "target": 0.95,
        "missed": {
            "arc_length_m": span(best[missed, 0]),
            "arc_curvature_1_per_m": span(best[missed, 1]),
            "nearest_lattice_tip_m": span(gap),
        },
    }


def run_replay(n_goals: int, seed: int) -> dict:
    """Planner episodes to goals beside contact nodes (module docstring)."""
    sc = SCENARIOS3D["3d-obstacle"]
    table = cached_search3d(Nav3DConfig(obstacles=sc.obstacles), 100)
    rng = np.random.default_rng(seed)
    pick = rng.choice(np.nonzero(table.simulated)[0], n_goals, replace=False)
    centre = np.array([[ob.x, ob.y, ob.z] for ob in sc.obstacles])[0]
    tips = table.tip[pick]
    goals = tips + 0.03 * (tips - centre) / np.linalg.norm(tips - centre, axis=1)[:, None]
    doc = evaluate3d("planner", "3d-obstacle", goals=goals, progress=False)
    eps = doc["planner_episodes"]
    nodes = table.goal_nodes(goals)
    through = [bool(n >= 0 and table.simulated[table.path(int(n))].any()) for n in nodes]
    return {
        "goals": n_goals,
        "seed": seed,
        "labelled_reachable": sum(e["planner_steps"] is not None for e in eps),
        "reached": sum(e["success"] for e in eps),
        "reached_in_the_labelled_steps": sum(
            e["success"] and e["steps"] == e["planner_steps"] for e in eps
        ),
        "plans_through_contact_nodes": int(sum(through)),
        "node_depth_range": [int(table.depth[pick].min()), int(table.depth[pick].max())],
    }


def run_planar(n_goals: int, seed: int) -> dict:
    """The 3D planner against the planar planner on goals in the plane (module docstring)."""
    from vine_mujoco.config.task import NavConfig
    from vine_mujoco.rl.planning import cached_search

    rng = np.random.default_rng(seed)
    goals = np.column_stack([rng.uniform(0, 4, n_goals), rng.uniform(-4, 4, n_goals)])
    planar = cached_search(NavConfig(), 100)
    spatial = cached_search3d(Nav3DConfig(), 100)
    n2 = planar.goal_nodes(goals, 100)
    n3 = spatial.goal_nodes(np.column_stack([goals, np.zeros(n_goals)]), 100)
    both = (n2 >= 0) & (n3 >= 0)
    d2, d3 = planar.depth[np.maximum(n2, 0)], spatial.depth[np.maximum(n3, 0)]
    cases = []
    for b in np.nonzero(both & (d3 > d2))[0]:
        i = n2[b]  # the planar node, and the same (s, kappa) node of the 3D table
        same = np.nonzero(
            (np.abs(spatial.s - planar.s[i]) < 1e-9)
            & (np.abs(spatial.k[:, 0] - planar.kappa[i]) < 1e-9)
            & (np.abs(spatial.k[:, 1]) < 1e-9)
        )[0][0]
        cases.append(
            {
                "goal": goals[b].round(4).tolist(),
                "node_s_kappa": [round(float(planar.s[i]), 3), round(float(planar.kappa[i]), 3)],
                "planar_tip_distance_m": float(np.linalg.norm(planar.tip[i] - goals[b])),
                "closed_form_tip_distance_m": float(
                    np.linalg.norm(spatial.tip[same][:2] - goals[b])
                ),
                "tips_apart_m": float(np.linalg.norm(spatial.tip[same][:2] - planar.tip[i])),
            }
        )
    return {
        "goals": n_goals,
        "seed": seed,
        "planar_reaches": int((n2 >= 0).sum()),
        "spatial_reaches": int((n3 >= 0).sum()),
        "planar_only": int(((n2 >= 0) & (n3 < 0)).sum()),
        "spatial_more_steps": int((both & (d3 > d2)).sum()),
        "spatial_fewer_steps": int((both & (d3 < d2)).sum()),
        "more_steps_cases": cases,
    }


def main() -> None:
    """Parse the command line, run, print JSON."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="what", required=True)
    s = sub.add_parser("search")
    s.add_argument("--max-steps", type=int, default=100)
    s.add_argument("--obstacle", action="store_true")
    s.add_argument("--save-cache", action="store_true")
    t = sub.add_parser("target")
    t.add_argument("--goals", type=int, default=2000)
    t.add_argument("--seed", type=int, default=0)
    r = sub.add_parser("replay")
    r.add_argument("--goals", type=int, default=20)
    r.add_argument("--seed", type=int, default=0)
    p = sub.add_parser("planar")
    p.add_argument("--goals", type=int, default=2000)
    p.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    if args.what == "planar":
        out = run_planar(args.goals, args.seed)
    elif args.what == "search":
        out = run_search(args.max_steps, args.obstacle, args.save_cache)
    elif args.what == "target":
        out = run_target(args.goals, args.seed)
    else:
        out = run_replay(args.goals, args.seed)
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
