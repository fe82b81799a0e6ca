"""Hyperparameter and seed studies on Optuna, shareable by workers on several machines.

``sweep(preset, study, ...)`` runs trials of one preset: each samples the parameters of
a search space (TPE; :mod:`~vine_mujoco.rl.spaces`), trains with
:func:`~vine_mujoco.rl.train.train` and reports every periodic evaluation to Optuna,
which prunes trials below the median (``MedianPruner``). A trial's value is the best
periodic evaluation's success rate (``best_model.zip``'s). ``seeds=K`` instead reruns
the preset unchanged with seeds 0..K-1, one trial each, and reports the mean, min and
max of that value. The study lives in a journal file or a database
(:mod:`~vine_mujoco.rl.storage`): workers started on several machines with the same
study name and storage share one study (each runs its own ``n_trials``).

Interruptions lose no trial and run none twice: Ctrl-C (or SIGTERM) at any point of a
trial's training, its final evaluation or its last files ends it after a checkpoint,
marks it failed and enqueues its parameters with the path of its run, and the worker
stops (``interrupted``); the next ``sweep`` of the study resumes that run first (the
trial's number changes, its training goes on), or takes its result when the run had
finished. A worker that died without that (power loss, SIGKILL) stops refreshing its
trial's ``heartbeat``; a sweep that starts later treats a running trial silent for
:data:`STALE_SECONDS` the same way. Finished trials are never run again.

Outputs in ``OUT`` (default ``runs/sweeps/STUDY``): ``trial_NNNN/`` (each trial's
training run), ``best.yaml`` (the best trial's preset: the base preset with the best
parameters) and ``sweep.json`` (the study's trials and the best one, or the seeds'
statistics; the storage named with its password masked).
"""

from __future__ import annotations

import hashlib
import json
import re
import threading
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import optuna
import yaml
from optuna.trial import TrialState

from vine_mujoco.config.outputs import check_output_dir, write_json, write_text
from vine_mujoco.config.training import TrainingConfig
from vine_mujoco.config.yamlload import load_yaml
from vine_mujoco.rl.presets import preset_from_mapping, preset_path
from vine_mujoco.rl.resolve import resolve_preset
from vine_mujoco.rl.rundir import finished_summary, run_files
from vine_mujoco.rl.spaces import load_space, plain_preset, set_path, suggest, with_params
from vine_mujoco.rl.storage import open_storage
from vine_mujoco.rl.train import train

STALE_SECONDS = 600.0
"""A running trial whose heartbeat is older than this is taken as abandoned."""
HEARTBEAT_SECONDS = 30.0
"""How often a worker refreshes its running trial's ``heartbeat`` user attribute."""


# --- trials --------------------------------------------------------------------------
class _Heartbeat:
    """Refresh a trial's ``heartbeat`` user attribute from a thread while it runs."""

    def __init__(self, trial: Any) -> None:
        self.trial, self._stop = trial, threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self) -> None:
        while not self._stop.wait(HEARTBEAT_SECONDS):
            try:
                self.trial.set_user_attr("heartbeat", time.time())
            except Exception:  # noqa: BLE001 - a finished trial or a lost database
                return

    def __enter__(self) -> _Heartbeat:
        self.trial.set_user_attr("heartbeat", time.time())
        self._thread.start()
        return self

    def __exit__(self, *exc: Any) -> None:
        self._stop.set()
        self._thread.join()


def _retry(study: Any, trial: Any, run: Path | None) -> None:
    """Fail ``trial`` and enqueue its parameters again (its run resumed when it has one)."""
    attrs = {"retry_of": trial.number}
    if run is not None:
        attrs["resume_from"] = str(run)
    study.tell(trial.number, state=TrialState.FAIL)
    study.enqueue_trial(dict(trial.params), user_attrs=attrs)


def fail_stale_trials(
    study: Any, now: float | None = None, stale_seconds: float = STALE_SECONDS
) -> list[int]:
    """Fail and re-enqueue the running trials whose heartbeat stopped (their workers died).

    A running trial is stale when its ``heartbeat`` user attribute (else its start) is
    more than ``stale_seconds`` old. Returns the stale trials' numbers.
    """
    now = time.time() if now is None else now
    stale = []
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        beat = t.user_attrs.get("heartbeat")
        if beat is None and t.datetime_start is not None:
            beat = t.datetime_start.timestamp()
        if beat is not None and now - float(beat) > stale_seconds:
            run = t.user_attrs.get("run")
            _retry(study, t, Path(run) if run else None)
            stale.append(t.number)
    return stale


