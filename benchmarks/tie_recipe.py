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
labels only), ``--loss first`` the set's first action in ``MOVES`` order (one label),
``--path-only`` drops the near nodes, ``--no-rollout`` dagger's rollout labels,
``--features steps`` adds the goal arc counted in steps (``CloneSpec.features``).
``dagger`` labels new scenes as ``label`` does and adds the sets at the states a model
drives to (:func:`~vine_mujoco.rl.tie_labels.rollout_set_labels`). ``switches`` scores
models on the path labels of held-out shards against the sets, at the planner's switches
and elsewhere. ``errors`` drives models on validation scenes and finds each episode's first action
outside the optimal set (its step, its kind: ``act->set``). Each prints JSON.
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
from vine_mujoco.rl.set_shards import scene_task

MAX_STEPS = 200
OBSERVATIONS = ("scene", "surfaces", "obstacles")
"""The clone observations ``--observation`` takes (``rl.cloning.CLONE_OBSERVATIONS``)."""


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
        task = scene_task(a.observation, seed)
        table, states, contact = search_states(task, MAX_STEPS)
        t_search = time.perf_counter() - ts
        succ, simulated = checked_successors(table, states, contact, task)
        t_check = time.perf_counter() - ts - t_search
        goals = clear_goals(task.obstacles, a.goals, seed)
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


def cmd_dagger(a: argparse.Namespace) -> dict:
    """New scenes: set labels on and near the paths, and at the states a model drives to.

    Each shard (:mod:`vine_mujoco.rl.set_shards`, as a clone chain's stage writes it) also
    keeps the scene's table and checked successors, so that a later round drives on it
    without a search (``--reuse``).
    """
    from vine_mujoco.rl.agents import load_agent
    from vine_mujoco.rl.set_shards import set_shard_path, write_set_shard

    model = load_agent(a.model)

    def policy(obs: np.ndarray) -> int:
        return int(model.predict(obs, deterministic=True)[0])

    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    done = []
    for i in range(a.n):
        seed = a.seed + i
        path = set_shard_path(out, seed)
        if path.exists():
            continue
        info = write_set_shard(
            path, a.observation, seed, a.goals, a.near, a.slack, MAX_STEPS, policy, a.reuse
        )
        done.append(info)
        print(json.dumps(info), flush=True)
    return {"scenes_labelled": len(done), "seconds": time.perf_counter() - t0, "out": a.out}


def cmd_train(a: argparse.Namespace) -> dict:
    """Fit a ``scene`` clone on the shards."""
    import torch

    from vine_mujoco.rl.cloning import CloneSpec, fit, new_model, save_model
    from vine_mujoco.rl.planning import MOVES
    from vine_mujoco.rl.set_shards import load_set_shards

    torch.set_num_threads(a.threads)
    d = load_set_shards(a.labels, a.scenes)
    keep = np.ones(len(d["action"]), dtype=bool)
    if a.path_only or a.loss == "planner":
        keep = d["action"] >= 0
    if a.no_rollout:
        keep &= d["source"] == 0
    obs, sets, act = d["obs"][keep], d["sets"][keep], d["action"][keep]
    weights = None
    if a.fatal_weight:
        weights = 1.0 + a.fatal_weight * np.isinf(fatal_regrets(a.labels, a.scenes))[keep]
    spec = CloneSpec(
        observation=a.observation,
        features=a.features,
        epochs=a.epochs,
        seed=a.seed,
        net_arch=tuple(a.net_arch),
    )
    t0 = time.perf_counter()
    model = new_model(spec)
    if a.loss == "set":
        label = np.where(act >= 0, act, np.argmax(sets, axis=1))
        hist = fit(model, obs, label, spec, weights=weights, sets=sets, progress=True)
    elif a.loss == "first":  # one label: the set's first action in MOVES order
        first = np.argmax(sets[:, list(MOVES)], axis=1)
        hist = fit(model, obs, np.array(MOVES)[first], spec, progress=True)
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


