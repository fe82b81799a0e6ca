"""``train --preset`` of a clone chain (``kind: clone``): the planner distilled over random scenes.

One run of a :class:`~vine_mujoco.config.clone.CloneChainConfig` in a folder ``out``,
its steps in order:

* a *stage* labels its scenes into ``stages/NAME/`` (one set-label shard per scene,
  :mod:`~vine_mujoco.rl.set_shards`), in a pool of ``workers`` processes; with ``model``
  the clone of that round drives each scene's goals and the sets of the states it visits
  are added (DAgger), with ``reuse`` on the searches of an earlier stage;
* a *round* fits a new clone (:func:`~vine_mujoco.rl.cloning.fit`, the set likelihood,
  mirrored) on every label of the stages it names and saves it as ``rounds/NAME.zip``
  beside ``rounds/NAME.json`` (its labels, epochs and seconds).

With a ``scenario`` (the paper's scene) every round instead fits the actor of the round
before, the first of the chain's ``init`` agent
(:func:`~vine_mujoco.rl.actor_clone.fit_actor`), and DAgger drives with the discrete
action nearest the actor's.

The last round is also ``model.zip``, an SB3 DQN zip (the ``init`` agent's algorithm
with a scenario) that ``evaluate``, ``render`` and
``--model`` load. ``config.json`` (the preset) is written before any work and
``summary.json`` at the end: per step its scenes or labels, seconds and, for a stage,
plans and labels per second and the search cost per obstacle count. Every shard and zip
is written atomically and kept: a folder that holds a run is refused unless ``resume``
(the same preset: the missing shards and rounds only) or ``overwrite``. Ctrl-C stops the
pool at once (the shards being written are lost, the finished ones kept) or the round
being fitted (dropped); the summary then says ``interrupted`` and ``resume`` continues.
"""

from __future__ import annotations

import json
import shutil
import sys
import time
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from vine_mujoco.config.checks import check_int_at_least
from vine_mujoco.config.clone import CloneChainConfig, CloneStep
from vine_mujoco.config.outputs import atomic_path, check_output_dir, write_json
from vine_mujoco.rl.actor_clone import corner_policy
from vine_mujoco.rl.distill import warm_up
from vine_mujoco.rl.distill_run import run_pool
from vine_mujoco.rl.rundir import refuse_existing_run, remove_run, run_files
from vine_mujoco.rl.set_shards import (
    load_set_shards,
    read_set_info,
    set_shard_path,
    set_targets,
    write_set_shard,
)

ACTOR_LEARNING_RATE = 3e-4
"""An actor round's step size where the round gives none."""

_POLICIES: dict[str, Any] = {}
"""Loaded driving clones of this process, by path."""


def _policy(path: str) -> Any:
    """The deterministic action of the clone at ``path`` (loaded once per process)."""
    if path not in _POLICIES:
        from vine_mujoco.rl.agents import load_agent

        _POLICIES[path] = load_agent(path)
    model = _POLICIES[path]
    if not isinstance(model.action_space, gym.spaces.Discrete):
        return corner_policy(model)
    return lambda obs: int(model.predict(obs, deterministic=True)[0])


def _stage_item(item: tuple[str, CloneStep, int, str, str, str, int, str, int]) -> dict[str, Any]:
    """Label one scene of a stage (a pool's work item); its shard's ``info``."""
    observation, step, seed, path, model, reuse, max_steps, scenario, reuse_seed = item
    return write_set_shard(
        path,
        observation,
        seed,
        step.goals,
        step.near,
        step.slack,
        max_steps,
        policy=_policy(model) if model else None,
        reuse=reuse or None,
        scenario_name=scenario,
        reuse_seed=reuse_seed,
        approach=step.approach,
    )