def _run_trial(
    study: Any,
    trial: Any,
    cfg: TrainingConfig,
    out: Path,
    prune: bool,
    progress: bool,
) -> dict[str, Any]:
    """Train one trial; tell Optuna its value, pruning or failure. Returns its record.

    A trial queued again with the run of an interrupted one resumes that run, or takes
    its result when the run had finished (:func:`~vine_mujoco.rl.rundir.finished_summary`).
    """
    resume_from = trial.user_attrs.get("resume_from")
    run = out / f"trial_{trial.number:04d}"
    resume = bool(resume_from) and (Path(resume_from) / "checkpoints" / "latest.zip").is_file()
    if resume:
        run = Path(resume_from)
    trial.set_user_attr("run", str(run))

    def on_eval(row: dict[str, Any]) -> bool:
        trial.report(float(row["success_rate"]), int(row["timesteps"]))
        return prune and trial.should_prune()

    record = {"number": trial.number, "params": dict(trial.params), "run": str(run)}
    if not resume and run_files(run):
        study.tell(trial.number, state=TrialState.FAIL)
        raise ValueError(
            f"out: {str(run)!r} holds a run of another study or storage; give this sweep "
            "its own --out"
        )
    summary = finished_summary(run) if resume else None
    if summary is None:
        try:
            with _Heartbeat(trial):
                summary = train(cfg, out=run, resume=resume, progress=progress, on_eval=on_eval)
        except KeyboardInterrupt:  # before training took over Ctrl-C, or a second one
            has_run = (run / "checkpoints" / "latest.zip").is_file()
            _retry(study, trial, run if has_run else None)
            return {**record, "state": "FAIL", "interrupted": True, "kept": has_run}
        except Exception as exc:  # noqa: BLE001 - a trial's own failure: record it, go on
            message = " ".join(f"{type(exc).__name__}: {exc}".split())[:300]
            trial.set_user_attr("error", message)
            study.tell(trial.number, state=TrialState.FAIL)
            return {**record, "state": "FAIL", "error": message}
    return _tell(study, trial, summary, record, run)


def _tell(
    study: Any, trial: Any, summary: dict[str, Any], record: dict[str, Any], run: Path
) -> dict[str, Any]:
    """Tell Optuna the outcome of a trial's run (``summary``); returns the trial's record.

    An interrupted run is failed and queued again; a pruned one is pruned even when a
    signal came after the pruning (the worker still stops: ``interrupted``).
    """
    if summary["interrupted"] and not summary["stopped"]:
        _retry(study, trial, run)
        return {**record, "state": "FAIL", "interrupted": True, "kept": True}
    best = summary["best_eval"] or {"success_rate": 0.0, "mean_steps": float("nan")}
    trial.set_user_attr("mean_steps", best["mean_steps"])
    if summary["stopped"]:
        study.tell(trial, state=TrialState.PRUNED)
        late = {"interrupted": True, "kept": True} if summary["interrupted"] else {}
        return {**record, "state": "PRUNED", "value": best["success_rate"], **late}
    study.tell(trial, best["success_rate"])
    return {**record, "state": "COMPLETE", "value": best["success_rate"]}


# --- the study -----------------------------------------------------------------------
def _digest(doc: Any) -> str:
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:16]


def _claim(study: Any, name: str, cfg: TrainingConfig, space: dict[str, dict] | None) -> None:
    """Record what the study runs; refuse a worker that would run something else in it.

    A study holds one preset (its every key, the budget included) and one search space,
    or the preset's seed study: trials of different runs would not compare.

    Raises:
        ValueError: ``study: ...`` naming what differs.
    """
    mine = {
        "kind": "seeds" if space is None else "search",
        "preset": cfg.name,
        "preset_digest": _digest(plain_preset(cfg)),
        "timesteps": cfg.timesteps,
        "space_digest": None if space is None else _digest(space),
    }
    theirs = study.user_attrs.get("vine_mujoco")
    if theirs is None:
        study.set_user_attr("vine_mujoco", mine)
        return
    what = {
        "kind": "it is a {} study, this sweep is a {}",
        "preset": "it runs preset {!r}, this sweep {!r}",
        "timesteps": "its trials train for {} timesteps, this sweep's for {}",
        "preset_digest": "its preset's settings differ from this sweep's ({} != {})",
        "space_digest": "its search space differs from this sweep's ({} != {})",
    }
    for key, text in what.items():
        if theirs.get(key) != mine[key]:
            raise ValueError(
                f"study {name!r}: {text.format(theirs.get(key), mine[key])}; give this sweep "
                "another --study, or the study's own preset, --timesteps and space"
            )