def fatal_regrets(folders: list[str], first: int | None) -> np.ndarray:
    """Per label of the shards (``load_set_shards`` order), ``rl.ties.second_regret``.

    A shard without its search (written before shards kept it) gives 1 at every label.
    """
    from vine_mujoco.rl.set_shards import read_shard_search
    from vine_mujoco.rl.ties import cost_to_go, second_regret

    out = []
    for p in [p for f in folders for p in sorted(Path(f).glob("scene-*.npz"))[:first]]:
        with np.load(p) as z:
            g, node, kept = z["goal"], z["node"], "table_s" in z.files
            seed = json.loads(str(z["info"]))["seed"]
        reg = np.ones(len(g))
        if kept:
            task = scene_task("scene", seed)
            table, succ = read_shard_search(p, task.d_max, 200)
            goals = clear_goals(task.obstacles, 60, seed)
            for gi in np.unique(g):
                rows = np.nonzero(g == gi)[0]
                reg[rows] = second_regret(succ, cost_to_go(table, succ, goals[gi]), node[rows])
        out.append(reg)
    return np.concatenate(out)


def cmd_switches(a: argparse.Namespace) -> dict:
    """Each model's accuracy on the path labels of shards ``--start ..`` (held out)."""
    from vine_mujoco.rl.agents import load_agent

    paths = sorted(Path(a.labels).glob("scene-*.npz"))[a.start :]
    d = [dict(np.load(p)) for p in paths]
    obs = np.concatenate([x["obs"] for x in d])
    sets = np.concatenate([x["sets"] for x in d])
    act, prev = (np.concatenate([x[k] for x in d]) for k in ("action", "prev"))
    on = act >= 0
    switch = on & (prev >= 0) & (act != prev)
    rest = on & ~switch
    out = {}
    for m in a.models:
        best = load_agent(m).predict(obs, deterministic=True)[0]
        in_set = sets[np.arange(len(best)), best]
        out[m] = {
            "set_accuracy_at_switches": float(in_set[switch].mean()),
            "planner_accuracy_at_switches": float((best == act)[switch].mean()),
            "repeats_previous_at_switches": float((best == prev)[switch].mean()),
            "set_accuracy_elsewhere": float(in_set[rest].mean()),
            "planner_accuracy_elsewhere": float((best == act)[rest].mean()),
            "set_accuracy_near": float(in_set[~on].mean()) if (~on).any() else None,
        }
    return {
        "shards": len(paths),
        "path_labels": int(on.sum()),
        "switches": int(switch.sum()),
        "share_multi_on_path": float((sets[on].sum(1) > 1).mean()),
        "switch_prev_optimal_share": float(sets[switch, prev[switch]].mean()),
        "models": out,
    }


