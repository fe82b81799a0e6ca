"""Measures the planner from any state: seconds and lattice nodes per query.

The cost DAgger pays to label one visited state (issue 33, item 4).

    .venv/bin/python benchmarks/state_planner.py [--scenes 2] [--queries 10] [--seed 7000]

Each scene is ``vine_mujoco.rl.distill.DISTILL_SCENES``'s scene ``seed + i`` (the test
distribution). Each query is one of the scene's uniform goals (``clear_goals``), a state
a learner could visit on its way there (``k`` steps from the reset, ``k`` uniform in
[5, 60], of the one-step greedy rule toward the goal with a uniform action at 20% of the
steps, stopped one step before a success) and the steps left (200 - k). Prints JSON: per
query class (``reachable``: the planner finds a plan; ``unreachable``: the closest
approach, which searches every node in reach) the queries, the median and mean seconds
and nodes. Public APIs only; one process.
"""

import argparse
import json
import time

import numpy as np

from vine_mujoco.config.task import NavConfig
from vine_mujoco.envs.make import make_env
from vine_mujoco.rl.distill import DISTILL_SCENES, draw_scene, warm_up
from vine_mujoco.rl.scene_eval import clear_goals
from vine_mujoco.rl.state_search import StatePlanner

MAX_STEPS = 200


def learner_state(env, rng: np.random.Generator, goal, k: int) -> tuple[tuple, int]:
    """A state ``k`` steps of a noisy greedy rule from the reset (module docstring); its step."""
    env.reset(seed=0, options={"goal": goal})
    for t in range(k):
        if rng.random() < 0.2:
            a = int(rng.integers(6))
        else:
            a = min(range(6), key=env.peek_distance)
        if env.peek_distance(a) < env.config.d_max:
            return env.save_state(), t
        env.step(a)
    return env.save_state(), k


def main() -> None:
    """Time the queries (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenes", type=int, default=2, help="scenes (>= 1)")
    p.add_argument("--queries", type=int, default=10, help="queries per scene (>= 1)")
    p.add_argument("--seed", type=int, default=7000, help="seed of scene 0 (>= 0)")
    args = p.parse_args()
    if args.scenes < 1 or args.queries < 1 or args.seed < 0:
        p.error("--scenes and --queries must be >= 1, --seed >= 0")
    warm_up()
    rows = []
    for i in range(args.scenes):
        index = args.seed + i
        scene = draw_scene(DISTILL_SCENES, index)
        task = NavConfig(obstacles=scene.obstacles)
        env, planner = make_env(task), StatePlanner(task)
        rng = np.random.default_rng(index)
        goals = clear_goals(scene.obstacles, args.queries, index)
        for g in goals:
            goal = (float(g[0]), float(g[1]))
            state, k = learner_state(env, rng, goal, int(rng.integers(5, 61)))
            start = time.perf_counter()
            plan = planner.plan(state, goal, MAX_STEPS - k)
            seconds = time.perf_counter() - start
            rows.append((plan.reachable, seconds, plan.nodes, len(scene.obstacles)))
        planner.close()
        env.close()
    out = {"scenes": args.scenes, "queries_per_scene": args.queries, "seed": args.seed}
    for name, want in (("reachable", True), ("unreachable", False)):
        mine = [r for r in rows if r[0] == want]
        out[name] = {
            "queries": len(mine),
            "seconds_median": float(np.median([r[1] for r in mine])) if mine else None,
            "seconds_mean": float(np.mean([r[1] for r in mine])) if mine else None,
            "nodes_median": float(np.median([r[2] for r in mine])) if mine else None,
            "nodes_mean": float(np.mean([r[2] for r in mine])) if mine else None,
        }
    out["seconds_per_node"] = sum(r[1] for r in rows) / sum(r[2] for r in rows)
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
