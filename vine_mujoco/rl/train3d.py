"""``train --preset 3d-...``: a 3D clone of the planner, by behaviour cloning and DAgger.

One run of a :class:`~vine_mujoco.config.clone3d.Clone3DConfig` in a folder ``out``:

* round 0: the expert's (:class:`~vine_mujoco.rl.expert3d.Expert3D`) episodes on
  ``expert_goals`` goals drawn from ``goal_seed`` (and ``near_goals`` more within
  ``near_distance`` of an obstacle's surface, every round), every state labelled with its optimal
  action set; the network is fitted ``epochs`` passes (:func:`~vine_mujoco.rl.clone3d.fit3d`).
  With ``init`` (another 3D agent's network to start from), the clone drives round 0 too;
* rounds 1..``rounds`` (DAgger): the clone's own episodes on ``round_goals`` goals from
  ``goal_seed + r``, their states labelled by the expert, added to all labels so far, the
  network fitted ``round_epochs`` more passes;
* after each round the clone runs on ``choose_goals`` goals from ``choose_seed`` (goals
  the planner reaches); the best round (most reached, then the smaller median step
  ratio to the planner) is ``best_model.zip``, the last ``final_model.zip``.

Outputs (atomic): ``config.json``, ``summary.json`` (with the rounds' history),
``best_model.zip``, ``final_model.zip`` and ``checkpoints/`` (``latest.zip``,
``clone3d_labels.npz``, ``clone3d_state.json``, written after every round). A folder
that holds a run is refused unless ``resume`` (continue after its last whole round; the
preset must be the same) or ``overwrite``. Ctrl-C (SIGINT) or SIGTERM ends the run
within one episode, dropping the unfinished round: the run is its last whole round
(``interrupted`` in the summary; a second Ctrl-C stops at once, never while the
checkpoint is written). With ``progress``, a bar per round over its goals on stderr and
one JSON line per finished round on stdout. Training goals, choosing goals and the seeds you
report on must differ: report on seeds outside ``goal_seed..goal_seed + rounds`` and
``choose_seed``.
"""

from __future__ import annotations

import json
import signal
import sys
import time
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3 import DQN

from vine_mujoco.config.clone3d import Clone3DConfig
from vine_mujoco.config.outputs import atomic_path, check_output_dir, write_json
from vine_mujoco.rl.agents import agent_path
from vine_mujoco.rl.checkpoints import StopOnSignal, save_model
from vine_mujoco.rl.clone3d import (
    Stopped,
    collect,
    fit3d,
    mirror3d,
    new_model3d,
    q_actor,
    score,
    task3d,
)
from vine_mujoco.rl.evaluate3d import sample_goals3d
from vine_mujoco.rl.expert3d import N_ACTIONS3D, Expert3D
from vine_mujoco.rl.planning3d import cached_search3d, make_env3d
from vine_mujoco.rl.rundir import refuse_existing_run, remove_run, run_files

STATE3D = "checkpoints/clone3d_state.json"
"""The run's state after its last whole round."""
LABELS3D = "checkpoints/clone3d_labels.npz"
"""All labels so far (observations and optimal sets, before mirroring)."""