def cmd_errors(a: argparse.Namespace) -> dict:
    """Where each model first leaves the optimal sets in closed loop (validation scenes).

    The episodes of clone_recipe.py ``validate`` (planner-reachable goals, cached
    searches, unchecked edges): at each step the vine's (s, kappa) key is looked up in the
    table; the first action outside the node's optimal set is the episode's first error.
    """
    from vine_mujoco.envs.make import make_env
    from vine_mujoco.rl.agents import agent_env_options, load_agent
    from vine_mujoco.rl.planning import cached_search, lattice_key
    from vine_mujoco.rl.ties import cost_to_go, optimal_sets, successor_nodes

    out = {}
    for m in a.models:
        model = load_agent(m)
        opts = {k: v for k, v in agent_env_options(m).items() if k != "action_space"}
        n = dict(goals=0, reached=0, errors=0, error_set_single=0, error_repeats=0)
        n.update(error_prev_optimal=0, reached_after_error=0)
        kinds: dict[str, int] = {}
        steps, costs = [], []
        for i in range(a.n):
            scene = draw_scene(DISTILL_SCENES, a.seed + i)
            task = NavConfig(obstacles=scene.obstacles)
            table = cached_search(task, MAX_STEPS)
            succ = successor_nodes(table, task)
            keys = zip(table.s.tolist(), table.kappa.tolist(), strict=True)
            index = {lattice_key(s, k): j for j, (s, k) in enumerate(keys)}
            goals = clear_goals(scene.obstacles, a.goals, a.seed + i)
            env = make_env(NavConfig(obstacles=scene.obstacles, **opts))
            for g, h in zip(goals, table.goal_nodes(goals, MAX_STEPS), strict=True):
                if h < 0:
                    continue
                cost = cost_to_go(table, succ, g)
                sets = optimal_sets(succ, cost)
                obs, _ = env.reset(seed=0, options={"goal": (float(g[0]), float(g[1]))})
                n["goals"] += 1
                prev, erred = -1, False
                for t in range(MAX_STEPS):
                    node = index.get(lattice_key(env.length, env.target_curvature), -1)
                    act = int(model.predict(obs, deterministic=True)[0])
                    if not erred and node >= 0 and cost[node] > 0 and not sets[node, act]:
                        erred = True
                        n["errors"] += 1
                        steps.append(t)
                        costs.append(int(cost[node]))
                        n["error_set_single"] += int(sets[node].sum() == 1)
                        n["error_repeats"] += int(act == prev)
                        n["error_prev_optimal"] += int(prev >= 0 and sets[node, prev])
                        k = f"{act}->{''.join(map(str, np.flatnonzero(sets[node])))}"
                        kinds[k] = kinds.get(k, 0) + 1
                    obs, _, term, trunc, info = env.step(act)
                    prev = act
                    if term or trunc:
                        break
                n["reached"] += int(info["is_success"])
                n["reached_after_error"] += int(info["is_success"] and erred)
            env.close()
        top = sorted(kinds.items(), key=lambda kv: -kv[1])[:10]
        out[m] = {
            **n,
            "first_error_step_median": float(np.median(steps)) if steps else None,
            "cost_at_first_error_median": float(np.median(costs)) if costs else None,
            "error_kinds": dict(top),
        }
    return {"scenes": a.n, "seed": a.seed, "models": out}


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
    lab.add_argument("--observation", choices=OBSERVATIONS, default="scene")
    lab.add_argument("--out", required=True)
    t = sub.add_parser("train")
    t.add_argument("--labels", nargs="+", required=True)
    t.add_argument("--no-rollout", action="store_true", help="leave out dagger's rollouts")
    t.add_argument("--scenes", type=int, default=None, help="the first N shards")
    t.add_argument("--loss", choices=("set", "planner", "first"), default="set")
    t.add_argument("--path-only", action="store_true")
    t.add_argument("--features", choices=("arc", "steps", "lattice"), default="arc")
    t.add_argument("--epochs", type=int, default=3)
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--threads", type=int, default=1)
    t.add_argument("--net-arch", type=int, nargs="+", default=[256, 256], help="hidden layers")
    t.add_argument(
        "--fatal-weight",
        type=float,
        default=0.0,
        help="add K to the weight of labels where every non-optimal action loses the goal",
    )
    t.add_argument("--observation", choices=OBSERVATIONS, default="scene")
    t.add_argument("--out", required=True)
    g = sub.add_parser("dagger")
    g.add_argument("--model", required=True)
    g.add_argument("--seed", type=int, required=True)
    g.add_argument("--n", type=int, required=True)
    g.add_argument("--goals", type=int, default=60)
    g.add_argument("--near", type=int, default=40)
    g.add_argument("--slack", type=int, default=4)
    g.add_argument("--reuse", default=None, help="a dagger folder whose tables to drive on")
    g.add_argument("--observation", choices=OBSERVATIONS, default="scene")
    g.add_argument("--out", required=True)
    w = sub.add_parser("switches")
    w.add_argument("--labels", required=True)
    w.add_argument("--start", type=int, required=True, help="from shard START (held out)")
    w.add_argument("--models", nargs="+", required=True)
    e = sub.add_parser("errors")
    e.add_argument("--models", nargs="+", required=True)
    e.add_argument("--seed", type=int, required=True)
    e.add_argument("--n", type=int, default=10)
    e.add_argument("--goals", type=int, default=20)
    a = p.parse_args()
    commands = {"ties": cmd_ties, "label": cmd_label, "train": cmd_train}
    commands.update(switches=cmd_switches, errors=cmd_errors, dagger=cmd_dagger)
    res = commands[a.cmd](a)
    print(json.dumps({"command": a.cmd, **res}, indent=1))


if __name__ == "__main__":
    main()