class CloneChainRun:
    """A clone chain's run (module docstring): :meth:`set_up`, then :meth:`run`.

    Args:
        cfg: The chain.
        out: The run folder.
        workers: Labelling processes (>= 1; 1 labels in this process).
        resume: Continue the run in ``out`` (the same preset).
        overwrite: Replace the run in ``out``.
        progress: A bar per stage over its scenes and a line per epoch (stderr).
    """

    def __init__(
        self,
        cfg: CloneChainConfig,
        out: str | Path,
        workers: int = 2,
        resume: bool = False,
        overwrite: bool = False,
        progress: bool = True,
    ) -> None:
        check_int_at_least("n_envs", workers, 1)
        if resume and overwrite:
            raise ValueError("resume and overwrite: give one of them")
        self.cfg, self.out, self.workers = cfg, Path(out), workers
        self.resume, self.overwrite, self.progress = resume, overwrite, progress
        self._stopped = False

    def set_up(self) -> None:
        """Check the folder and the resume, and write ``config.json``; before any work.

        Raises:
            ValueError: For a folder that cannot be written, one that holds a run without
                ``resume`` or ``overwrite``, or a ``resume`` of no run or another preset.
        """
        if self.cfg.scenario:
            check_init(self.cfg.init)
        out = check_output_dir(self.out)
        mine = json.loads(json.dumps(asdict(self.cfg)))
        existing = run_files(out)
        if self.resume:
            try:
                saved = json.loads((out / "config.json").read_text())["preset"]
            except (OSError, ValueError, KeyError) as exc:
                raise ValueError(f"resume: {str(out)!r} holds no clone run ({exc})") from None
            same = ("name", "description")  # they do not change what the run makes
            diff = sorted(k for k in mine if k not in same and saved.get(k) != mine[k])
            if diff:
                raise ValueError(f"resume: the preset differs from the run's in {diff}")
            for tmp in out.glob("stages/*/.scene-*.tmp.npz"):  # left by a killed process
                tmp.unlink(missing_ok=True)
            return
        if existing and not self.overwrite:
            refuse_existing_run(out, existing)
        remove_run(out, existing)
        write_json(out / "config.json", {"kind": "clone", "preset": mine}, name="out")

    def run(self) -> dict[str, Any]:
        """Run the missing steps; the summary (module docstring)."""
        t0, rows, interrupted = time.perf_counter(), [], False
        try:
            for step in self.cfg.steps:
                row = self._round(step) if step.is_round else self._stage(step)
                rows.append(row)
                if row.get("interrupted") or self._stopped:
                    interrupted = True
                    break
        except KeyboardInterrupt:
            interrupted = True
        last = self.cfg.steps[-1].name
        done = (self.out / "rounds" / f"{last}.zip").is_file() and not interrupted
        if done:
            with atomic_path(self.out / "model.zip", "model") as tmp:
                shutil.copyfile(self.out / "rounds" / f"{last}.zip", tmp)
        summary = {
            "kind": "clone",
            "preset": self.cfg.name,
            "out": str(self.out),
            "model": str(self.out / "model.zip") if done else None,
            "steps": rows,
            "seconds": time.perf_counter() - t0,
            "interrupted": interrupted,
            "resume_from": self.first_unfinished() if interrupted else None,
        }
        if not interrupted:
            write_json(self.out / "summary.json", summary, name="out")
        return summary

    def first_unfinished(self) -> str | None:
        """The first step whose output is not all on disk (a resume starts there), or None."""
        for step in self.cfg.steps:
            if step.is_round:
                if not (self.out / "rounds" / f"{step.name}.json").is_file():
                    return step.name
                continue
            folder = self.out / "stages" / step.name
            seeds = range(step.seed, step.seed + step.scenes)
            if any(read_set_info(set_shard_path(folder, s)) is None for s in seeds):
                return step.name
        return None

    def _stage(self, step: CloneStep) -> dict[str, Any]:
        """Label a stage's missing scenes; its row (over all its shards)."""
        folder = self.out / "stages" / step.name
        seeds = [step.seed + i for i in range(step.scenes)]
        done = {s: read_set_info(set_shard_path(folder, s)) for s in seeds}
        todo = [s for s in seeds if done[s] is None]
        model = str(self.out / "rounds" / f"{step.model}.zip") if step.model else ""
        reuse = str(self.out / "stages" / step.reuse) if step.reuse else ""
        reused = next((s for s in self.cfg.stages if s.name == step.reuse), None)
        items = [
            (
                self.cfg.observation,
                step,
                s,
                str(set_shard_path(folder, s)),
                model,
                reuse,
                self.cfg.max_steps,
                self.cfg.scenario,
                s if reused is None else reused.seed + (s - step.seed),
            )
            for s in todo
        ]
        bar = None
        if self.progress:
            from tqdm import tqdm

            bar = tqdm(
                total=len(seeds), initial=len(seeds) - len(todo), desc=step.name, unit="scene"
            )
        fresh: list[dict[str, Any]] = []

        def finish(info: dict[str, Any]) -> None:
            fresh.append(info)
            done[info["seed"]] = info
            if bar is not None:
                bar.update(1)
                bar.set_postfix(labels=sum(e["labels"] for e in fresh))

        t0, stopped = time.perf_counter(), False
        folder.mkdir(parents=True, exist_ok=True)
        try:
            if self.workers == 1 or len(items) <= 1:
                if items:
                    warm_up()
                for it in items:
                    finish(_stage_item(it))
            else:
                stopped = run_pool(_stage_item, items, self.workers, finish, folder)
        except KeyboardInterrupt:
            stopped = True
        finally:
            if bar is not None:
                bar.close()
        entries = [e for e in done.values() if e]
        self._stopped = stopped  # Ctrl-C stops the chain, even after the stage's last shard
        missing = stopped and len(entries) < len(seeds)
        return stage_row(step, entries, fresh, time.perf_counter() - t0, missing)

    def _round(self, step: CloneStep) -> dict[str, Any]:
        """Fit a round's clone unless its zip exists; its row."""
        from vine_mujoco.rl.cloning import CloneSpec, fit, new_model

        zip_path = self.out / "rounds" / f"{step.name}.zip"
        meta = zip_path.with_suffix(".json")
        if zip_path.is_file() and meta.is_file():
            return json.loads(meta.read_text())
        d = load_set_shards([self.out / "stages" / s for s in step.train])
        label, sets = set_targets(d)
        if not len(label):
            raise ValueError(
                f"round {step.name}: its stages {list(step.train)} hold no label (the planner "
                f"reaches none of their goals within max_steps = {self.cfg.max_steps})"
            )
        if self.cfg.scenario:
            return self._actor_round(step, d, sets, zip_path)
        spec = CloneSpec(
            observation=self.cfg.observation,
            features=step.features,
            epochs=step.epochs or self.cfg.epochs,
            seed=self.cfg.seed,
            net_arch=step.net_arch,
            **({"learning_rate": step.learning_rate} if step.learning_rate else {}),
        )
        if self.progress:
            print(f"{step.name}: fitting on {len(label)} labels", file=sys.stderr, flush=True)

        def run() -> tuple[Any, list[dict[str, float]]]:
            model = new_model(spec)
            return model, fit(model, d["obs"], label, spec, sets=sets, progress=self.progress)

        extra = {"features": step.features, "net_arch": list(step.net_arch)}
        return self._fit_and_save(step, run, zip_path, len(label), len(d["info"]), extra)

    def _actor_round(
        self, step: CloneStep, d: dict[str, Any], sets: np.ndarray, zip_path: Path
    ) -> dict[str, Any]:
        """Fit the actor of the round before (or of ``init``) on a scenario round's labels."""
        from vine_mujoco.rl.actor_clone import fit_actor
        from vine_mujoco.rl.agents import load_agent

        start = self.start_of(step)
        if self.progress:
            print(
                f"{step.name}: fitting {start}'s actor on {len(sets)} labels",
                file=sys.stderr,
                flush=True,
            )

        def run() -> tuple[Any, list[dict[str, float]]]:
            model = load_agent(start)
            lr = step.learning_rate or ACTOR_LEARNING_RATE
            epochs = step.epochs or self.cfg.epochs
            return model, fit_actor(
                model, d["obs"], sets, epochs, lr, self.cfg.seed, progress=self.progress
            )

        extra = {"start": start}
        return self._fit_and_save(step, run, zip_path, len(sets), len(d["info"]), extra)

    def _fit_and_save(
        self,
        step: CloneStep,
        run: Callable[[], tuple[Any, list[dict[str, float]]]],
        zip_path: Path,
        labels: int,
        scenes: int,
        extra: dict[str, Any],
    ) -> dict[str, Any]:
        """``run()`` (model, history) on the round's torch threads; save; write its row."""
        import torch

        from vine_mujoco.rl.cloning import save_model

        threads = torch.get_num_threads()
        torch.set_num_threads(step.threads or self.cfg.threads)
        t0 = time.perf_counter()
        try:
            model, history = run()
        finally:
            torch.set_num_threads(threads)
        save_model(model, zip_path, overwrite=True)
        row = {
            "step": step.name,
            "round": True,
            "labels": int(labels),
            "scenes": scenes,
            **extra,
            "accuracy": history[-1]["accuracy"],
            "history": history,
            "seconds": time.perf_counter() - t0,
        }
        write_json(zip_path.with_suffix(".json"), row, name="out")
        return row

    def start_of(self, step: CloneStep) -> str:
        """The agent a scenario round fits: the round before's zip, or ``init``."""
        before = self.cfg.steps[: self.cfg.steps.index(step)]
        rounds = [s for s in before if s.is_round]
        return str(self.out / "rounds" / f"{rounds[-1].name}.zip") if rounds else self.cfg.init