def _trial_seed(trial: Any) -> int | None:
    """The seed of a seed study's trial (queued ones hold it as a fixed parameter)."""
    return trial.system_attrs.get("fixed_params", trial.params).get("seed")


def _trial_summary(study: Any) -> list[dict[str, Any]]:
    return [
        {
            "number": t.number,
            "state": t.state.name,
            "value": t.value,
            "params": t.params,
            "mean_steps": t.user_attrs.get("mean_steps"),
            "error": t.user_attrs.get("error"),
        }
        for t in study.get_trials(deepcopy=False)
    ]


def _raw_preset(
    preset: str | Path | dict[str, Any] | TrainingConfig, cfg: TrainingConfig, timesteps: int | None
) -> dict[str, Any]:
    """The preset as its author wrote it (its YAML file's keys), for ``best.yaml``."""
    if isinstance(preset, TrainingConfig):
        doc = plain_preset(preset)
    elif isinstance(preset, dict):
        doc = json.loads(json.dumps(preset))
    else:
        doc = load_yaml(preset_path(preset).read_text())
    doc.pop("name", None)
    if timesteps is not None:
        doc["timesteps"] = timesteps
    return doc


def _check_counts(study: str, n_trials: int | None, seeds: int | None, space: Any) -> None:
    """Refuse a bad study name, trial count or seed count (one line each)."""
    if not isinstance(study, str) or not study.strip():
        raise ValueError(f"study must be a non-empty name, got {study!r}")
    if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9._-]*", study):
        raise ValueError(
            "study must be a name of letters, digits, '.', '_' and '-' (it names the folder "
            f"runs/sweeps/STUDY; give --out for another folder), got {study!r}"
        )
    if (n_trials is None) == (seeds is None):
        raise ValueError("n_trials or seeds: give exactly one (a search, or a seed study)")
    for name, value in (("n_trials", n_trials), ("seeds", seeds)):
        if value is not None and (
            isinstance(value, bool) or not isinstance(value, int) or value < 1
        ):
            raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
    if seeds is not None and space is not None:
        raise ValueError(
            "space: a seed study reruns the preset unchanged; a search space is for a "
            "search (n_trials)"
        )


def _open_study(name: str, store: Any, cfg: TrainingConfig, dist: Any, seeds: int | None):
    """The study (created or joined, claimed, stale trials queued again, seeds queued)."""
    study = optuna.create_study(
        study_name=name,
        storage=store,
        direction="maximize",
        sampler=optuna.samplers.TPESampler(),
        pruner=optuna.pruners.MedianPruner(n_startup_trials=3),
        load_if_exists=True,
    )
    _claim(study, name, cfg, dist)
    fail_stale_trials(study)
    if seeds is not None:
        done = {  # seeds finished, running or queued (a failed one is queued again)
            _trial_seed(t)
            for t in study.get_trials(deepcopy=False)
            if t.state.name in ("COMPLETE", "RUNNING", "WAITING")
        }
        for k in range(seeds):
            if k not in done:
                study.enqueue_trial({"seed": k})
    return study


def _run_trials(
    study: Any,
    cfg: TrainingConfig,
    dist: dict[str, dict] | None,
    out: Path,
    n_trials: int | None,
    seeds: int | None,
    progress: bool,
) -> list[dict[str, Any]]:
    """This worker's trials: ``n_trials`` of a search, or the queued seeds; stops on a signal."""
    records: list[dict[str, Any]] = []
    while True:
        if seeds is not None:
            if not study.get_trials(deepcopy=False, states=(TrialState.WAITING,)):
                break
        elif len(records) >= n_trials:
            break
        trial = study.ask()
        if seeds is not None:
            k = trial.suggest_int("seed", 0, max(seeds - 1, 0))
            trial_cfg = replace(cfg, seed=k)
        else:
            trial_cfg = with_params(cfg, suggest(trial, dist))
        records.append(_run_trial(study, trial, trial_cfg, out, seeds is None, progress))
        if records[-1].get("interrupted"):
            break
    return records


