"""Behaviour cloning of the planner, measured (issue 33, items 1, 3 and 5).

    .venv/bin/python benchmarks/clone_recipe.py scenes --seed 200000 --n 40 --out runs/val.yaml
    .venv/bin/python benchmarks/clone_recipe.py observe --labels runs/bc-train --out runs/obs.npz
    .venv/bin/python benchmarks/clone_recipe.py train --obs runs/obs.npz --observation scene \
        --seed 0 --out runs/bc-scene-0.zip
    .venv/bin/python benchmarks/clone_recipe.py dagger --model runs/bc-scene-0.zip \
        --labels runs/bc-train --scenes 20 --goals 10 --out runs/dagger-0
    .venv/bin/python benchmarks/clone_recipe.py validate --models runs/bc-scene-0.zip \
        --scenes runs/val.yaml --seed 200000 --goals 20

``scenes`` writes a scene list (YAML, inline obstacles) of
``vine_mujoco.rl.distill.DISTILL_SCENES``' scenes ``seed .. seed + n - 1`` (the test
distribution, drawn as ``vine-mujoco distill`` draws them), for
``vine-mujoco evaluate --scenes LIST --seed SEED``, whose goals of scene ``i`` are then
``clear_goals(obstacles, K, seed + i)``, as distill's. ``observe`` computes the
observations of every label of a distill folder for the three clone observations
(``scene``, ``surfaces``, ``obstacles``) and stores them with the planner's actions.
``train`` fits one :class:`~vine_mujoco.rl.cloning.CloneSpec` and saves an SB3 DQN zip.
``validate`` runs clones on the planner-reachable goals of a scene list (the planner's
cached searches; the goals of ``evaluate --scenes LIST --seed SEED``) and reports each
one's ``success_rate_reachable`` and ``step_ratio_to_planner`` (``--stall N``: an episode
whose observation repeats N steps in a row ends there as a failure).
``switches`` gives each model's accuracy at the switch labels (an action that differs
from the one that led to the state) and elsewhere.
``dagger`` drives a clone on the distill folder's own (training) scenes toward their
goals, labels the states of its failed episodes with the any-state planner (the scene's
distill goals the planner reaches from the reset; each state's budget the steps left; an
episode's labels end at its first state whose goal is out of reach) and writes the
aggregated set's new observations. Each prints JSON (settings, seconds, sizes, per-epoch
loss and accuracy).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import yaml

from vine_mujoco.config.task import NavConfig
from vine_mujoco.envs.goals import clear_goals
from vine_mujoco.envs.make import make_env
from vine_mujoco.rl.agents import agent_env_options, load_agent
from vine_mujoco.rl.cloning import CLONE_OBSERVATIONS, CloneSpec, fit, new_model, observe_labels
from vine_mujoco.rl.dagger import aggregate, label_episode
from vine_mujoco.rl.distill import DISTILL_SCENES, draw_scene
from vine_mujoco.rl.labels import LabelSet, load_labels
from vine_mujoco.rl.state_search import StatePlanner

MAX_STEPS = 200


def cmd_scenes(a: argparse.Namespace) -> dict:
    """Write the scene list of seeds ``a.seed ..``."""
    scenes = [draw_scene(DISTILL_SCENES, a.seed + i).to_mapping() for i in range(a.n)]
    Path(a.out).write_text(yaml.safe_dump({"scenes": scenes}), encoding="utf-8")
    return {"out": a.out, "seed": a.seed, "scenes": a.n}


def observe_set(labels: LabelSet) -> dict[str, np.ndarray]:
    """Every label's observations (each clone observation) and its planner fields."""
    tasks = [CloneSpec(o).task for o in CLONE_OBSERVATIONS]
    obs = observe_labels(labels, tasks)
    out = {f"obs_{o}": x for o, x in zip(CLONE_OBSERVATIONS, obs, strict=True)}
    prev = labels.state_action[labels.label_state]  # the action that led to the state
    out.update(
        switch=(labels.action != prev) & (prev >= 0),
        action=labels.action,
        reachable=labels.reachable,
        scene=labels.scene,
        steps_left=labels.steps_left,
    )
    return out


