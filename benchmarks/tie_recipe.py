"""Tie-aware behaviour cloning of the planner, measured (issue 33).

    .venv/bin/python benchmarks/tie_recipe.py ties --seed 200000 --n 40 --goals 20
    .venv/bin/python benchmarks/tie_recipe.py label --seed 100000 --n 60 --goals 60 \
        --near 40 --slack 4 --out runs/tie-train
    .venv/bin/python benchmarks/tie_recipe.py train --labels runs/tie-train --loss set \
        --epochs 3 --seed 0 --out runs/tie-set-0.zip
    .venv/bin/python benchmarks/clone_recipe.py validate --models runs/tie-set-0.zip \
        --scenes runs/scenes-200000.yaml --seed 200000 --goals 20 --n 24 --stall 3

``ties`` measures, on the cached searches of ``DISTILL_SCENES``' scenes ``seed ..`` and
their ``clear_goals(.., seed + i)`` goals (the validation protocol of clone_recipe.py),
how often the states on the planner's paths have more than one optimal action
(:mod:`vine_mujoco.rl.ties`, the unchecked edges) and, at the planner's switches, whether
the previous action was optimal too. ``label`` writes one shard per scene of set labels
(:func:`vine_mujoco.rl.tie_labels.scene_set_labels`, the ``scene`` observation, the edges
that touch contact simulated) with the replay check of
:func:`~vine_mujoco.rl.tie_labels.check_set_paths`; an existing shard is kept (resume).
``train`` fits a :class:`~vine_mujoco.rl.cloning.CloneSpec` (``scene``) on the shards:
``--loss set`` the set likelihood, ``--loss planner`` the planner's own action (path
labels only), ``--path-only`` drops the near nodes. Each prints JSON.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from vine_mujoco.config.task import NavConfig
from vine_mujoco.envs.goals import clear_goals
from vine_mujoco.rl.distill import DISTILL_SCENES, draw_scene

MAX_STEPS = 200


def cmd_ties(a: argparse.Namespace) -> dict:
    """Tie statistics on the planner's paths (module docstring)."""
    from vine_mujoco.rl.planning import cached_search
    from vine_mujoco.rl.ties import cost_to_go, optimal_sets, successor_nodes

    t0 = time.perf_counter()
    sizes = [0] * 7
    n = dict(goals=0, root_equal=0, states=0, planner_in_set=0, switches=0, switch_prev=0)
    n.update(repeats=0, repeats_multi=0)
    for i in range(a.n):
        scene = draw_scene(DISTILL_SCENES, a.seed + i)
        task = NavConfig(obstacles=scene.obstacles)
        table = cached_search(task, MAX_STEPS)
        succ = successor_nodes(table, task)
        goals = clear_goals(scene.obstacles, a.goals, a.seed + i)
        for g, h in zip(goals, table.goal_nodes(goals, MAX_STEPS), strict=True):
            if h < 0:
                continue
            sets = optimal_sets(succ, cost := cost_to_go(table, succ, g))
            n["goals"] += 1
            n["root_equal"] += int(cost[0] == table.depth[h])
            path, acts = table.path(int(h)), table.actions_to(int(h))
            for t, act in enumerate(acts):
                s = sets[path[t]]
                n["states"] += 1
                n["planner_in_set"] += int(s[act])
                sizes[int(s.sum())] += 1
                if t and acts[t - 1] != act:
                    n["switches"] += 1
                    n["switch_prev"] += int(s[acts[t - 1]])
                elif t:
                    n["repeats"] += 1
                    n["repeats_multi"] += int(s.sum() > 1)
    return {
        **n,
        "set_sizes": sizes,
        "share_multi": sum(sizes[2:]) / n["states"],
        "switch_share": n["switches"] / n["states"],
        "switch_prev_optimal_share": n["switch_prev"] / max(1, n["switches"]),
        "seconds": time.perf_counter() - t0,
    }