def _say(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def _better(a: dict[str, Any], b: dict[str, Any] | None) -> bool:
    """Whether choose score ``a`` beats ``b``: more reached, then a smaller step ratio."""
    if b is None:
        return True
    if a["reached"] != b["reached"]:
        return a["reached"] > b["reached"]
    ra, rb = a["step_ratio_to_planner"], b["step_ratio_to_planner"]
    return ra is not None and (rb is None or ra < rb)


def _start(cfg: Clone3DConfig, out: Path, resume: bool, overwrite: bool) -> dict[str, Any] | None:
    """Check ``out`` and the resume before any work; the saved state when resuming."""
    check_output_dir(out)
    existing = run_files(out)
    if resume:
        try:
            saved = json.loads((out / "config.json").read_text())["preset"]
            state = json.loads((out / STATE3D).read_text()) if (out / STATE3D).is_file() else None
        except (OSError, ValueError, KeyError) as exc:
            raise ValueError(f"resume: {str(out)!r} holds no 3D run to continue ({exc})") from None
        mine = json.loads(json.dumps(asdict(cfg)))
        defaults = json.loads(json.dumps(asdict(Clone3DConfig())))  # keys added since
        diff = sorted(k for k in mine if saved.get(k, defaults[k]) != mine[k])
        if diff:
            raise ValueError(f"resume: the preset differs from the run's in {diff}")
        if state is None:  # stopped before its first round ended: start it again
            remove_run(out, existing)
        return state
    if existing and not overwrite:
        refuse_existing_run(out, existing)
    if existing:
        remove_run(out, existing)
    return None


class _Round:
    """One round of :func:`train3d`: collect, fit, score, then the round's checkpoint.

    Args:
        cfg: The preset.
        c: Its task.
        env: The env the episodes run in.
        expert: The labelling expert.
        judge: The expert of the scenario itself (which choosing goals are reachable, in
            how few steps).
        choose: The goals that choose the best round.
        out: The run folder.
        stop: The signal handler (asked between episodes; guards the checkpoint).
        progress: A bar per collection and a JSON line per round.
    """

    def __init__(
        self,
        cfg: Clone3DConfig,
        c: Any,
        env: Any,
        expert: Expert3D,
        judge: Expert3D,
        choose: np.ndarray,
        out: Path,
        stop: StopOnSignal,
        progress: bool,
    ) -> None:
        self.cfg, self.c, self.env, self.expert, self.choose = cfg, c, env, expert, choose
        self.judge = judge
        self.out, self.stop, self.progress = out, stop, progress

    def _collect(
        self, goals: np.ndarray, policy: Any, desc: str, judge: bool = False, **kw: Any
    ) -> Any:
        return collect(
            self.env,
            self.judge if judge else self.expert,
            goals,
            policy,
            max_steps=self.cfg.max_steps,
            desc=desc if self.progress else None,
            stop=self.stop.requested,
            **kw,
        )

    def __call__(
        self, r: int, model: DQN, obs: np.ndarray, sets: np.ndarray, state: dict[str, Any]
    ) -> tuple[np.ndarray, np.ndarray]:
        """Run round ``r``; all labels so far. ``state`` and the checkpoint are updated.

        Raises:
            Stopped: A signal arrived (the round is dropped; ``model`` may be fitted).
            ValueError: Round 0's expert reached none of its goals.
        """
        cfg, c = self.cfg, self.c
        t0 = time.perf_counter()
        n_goals = cfg.round_goals if r else cfg.expert_goals
        goals = sample_goals3d(c, n_goals, cfg.goal_seed + r, c.obstacles)
        if cfg.near_goals:  # and goals where the vine bends round an obstacle
            near = sample_goals3d(
                c, cfg.near_goals, cfg.goal_seed + r, c.obstacles, cfg.near_distance
            )
            goals = np.concatenate([goals, near])
        learner = r > 0 or bool(cfg.init)  # an initial network drives from round 0
        who = "clone" if learner else "expert"
        got = self._collect(
            goals,
            q_actor(model) if learner else None,
            f"round {r}/{cfg.rounds} {who}",
            beta=cfg.beta,
            seed=cfg.seed * 1000 + r,
        )
        obs, sets = np.concatenate([obs, got.obs]), np.concatenate([sets, got.sets])
        if not len(obs):
            raise ValueError(
                f"expert_goals: the planner reaches none of the {len(goals)} goals of "
                f"seed {cfg.goal_seed} within max_steps = {cfg.max_steps}"
            )
        x, m = mirror3d(obs, sets, cfg.mirror)
        epochs = cfg.round_epochs if r else cfg.epochs
        fit = fit3d(model, x, m, epochs, cfg.batch_size, cfg.learning_rate, cfg.seed + r)
        chosen = score(
            self._collect(
                self.choose,
                q_actor(model),
                f"round {r}/{cfg.rounds} choose",
                judge=True,
                label=False,
            )
        )
        row = {
            "round": r,
            "episodes": int(got.success.size),
            "episode_success": float(got.success.mean()) if got.success.size else None,
            "labels": int(len(obs)),
            "env_steps": got.env_steps,
            "loss": fit[-1]["loss"],
            "accuracy": fit[-1]["accuracy"],
            "choose": chosen,
            "seconds": time.perf_counter() - t0,
        }
        self.stop.saving = True
        try:
            if _better(chosen, state["best"]):
                state["best"] = {**chosen, "round": r}
                save_model(model, self.out / "best_model.zip")
            state["history"].append(row)
            state["round"], state["env_steps"] = r, state["env_steps"] + got.env_steps
            state["seconds"] += row["seconds"]
            save_model(model, self.out / "checkpoints" / "latest.zip")
            with atomic_path(self.out / LABELS3D, "labels") as tmp:
                np.savez_compressed(tmp, obs=obs, sets=sets)
            write_json(self.out / STATE3D, state, "state")
        finally:
            self.stop.saving = False
        if self.progress:
            print(json.dumps(row), flush=True)
        return obs, sets


def experts3d(
    labels: str,
    c: Any,
    table: Any,
    max_steps: int,
    cache_dir: str | Path | None = None,
) -> tuple[Expert3D, Expert3D]:
    """The labelling expert and the judge (the task's own: reachability, fewest steps).

    Args:
        labels: ``scenario``: the judge labels; ``free``: the expert of ``c`` without its
            obstacles (its search cached like any), while the env keeps them.
        c: The task.
        table: The planner's search of ``c`` to ``max_steps``.
        max_steps: The episode limit.
        cache_dir: Where the free search is cached (None: the user's cache folder).
    """
    judge = Expert3D(table, c, max_steps)
    if labels != "free" or not c.obstacles:
        return judge, judge
    free = replace(c, obstacles=())
    return Expert3D(cached_search3d(free, max_steps, cache_dir), free, max_steps), judge


def _summary(
    cfg: Clone3DConfig, out: Path, state: dict[str, Any], labels: int, interrupted: bool
) -> dict[str, Any]:
    """The run's ``summary.json``."""
    return {
        "preset": cfg.name,
        "scenario": cfg.scenario,
        "dimension": 3,
        "algorithm": "behaviour cloning of the 3D planner + DAgger (DQN zip)",
        "out": str(out),
        "rounds_done": state["round"] + 1,
        "timesteps": state["env_steps"],
        "labels": int(labels),
        "seconds": state["seconds"],
        "best": state["best"],
        "best_model": None if state["best"] is None else str(out / "best_model.zip"),
        "final_model": None if interrupted else str(out / "final_model.zip"),
        "torch_threads": torch.get_num_threads(),
        "history": state["history"],
        "interrupted": interrupted,
    }


def train3d(
    cfg: Clone3DConfig,
    out: str | Path,
    resume: bool = False,
    overwrite: bool = False,
    progress: bool = True,
    cache_dir: str | Path | None = None,
) -> dict[str, Any]:
    """Run (or continue) the 3D clone's training of ``cfg`` in ``out``; its summary.

    Raises:
        ValueError: For an ``out`` that holds a run (without ``resume`` or ``overwrite``)
            or cannot be written, a run that cannot be resumed, or an ``init`` that is no
            3D clone of ``cfg.net_arch``; all before any work.
    """
    out = Path(out)
    model = new_model3d(cfg)  # a bad init fails here, before the run folder is touched
    state = _start(cfg, out, resume, overwrite)
    write_json(out / "config.json", {"preset": asdict(cfg), "dimension": 3}, "config.json")
    c = task3d(cfg)
    say = _say if progress else (lambda text: None)
    if state is not None and state["round"] >= cfg.rounds and (out / "final_model.zip").is_file():
        say(f"train {cfg.name}: the run in {str(out)!r} is complete; nothing to do")
        with np.load(out / LABELS3D) as z:
            summary = _summary(cfg, out, state, len(z["sets"]), False)
        write_json(out / "summary.json", summary, "summary.json")
        return summary
    if cfg.init and state is None:
        say(f"train {cfg.name}: the network starts from {cfg.init!r} ({agent_path(cfg.init)})")
    if cfg.labels == "free" and c.obstacles:
        say(f"train {cfg.name}: labels from the planner without the obstacles (labels: free)")
    say(f"train {cfg.name}: the 3D planner's search (from the cache, or searched once) ...")
    table = cached_search3d(c, cfg.max_steps, cache_dir, progress=progress)
    say(f"train {cfg.name}: the expert's free steps over the lattice (about a minute) ...")
    expert, judge = experts3d(cfg.labels, c, table, cfg.max_steps, cache_dir)
    first = 0 if state is None else state["round"] + 1
    say(f"train {cfg.name}: rounds {first}-{cfg.rounds}, a JSON line after each")
    env = make_env3d(c)
    choose = sample_goals3d(c, cfg.choose_goals, cfg.choose_seed, c.obstacles)
    if state is None:
        state = {"round": -1, "env_steps": 0, "seconds": 0.0, "best": None, "history": []}
        obs = np.zeros((0, env.observation_space.shape[0]), np.float32)
        sets = np.zeros((0, N_ACTIONS3D), bool)
    else:
        model = DQN.load(str(out / "checkpoints" / "latest.zip"), device="cpu")
        with np.load(out / LABELS3D) as z:
            obs, sets = z["obs"], z["sets"]
    stop = StopOnSignal()
    with stop.handling():
        run = _Round(cfg, c, env, expert, judge, choose, out, stop, progress)
        try:
            for r in range(state["round"] + 1, cfg.rounds + 1):
                obs, sets = run(r, model, obs, sets, state)
        except (Stopped, KeyboardInterrupt):
            stop.received = stop.received or signal.SIGINT
        stop.finishing = True
        interrupted = stop.settle()
        env.close()
        if not interrupted:
            save_model(model, out / "final_model.zip")
        summary = _summary(cfg, out, state, len(obs), interrupted)
        write_json(out / "summary.json", summary, "summary.json")
    return summary


__all__ = ["LABELS3D", "STATE3D", "experts3d", "train3d"]