def cmd_observe(a: argparse.Namespace) -> dict:
    """Observe a distill folder's labels."""
    t0 = time.perf_counter()
    labels = load_labels(a.labels)
    out = observe_set(labels)
    np.savez(a.out, **out)
    return {
        "labels": int(labels.n_labels),
        "states": int(labels.n_states),
        "scenes": len(np.unique(labels.scene)),
        "seconds": time.perf_counter() - t0,
        "out": a.out,
    }


def switch_labels(data, path: str) -> np.ndarray:
    """Where a label's action differs from the action that led to its state.

    Stored in the observations file, or computed from the distill folder that the text
    file ``PATH.labels`` names.
    """
    if "switch" in data:
        return data["switch"]
    labels = load_labels(Path(path + ".labels").read_text(encoding="utf-8").strip())
    prev = labels.state_action[labels.label_state]
    return (labels.action != prev) & (prev >= 0)


def cmd_train(a: argparse.Namespace) -> dict:
    """Fit one clone on stored observations (each file weighted by ``--weights``)."""
    data = [np.load(p) for p in a.obs]
    obs = np.concatenate([d[f"obs_{a.observation}"] for d in data])
    act = np.concatenate([d["action"] for d in data]).astype(np.int64)
    weights = np.concatenate(
        [
            np.full(len(d["action"]), w)
            for d, w in zip(data, a.weights or [1.0] * len(data), strict=True)
        ]
    )
    if a.switch_weight != 1.0:
        switch = np.concatenate([switch_labels(d, p) for d, p in zip(data, a.obs, strict=True)])
        weights = weights * np.where(switch, a.switch_weight, 1.0)
    spec = CloneSpec(
        observation=a.observation,
        epochs=a.epochs,
        seed=a.seed,
        mirror=not a.no_mirror,
        learning_rate=a.lr,
        net_arch=tuple(a.net_arch),
    )
    t0 = time.perf_counter()
    import torch

    torch.set_num_threads(a.threads)
    torch.manual_seed(a.seed)
    np.random.seed(a.seed)
    model = new_model(spec)
    hist = fit(model, obs, act, spec, weights=weights, progress=True)
    model.save(a.out)
    return {
        "spec": repr(spec),
        "switch_weight": a.switch_weight,
        "labels": len(act),
        "seconds": time.perf_counter() - t0,
        "history": hist,
        "out": a.out,
    }