def cmd_label(a: argparse.Namespace) -> dict:
    """One shard of set labels per scene (module docstring)."""
    from vine_mujoco.rl.tie_labels import (
        check_set_paths,
        checked_successors,
        scene_set_labels,
        search_states,
    )
    from vine_mujoco.rl.ties import successor_nodes

    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    done = []
    for i in range(a.n):
        seed = a.seed + i
        path = out / f"scene-{seed:07d}.npz"
        if path.exists():
            continue
        ts = time.perf_counter()
        scene = draw_scene(DISTILL_SCENES, seed)
        task = NavConfig(obstacles=scene.obstacles, observation="scene")
        table, states, contact = search_states(task, MAX_STEPS)
        t_search = time.perf_counter() - ts
        succ, simulated = checked_successors(table, states, contact, task)
        t_check = time.perf_counter() - ts - t_search
        goals = clear_goals(scene.obstacles, a.goals, seed)
        sets = scene_set_labels(table, states, succ, task, goals, a.near, a.slack, seed)
        check = check_set_paths(table, states, succ, task, goals, starts=a.starts, seed=seed)
        info = {
            "seed": seed,
            "nodes": table.n_nodes,
            "contact_share": float(contact.mean()),
            "edges_simulated": simulated,
            "edges_dropped": int((successor_nodes(table, task) >= 0).sum() - (succ >= 0).sum()),
            "labels": len(sets.action),
            "path_labels": int((sets.action >= 0).sum()),
            "paths": check.paths,
            "held": check.held,
            "early": check.early,
            "failed": check.failed,
            "search_seconds": t_search,
            "check_seconds": t_check,
            "seconds": time.perf_counter() - ts,
        }
        tmp = path.with_suffix(".tmp.npz")
        np.savez(
            tmp,
            obs=sets.obs,
            sets=sets.sets,
            action=sets.action,
            prev=sets.prev,
            cost=sets.cost,
            goal=sets.goal,
            node=sets.node,
            info=np.array(json.dumps(info)),
        )
        tmp.replace(path)
        done.append(info)
        print(json.dumps(info), flush=True)
    return {"scenes_labelled": len(done), "seconds": time.perf_counter() - t0, "out": a.out}


def load_shards(folder: str, first: int | None = None) -> dict[str, np.ndarray]:
    """The shards of ``folder`` (the first ``first``, name order) as one set of arrays."""
    paths = sorted(Path(folder).glob("scene-*.npz"))[:first]
    if not paths:
        raise SystemExit(f"labels: {folder!r} holds no shard")
    parts = [dict(np.load(p)) for p in paths]
    keys = ("obs", "sets", "action", "prev", "cost")
    out = {k: np.concatenate([p[k] for p in parts]) for k in keys}
    out["scene"] = np.concatenate([np.full(len(p["action"]), i) for i, p in enumerate(parts)])
    out["info"] = [json.loads(str(p["info"])) for p in parts]
    return out


def cmd_train(a: argparse.Namespace) -> dict:
    """Fit a ``scene`` clone on the shards."""
    import torch

    from vine_mujoco.rl.cloning import CloneSpec, fit, new_model, save_model

    torch.set_num_threads(a.threads)
    d = load_shards(a.labels, a.scenes)
    keep = np.ones(len(d["action"]), dtype=bool)
    if a.path_only or a.loss == "planner":
        keep = d["action"] >= 0
    obs, sets, act = d["obs"][keep], d["sets"][keep], d["action"][keep]
    spec = CloneSpec(observation="scene", epochs=a.epochs, seed=a.seed)
    t0 = time.perf_counter()
    model = new_model(spec)
    if a.loss == "set":
        label = np.where(act >= 0, act, np.argmax(sets, axis=1))
        hist = fit(model, obs, label, spec, sets=sets, progress=True)
    else:
        hist = fit(model, obs, act, spec, progress=True)
    save_model(model, a.out)
    return {
        "spec": repr(spec),
        "loss": a.loss,
        "labels": int(keep.sum()),
        "scenes": len(d["info"]),
        "seconds": time.perf_counter() - t0,
        "history": hist,
        "out": a.out,
    }


def main() -> None:
    """Parse the subcommand, run it, print its JSON."""
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("ties")
    s.add_argument("--seed", type=int, required=True)
    s.add_argument("--n", type=int, default=40)
    s.add_argument("--goals", type=int, default=20)
    lab = sub.add_parser("label")
    lab.add_argument("--seed", type=int, required=True)
    lab.add_argument("--n", type=int, required=True)
    lab.add_argument("--goals", type=int, default=60)
    lab.add_argument("--near", type=int, default=40)
    lab.add_argument("--slack", type=int, default=4)
    lab.add_argument("--starts", type=int, default=2, help="replayed set paths per goal")
    lab.add_argument("--out", required=True)
    t = sub.add_parser("train")
    t.add_argument("--labels", required=True)
    t.add_argument("--scenes", type=int, default=None, help="the first N shards")
    t.add_argument("--loss", choices=("set", "planner"), default="set")
    t.add_argument("--path-only", action="store_true")
    t.add_argument("--epochs", type=int, default=3)
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--threads", type=int, default=1)
    t.add_argument("--out", required=True)
    a = p.parse_args()
    res = {"ties": cmd_ties, "label": cmd_label, "train": cmd_train}[a.cmd](a)
    print(json.dumps({"command": a.cmd, **res}, indent=1))


if __name__ == "__main__":
    main()