def check_init(init: str) -> None:
    """Refuse a scenario chain's ``init`` that is no continuous agent on the paper's state.

    Raises:
        ValueError: For a missing or unloadable file, or another agent (one line).
    """
    from vine_mujoco.rl.agents import agent_env_options

    opts = agent_env_options(init)
    if opts["action_space"] != "continuous" or opts["observation"] != "paper":
        raise ValueError(
            f"init: {init!r} acts {opts['action_space']}ly on observation "
            f"{opts['observation']!r}; a scenario chain fits a continuous agent on 'paper' "
            f"(e.g. continuous-obstacle)"
        )


def stage_row(
    step: CloneStep,
    entries: list[dict[str, Any]],
    fresh: list[dict[str, Any]],
    seconds: float,
    interrupted: bool,
) -> dict[str, Any]:
    """A stage's summary row over its finished shards (``entries``).

    ``interrupted``: Ctrl-C stopped the stage before its last shard.

    ``plans_per_second`` and ``labels_per_second`` are over the shards labelled now
    (``fresh``) per second of this call's wall time; ``by_obstacles`` gives per obstacle
    count the scenes, mean search nodes, mean seconds a scene (in its worker) and mean
    labels.
    """
    rows = []
    counted = [e for e in entries if "circles" in e]  # shards of 0.15.0.dev0's benchmark lack it
    for n in sorted({e["circles"] + e["walls"] for e in counted}):
        es = [e for e in counted if e["circles"] + e["walls"] == n]
        rows.append(
            {
                "obstacles": n,
                "scenes": len(es),
                "nodes_mean": float(np.mean([e["nodes"] for e in es])),
                "seconds_mean": float(np.mean([e["seconds"] for e in es])),
                "labels_mean": float(np.mean([e["labels"] for e in es])),
            }
        )
    now = bool(fresh) and seconds > 0
    return {
        "step": step.name,
        "round": False,
        "scenes": len(entries),
        "labelled_now": len(fresh),
        "labels": sum(e["labels"] for e in entries),
        "rollout_labels": sum(e.get("rollout_labels", 0) for e in entries),
        "approach_labels": sum(e.get("approach_labels", 0) for e in entries),
        "seconds": seconds,
        "plans_per_second": len(fresh) * step.goals / seconds if now else None,
        "labels_per_second": sum(e["labels"] for e in fresh) / seconds if now else None,
        "by_obstacles": rows,
        "interrupted": interrupted,
    }


__all__ = ["ACTOR_LEARNING_RATE", "CloneChainRun", "check_init", "stage_row"]