def cmd_dagger(a: argparse.Namespace) -> dict:
    """One DAgger round's new labels (module docstring)."""
    t0 = time.perf_counter()
    labels = load_labels(a.labels)
    model = load_agent(a.model)
    opts = agent_env_options(a.model)
    opts.pop("action_space")
    scenes = sorted(np.unique(labels.scene).tolist())[: a.scenes]
    rng = np.random.default_rng(a.seed)
    at_reset = labels.step == 0
    new_sets, episodes, failed, queries = [], 0, 0, 0
    for sc in scenes:
        obstacles = labels.obstacles(int(sc))
        mine = np.flatnonzero((labels.scene == sc) & at_reset & labels.reachable)
        goals = labels.goal[rng.choice(mine, size=min(a.goals, mine.size), replace=False)]
        env = make_env(NavConfig(obstacles=obstacles, **opts))
        planner = StatePlanner(NavConfig(obstacles=obstacles))
        for g in goals:
            goal = (float(g[0]), float(g[1]))
            obs, _ = env.reset(seed=0, options={"goal": goal})
            states, actions, ok = [env.save_state()], [], False
            for _ in range(MAX_STEPS):
                act = int(model.predict(obs, deterministic=True)[0])
                obs, _, term, trunc, info = env.step(act)
                states.append(env.save_state())
                actions.append(act)
                if term or trunc:
                    ok = bool(info["is_success"])
                    break
            episodes += 1
            if ok:
                continue
            failed += 1
            got = label_episode(
                planner, int(sc), states, actions, goal, MAX_STEPS, stop_unreachable=True
            )
            queries += got.n_labels
            new_sets.append(got)
        env.close()
        planner.close()
    t_drive = time.perf_counter() - t0
    sub = new_sets[0]
    for s in new_sets[1:]:
        sub, _ = aggregate(sub, s)
    merged, added = aggregate(labels, sub)
    new = np.arange(labels.n_labels, merged.n_labels)
    only = LabelSet(
        scenes=merged.scenes,
        states=merged.states,
        state_scene=merged.state_scene,
        state_parent=merged.state_parent,
        state_action=merged.state_action,
        state_step=merged.state_step,
        label_state=merged.label_state[new],
        goal=merged.goal[new],
        action=merged.action[new],
        steps_left=merged.steps_left[new],
        reachable=merged.reachable[new],
    )
    out = observe_set(only)
    Path(a.out).mkdir(parents=True, exist_ok=True)
    np.savez(Path(a.out) / "obs.npz", **out)
    return {
        "episodes": episodes,
        "failed": failed,
        "queries": queries,
        "labels_added": int(added),
        "reachable_labels_added": int(only.reachable.sum()),
        "seconds_drive_and_label": t_drive,
        "seconds": time.perf_counter() - t0,
        "out": a.out,
    }


def cmd_validate(a: argparse.Namespace) -> dict:
    """Each model on the planner-reachable goals of a scene list (as ``evaluate --scenes``)."""
    from vine_mujoco.rl.planning import cached_search
    from vine_mujoco.rl.scene_eval import read_scene_list

    t0 = time.perf_counter()
    first = a.start
    scenes = read_scene_list(a.scenes)[first : None if a.n is None else first + a.n]
    models = {m: (load_agent(m), agent_env_options(m)) for m in a.models}
    hits = {m: 0 for m in a.models}
    stalls = {m: 0 for m in a.models}
    ratios: dict[str, list[float]] = {m: [] for m in a.models}
    reach, goals_total = 0, 0
    for i, (_, obstacles) in enumerate(scenes):
        goals = clear_goals(obstacles, a.goals, a.seed + first + i)
        table = cached_search(NavConfig(obstacles=obstacles), MAX_STEPS)
        goals_total += len(goals)
        steps = [table.fewest_steps((float(g[0]), float(g[1])), MAX_STEPS) for g in goals]
        for m, (model, opts) in models.items():
            opts = {k: v for k, v in opts.items() if k != "action_space"}
            env = make_env(NavConfig(obstacles=obstacles, **opts))
            for g, n in zip(goals, steps, strict=True):
                if n is None:
                    continue
                obs, _ = env.reset(seed=0, options={"goal": (float(g[0]), float(g[1]))})
                taken, same = 0, 0
                for taken in range(1, MAX_STEPS + 1):  # noqa: B007 - the steps taken
                    act = int(model.predict(obs, deterministic=True)[0])
                    last = obs
                    obs, _, term, trunc, info = env.step(act)
                    same = same + 1 if np.array_equal(obs, last) else 0
                    if term or trunc or (a.stall and same >= a.stall):
                        stalls[m] += int(not term and not trunc)
                        break
                if info["is_success"]:
                    hits[m] += 1
                    ratios[m].append(taken / n if n > 0 else 1.0)
            env.close()
        reach += sum(n is not None for n in steps)
    return {
        "scenes": len(scenes),
        "seed": a.seed,
        "start": first,
        "goals": goals_total,
        "reachable_goals": reach,
        "models": {
            m: {
                "reached": hits[m],
                "stalled": stalls[m],
                "success_rate_reachable": hits[m] / reach if reach else None,
                "step_ratio_to_planner": float(np.median(ratios[m])) if ratios[m] else None,
            }
            for m in a.models
        },
        "seconds": time.perf_counter() - t0,
    }