def _sweep_doc(
    study: Any,
    preset: Any,
    cfg: TrainingConfig,
    out: Path,
    where: str,
    records: list[dict[str, Any]],
    seeds: int | None,
    timesteps: int | None,
) -> dict[str, Any]:
    """The ``sweep.json`` document (written, with ``best.yaml`` for a search)."""
    doc: dict[str, Any] = {
        "study": study.study_name,
        "storage": where,
        "preset": cfg.name,
        "out": str(out),
        "this_worker": records,
        "interrupted": any(r.get("interrupted") for r in records),
        "trials": _trial_summary(study),
    }
    complete = [t for t in study.get_trials(deepcopy=False) if t.state.name == "COMPLETE"]
    if seeds is not None:
        values = [t.value for t in complete if "seed" in t.params]
        unfinished = sorted(
            {
                _trial_seed(t)
                for t in study.get_trials(deepcopy=False)
                if t.state.name in ("RUNNING", "WAITING")
            }
            - {None}
        )
        doc["seeds"] = {
            "n": len(values),
            "unfinished": unfinished,  # seeds other workers still run (or queued)
            "mean": sum(values) / len(values) if values else None,
            "min": min(values) if values else None,
            "max": max(values) if values else None,
            "metric": "best periodic evaluation's success rate",
        }
    elif complete:
        best = study.best_trial
        preset_doc = _raw_preset(preset, cfg, timesteps)
        for path, value in best.params.items():
            set_path(preset_doc, path, value)
        preset_from_mapping(dict(preset_doc), "best.yaml")  # it is a valid preset
        preset_doc["description"] = (
            f"Best trial ({best.number}, success rate {best.value:.3f}) of study "
            f"{study.study_name!r} over preset {cfg.name!r}: {best.params}; timesteps is the "
            "trials' budget (set it for a full run)"
        )
        write_text(out / "best.yaml", yaml.safe_dump(preset_doc, sort_keys=False), "best.yaml")
        doc["best"] = {
            "number": best.number,
            "value": best.value,
            "params": best.params,
            "preset": str(out / "best.yaml"),
        }
    write_json(out / "sweep.json", doc, name="sweep.json")
    return doc


def sweep(
    preset: str | Path | dict[str, Any] | TrainingConfig,
    study: str,
    storage: str | Path | None = None,
    n_trials: int | None = None,
    timesteps: int | None = None,
    out: str | Path | None = None,
    seeds: int | None = None,
    space: str | Path | None = None,
    progress: bool = True,
) -> dict[str, Any]:
    """Run ``n_trials`` trials of a search over ``preset`` (or ``seeds`` seed trials).

    Args:
        preset: Preset name, YAML path, mapping or :class:`TrainingConfig`.
        study: The Optuna study's name (created, or joined when it exists).
        storage: An RDB URL or a ``.log`` journal path (default ``out/optuna.log``).
        n_trials: Trials this worker runs (a search; >= 1).
        timesteps: Each trial's training budget (default the preset's).
        out: Output folder (default ``runs/sweeps/STUDY``).
        seeds: Rerun the preset unchanged with seeds 0..K-1 instead of a search.
        space: A search-space YAML file (default the shipped one for the preset).
        progress: Show training progress bars.

    Returns:
        The ``sweep.json`` document; its ``interrupted`` says a signal stopped this
        worker (its last trial queued again).

    Raises:
        ValueError: For a bad preset, search space, storage, count or output folder,
            before any training.
    """
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    _check_counts(study, n_trials, seeds, space)
    cfg = resolve_preset(preset, timesteps=timesteps)
    out = Path(out) if out is not None else Path("runs") / "sweeps" / study
    check_output_dir(out, "out")
    dist = None if seeds is not None else load_space(cfg, space)
    store, where = open_storage(storage, out)
    out.mkdir(parents=True, exist_ok=True)
    optuna_study = _open_study(study, store, cfg, dist, seeds)
    records = _run_trials(optuna_study, cfg, dist, out, n_trials, seeds, progress)
    return _sweep_doc(optuna_study, preset, cfg, out, where, records, seeds, timesteps)