def cmd_switches(a: argparse.Namespace) -> dict:
    """Each model's accuracy at the switch labels and elsewhere, on stored observations.

    The switch labels are sampled 1 in 5, the rest 1 in 60.
    """
    d = np.load(a.obs)
    switch = switch_labels(d, a.obs)
    at, rest = np.flatnonzero(switch)[::5], np.flatnonzero(~switch)[::60]
    labels = load_labels(Path(a.obs + ".labels").read_text(encoding="utf-8").strip())
    prev = labels.state_action[labels.label_state]
    out = {}
    for m in a.models:
        model = load_agent(m)
        x = d[f"obs_{agent_env_options(m)['observation']}"]
        p_at = model.predict(x[at], deterministic=True)[0]
        p_rest = model.predict(x[rest], deterministic=True)[0]
        out[m] = {
            "accuracy_at_switches": float((p_at == d["action"][at]).mean()),
            "accuracy_elsewhere": float((p_rest == d["action"][rest]).mean()),
            "repeats_previous_at_switches": float((p_at == prev[at]).mean()),
        }
    return {"switch_share": float(switch.mean()), "models": out}


def main() -> None:
    """Parse the subcommand, run it, print its JSON."""
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("scenes")
    s.add_argument("--seed", type=int, required=True)
    s.add_argument("--n", type=int, default=40)
    s.add_argument("--out", required=True)
    o = sub.add_parser("observe")
    o.add_argument("--labels", required=True)
    o.add_argument("--out", required=True)
    t = sub.add_parser("train")
    t.add_argument("--obs", nargs="+", required=True)
    t.add_argument("--weights", type=float, nargs="+", default=None)
    t.add_argument("--observation", choices=CLONE_OBSERVATIONS, required=True)
    t.add_argument("--epochs", type=int, default=10)
    t.add_argument("--lr", type=float, default=1e-3)
    t.add_argument("--net-arch", type=int, nargs="+", default=[256, 256])
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--no-mirror", action="store_true")
    t.add_argument("--threads", type=int, default=1, help="torch threads")
    t.add_argument(
        "--switch-weight",
        type=float,
        default=1.0,
        help="weight of the labels whose action differs from the one that led to the state",
    )
    t.add_argument("--out", required=True)
    d = sub.add_parser("dagger")
    d.add_argument("--model", required=True)
    d.add_argument("--labels", required=True)
    d.add_argument("--scenes", type=int, default=20)
    d.add_argument("--goals", type=int, default=10)
    d.add_argument("--horizon", type=int, default=200, help="label the first H states")
    d.add_argument("--seed", type=int, default=0)
    d.add_argument("--out", required=True)
    v = sub.add_parser("validate")
    v.add_argument("--models", nargs="+", required=True)
    v.add_argument("--scenes", required=True, help="a scene list (YAML)")
    v.add_argument("--start", type=int, default=0, help="from its scene START")
    v.add_argument("--n", type=int, default=None, help="N scenes (default to the end)")
    v.add_argument("--seed", type=int, required=True, help="the goals of scene i: seed + i")
    v.add_argument("--goals", type=int, default=20)
    v.add_argument(
        "--stall",
        type=int,
        default=0,
        help="end an episode as failed once its observation repeats N steps in a row "
        "(a deterministic policy then repeats its action; 0: never)",
    )
    w = sub.add_parser("switches")
    w.add_argument("--models", nargs="+", required=True)
    w.add_argument("--obs", required=True, help="an observe file (beside it, PATH.labels)")
    a = p.parse_args()
    commands = {
        "scenes": cmd_scenes,
        "observe": cmd_observe,
        "train": cmd_train,
        "dagger": cmd_dagger,
        "validate": cmd_validate,
        "switches": cmd_switches,
    }
    res = commands[a.cmd](a)
    print(json.dumps({"command": a.cmd, **res}, indent=1))


if __name__ == "__main__":
    main()
