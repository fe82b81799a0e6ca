"""Hyperparameter and seed studies on Optuna, shareable by workers on several machines.

``sweep(preset, study, ...)`` runs trials of one preset: each samples the parameters of
a search space (TPE), trains with :func:`~vine_mujoco.rl.train.train` and reports every
periodic evaluation to Optuna, which prunes trials below the median (``MedianPruner``).
A trial's value is the best periodic evaluation's success rate (``best_model.zip``'s).
``seeds=K`` instead reruns the preset unchanged with seeds 0..K-1, one trial each, and
reports the mean, min and max of that value.

Storage. By default an Optuna journal file, ``OUT/optuna.log``. ``storage`` takes any
Optuna RDB URL (``postgresql://...``, ``mysql+pymysql://...``, ``sqlite:///...``) or a path
ending in ``.log`` (a journal file): workers started on several machines with the same
study name and storage share one study (each runs its own ``n_trials``).

Search spaces are YAML mappings from a preset key path to a distribution::

    algorithm.kwargs.learning_rate: {low: 1.0e-5, high: 1.0e-3, log: true}
    algorithm.kwargs.batch_size: {choices: [64, 128, 256]}
    algorithm.kwargs.train_freq: {low: 1, high: 8}        # integers: low and high ints

The shipped ones are ``presets/spaces/ALGORITHM.yaml`` (a ``spaces/PRESET.yaml`` takes
precedence); every key, bound and choice is checked against the preset's schema and the
algorithm's keywords before any work.

Interruptions lose no trial and run none twice: Ctrl-C (or SIGTERM) ends the running
trial's training after a checkpoint, marks it failed and enqueues its parameters with
the path of its run, so the next ``sweep`` of the study resumes that run first (the
trial's number changes, its training goes on). A worker that died without that (power
loss, SIGKILL) stops refreshing its trial's ``heartbeat``; a sweep that starts later
treats a running trial silent for :data:`STALE_SECONDS` the same way. Finished trials
are never run again.

Outputs in ``OUT`` (default ``runs/sweeps/STUDY``): ``trial_NNNN/`` (each trial's
training run), ``best.yaml`` (the best trial's preset: the base preset with the best
parameters) and ``sweep.json`` (the study's trials and the best one, or the seeds'
statistics).
"""

from __future__ import annotations

import hashlib
import json
import math
import threading
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import yaml

from vine_mujoco.config.outputs import check_output_dir, write_json, write_text
from vine_mujoco.config.training import TrainingConfig
from vine_mujoco.config.yamlload import load_yaml
from vine_mujoco.rl.presets import (
    PRESET_DIR,
    preset_from_mapping,
    preset_path,
    preset_to_mapping,
)
from vine_mujoco.rl.resolve import algorithm_kwargs, resolve_preset
from vine_mujoco.rl.rundir import run_files
from vine_mujoco.rl.train import train

SPACE_DIR = PRESET_DIR / "spaces"
"""The shipped search spaces (``ALGORITHM.yaml`` in lower case, or ``PRESET.yaml``)."""
STALE_SECONDS = 600.0
"""A running trial whose heartbeat is older than this is taken as abandoned."""
RDB_ATTEMPTS = 5
"""Tries at opening an RDB storage (workers starting together race to create its tables)."""
FIXED_KEYS = {
    "timesteps": "the trials' budget is --timesteps (or the preset's)",
    "seed": "seeds are studied with --seeds",
    "name": "the preset's name",
}
"""Preset keys a search space may not sample, and why."""
HEARTBEAT_SECONDS = 30.0
"""How often a worker refreshes its running trial's ``heartbeat`` user attribute."""


def _optuna():
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return optuna


# --- storage -------------------------------------------------------------------------
def open_storage(storage: str | Path | None, out: Path) -> tuple[Any, str]:
    """The Optuna storage for ``storage`` (None: ``out/optuna.log``) and its description.

    Raises:
        ValueError: ``storage: ...`` for a value that is neither a ``.log`` path nor an
            RDB URL, or a database that cannot be reached.
    """
    optuna = _optuna()
    from optuna.storages.journal import JournalFileBackend, JournalStorage

    text = str(out / "optuna.log") if storage is None else str(storage)
    if "://" not in text:
        if not text.endswith(".log"):
            raise ValueError(
                f"storage must be an Optuna RDB URL (postgresql://, mysql+pymysql://, sqlite:///) "
                f"or a path ending in .log, got {text!r}"
            )
        path = Path(text)
        if storage is not None and not path.parent.is_dir():
            raise ValueError(
                f"storage: folder {str(path.parent)!r} does not exist (a mistyped or unmounted "
                "shared path?); create it first"
            )
        check_output_dir(path.parent, "storage")
        path.parent.mkdir(parents=True, exist_ok=True)
        try:
            return JournalStorage(JournalFileBackend(str(path))), str(path)
        except Exception as exc:  # noqa: BLE001 - a corrupt or unreadable journal
            raise ValueError(f"storage: cannot open the journal {text!r} ({exc})") from None
    for attempt in range(RDB_ATTEMPTS):
        try:
            return optuna.storages.RDBStorage(text), text
        except ImportError:
            raise ValueError(
                f"storage: no database driver for {text!r}; install it on this machine "
                "(PostgreSQL: pip install 'psycopg[binary]'; MySQL: pip install pymysql "
                "and a mysql+pymysql:// URL)"
            ) from None
        except Exception as exc:  # noqa: BLE001 - drivers raise many types
            # Workers that start together on a new database race to create its tables:
            # the loser meets a duplicate, and the tables are there when it tries again.
            if attempt == RDB_ATTEMPTS - 1 or _unreachable(exc):
                detail = " ".join(str(exc).split("(Background on")[0].split())[:300]
                raise ValueError(
                    f"storage: cannot open {text!r} ({type(exc).__name__}: {detail})"
                ) from None
            time.sleep(0.5 + attempt)
    raise AssertionError("unreachable")  # pragma: no cover


def _unreachable(exc: Exception) -> bool:
    """Whether opening a database failed for a reason that trying again does not mend."""
    text = str(exc).lower()
    reasons = ("connection refused", "unable to open", "could not translate", "password")
    return any(r in text for r in reasons)


# --- search spaces -------------------------------------------------------------------
def _set_path(doc: dict[str, Any], path: str, value: Any) -> None:
    keys = path.split(".")
    for key in keys[:-1]:
        if not isinstance(doc.get(key), dict):
            doc[key] = {}
        doc = doc[key]
    doc[keys[-1]] = value


def _plain(cfg: TrainingConfig) -> dict[str, Any]:
    """The preset as YAML-ready plain data (tuples as lists)."""
    return json.loads(json.dumps(preset_to_mapping(cfg)))


def _raw_preset(
    preset: str | Path | dict[str, Any] | TrainingConfig, cfg: TrainingConfig, timesteps: int | None
) -> dict[str, Any]:
    """The preset as its author wrote it (its YAML file's keys), for ``best.yaml``."""
    if isinstance(preset, TrainingConfig):
        doc = _plain(preset)
    elif isinstance(preset, dict):
        doc = json.loads(json.dumps(preset))
    else:
        doc = load_yaml(preset_path(preset).read_text())
    doc.pop("name", None)
    if timesteps is not None:
        doc["timesteps"] = timesteps
    return doc


def with_params(cfg: TrainingConfig, params: dict[str, Any]) -> TrainingConfig:
    """``cfg`` with the sampled ``params`` (key paths) set, validated.

    Raises:
        ValueError: For a key the schema lacks, a value out of range, or a keyword the
            algorithm does not take.
    """
    doc = _plain(cfg)
    for path, value in params.items():
        _set_path(doc, path, value)
    new = preset_from_mapping(doc, f"{cfg.name} with {params}")
    algorithm_kwargs(new)  # the algorithm takes every keyword
    return new


def space_path(cfg: TrainingConfig, space: str | Path | None = None) -> Path:
    """The search space of ``cfg``: ``space``, else ``spaces/PRESET.yaml``, ``spaces/ALGO.yaml``."""
    if space is not None:
        path = Path(space)
        if not path.is_file():
            raise ValueError(f"space: file {str(path)!r} does not exist")
        return path
    for stem in (cfg.name, cfg.algorithm.name.lower()):
        path = SPACE_DIR / f"{stem}.yaml"
        if path.is_file():
            return path
    raise ValueError(f"space: no search space for preset {cfg.name!r}; pass --space FILE")


def load_space(cfg: TrainingConfig, space: str | Path | None = None) -> dict[str, dict]:
    """Read and check a search space against ``cfg`` (see the module docstring).

    Raises:
        ValueError: ``space FILE: KEY: ...`` for an unknown parameter, an empty range, a
            malformed distribution or a bound the preset's schema refuses.
    """
    path = space_path(cfg, space)
    try:
        doc = load_yaml(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ValueError(f"space {str(path)!r}: cannot read it ({exc})") from None
    if not isinstance(doc, dict) or not doc:
        raise ValueError(f"space {str(path)!r}: expected a mapping of key paths, got {doc!r}")
    out = {}
    for key, dist in doc.items():
        where = f"space {str(path)!r}: {key}"
        if key in FIXED_KEYS:
            raise ValueError(f"{where}: {FIXED_KEYS[key]}, not a search parameter")
        if not isinstance(dist, dict):
            raise ValueError(f"{where}: expected {{low, high[, log, step]}} or {{choices}}")
        if "choices" in dist:
            if set(dist) != {"choices"}:
                raise ValueError(f"{where}: choices takes no other keys, got {sorted(dist)}")
            values = dist["choices"]
            if not isinstance(values, list) or not values:
                raise ValueError(f"{where}: choices must be a non-empty list, got {values!r}")
            for v in values:
                if v is not None and not isinstance(v, (bool, int, float, str)):
                    raise ValueError(
                        f"{where}: a choice must be a number, a string, true/false or null "
                        f"(Optuna's categorical values), got {v!r}"
                    )
        else:
            extra = set(dist) - {"low", "high", "log", "step"}
            if extra or not {"low", "high"} <= set(dist):
                raise ValueError(f"{where}: expected {{low, high[, log, step]}}, got {dist!r}")
            low, high = dist["low"], dist["high"]
            for name, v in (("low", low), ("high", high)):
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                    raise ValueError(f"{where}: {name} must be a finite number, got {v!r}")
            if not low < high:
                raise ValueError(f"{where}: empty range: low must be < high, got [{low}, {high}]")
            if dist.get("log") and low <= 0:
                raise ValueError(f"{where}: a log range needs low > 0, got {low}")
            values = [low, high]
            try:
                _distribution(dist)
            except ValueError as exc:
                raise ValueError(f"{where}: {exc}") from None
        for value in values:
            try:
                with_params(cfg, {key: value})
            except ValueError as exc:
                text = str(exc).removeprefix(f"{key}: ")  # the key path named once
                raise ValueError(f"{where}: {text}") from None
        out[str(key)] = dict(dist)
    return out


def _distribution(dist: dict[str, Any]) -> Any:
    """The Optuna distribution of a ``{low, high[, log, step]}`` entry (Optuna checks it)."""
    optuna = _optuna()
    log, step = bool(dist.get("log", False)), dist.get("step")
    if isinstance(dist["low"], int) and isinstance(dist["high"], int):
        if step is not None and (isinstance(step, bool) or not isinstance(step, int)):
            raise ValueError(f"step of an integer range must be an integer, got {step!r}")
        return optuna.distributions.IntDistribution(
            dist["low"], dist["high"], log=log, step=1 if step is None else step
        )
    return optuna.distributions.FloatDistribution(
        float(dist["low"]), float(dist["high"]), log=log, step=step
    )


def suggest(trial: Any, space: dict[str, dict]) -> dict[str, Any]:
    """Sample ``space`` on an Optuna trial."""
    params = {}
    for key, dist in space.items():
        if "choices" in dist:
            params[key] = trial.suggest_categorical(key, dist["choices"])
        elif isinstance(dist["low"], int) and isinstance(dist["high"], int):
            params[key] = trial.suggest_int(
                key,
                dist["low"],
                dist["high"],
                step=int(dist.get("step", 1)),
                log=bool(dist.get("log", False)),
            )
        else:
            params[key] = trial.suggest_float(
                key,
                float(dist["low"]),
                float(dist["high"]),
                step=dist.get("step"),
                log=bool(dist.get("log", False)),
            )
    return params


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
    optuna = _optuna()
    attrs = {"retry_of": trial.number}
    if run is not None:
        attrs["resume_from"] = str(run)
    study.tell(trial.number, state=optuna.trial.TrialState.FAIL)
    study.enqueue_trial(dict(trial.params), user_attrs=attrs)


def fail_stale_trials(study: Any, now: float | None = None) -> list[int]:
    """Fail and re-enqueue the running trials whose heartbeat stopped (their workers died)."""
    optuna = _optuna()
    now = time.time() if now is None else now
    stale = []
    for t in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
        beat = t.user_attrs.get("heartbeat")
        if beat is None and t.datetime_start is not None:
            beat = t.datetime_start.timestamp()
        if beat is not None and now - float(beat) > STALE_SECONDS:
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
    """Train one trial; tell Optuna its value, pruning or failure. Returns its record."""
    optuna = _optuna()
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
        study.tell(trial.number, state=optuna.trial.TrialState.FAIL)
        raise ValueError(
            f"out: {str(run)!r} holds a run of another study or storage; give this sweep "
            "its own --out"
        )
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
        study.tell(trial.number, state=optuna.trial.TrialState.FAIL)
        return {**record, "state": "FAIL", "error": message}
    if summary["interrupted"]:
        _retry(study, trial, run)
        return {**record, "state": "FAIL", "interrupted": True, "kept": True}
    best = summary["best_eval"] or {"success_rate": 0.0, "mean_steps": float("nan")}
    trial.set_user_attr("mean_steps", best["mean_steps"])
    if summary["stopped"]:
        study.tell(trial, state=optuna.trial.TrialState.PRUNED)
        return {**record, "state": "PRUNED", "value": best["success_rate"]}
    study.tell(trial, best["success_rate"])
    return {**record, "state": "COMPLETE", "value": best["success_rate"]}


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
        "preset_digest": _digest(_plain(cfg)),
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
        The ``sweep.json`` document.

    Raises:
        ValueError: For a bad preset, search space, storage, count or output folder,
            before any training.
    """
    optuna = _optuna()
    if not isinstance(study, str) or not study.strip():
        raise ValueError(f"study must be a non-empty name, got {study!r}")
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
    cfg = resolve_preset(preset, timesteps=timesteps)
    out = Path(out) if out is not None else Path("runs") / "sweeps" / study
    check_output_dir(out, "out")
    dist = None if seeds is not None else load_space(cfg, space)
    store, where = open_storage(storage, out)
    out.mkdir(parents=True, exist_ok=True)
    optuna_study = optuna.create_study(
        study_name=study,
        storage=store,
        direction="maximize",
        sampler=optuna.samplers.TPESampler(),
        pruner=optuna.pruners.MedianPruner(n_startup_trials=3),
        load_if_exists=True,
    )
    _claim(optuna_study, study, cfg, dist)
    fail_stale_trials(optuna_study)
    records = []
    if seeds is not None:
        done = {  # seeds finished, running or queued (a failed one is queued again)
            _trial_seed(t)
            for t in optuna_study.get_trials(deepcopy=False)
            if t.state.name in ("COMPLETE", "RUNNING", "WAITING")
        }
        for k in range(seeds):
            if k not in done:
                optuna_study.enqueue_trial({"seed": k})
    while True:
        if seeds is not None:
            waiting = optuna_study.get_trials(
                deepcopy=False, states=(optuna.trial.TrialState.WAITING,)
            )
            if not waiting:
                break
        elif len(records) >= n_trials:
            break
        trial = optuna_study.ask()
        if seeds is not None:
            k = trial.suggest_int("seed", 0, max(seeds - 1, 0))
            trial_cfg = replace(cfg, seed=k)
        else:
            trial_cfg = with_params(cfg, suggest(trial, dist))
        records.append(_run_trial(optuna_study, trial, trial_cfg, out, seeds is None, progress))
        if records[-1].get("interrupted"):
            break
    doc: dict[str, Any] = {
        "study": study,
        "storage": where,
        "preset": cfg.name,
        "out": str(out),
        "this_worker": records,
        "interrupted": any(r.get("interrupted") for r in records),
        "trials": _trial_summary(optuna_study),
    }
    complete = [t for t in optuna_study.get_trials(deepcopy=False) if t.state.name == "COMPLETE"]
    if seeds is not None:
        values = [t.value for t in complete if "seed" in t.params]
        unfinished = sorted(
            {
                _trial_seed(t)
                for t in optuna_study.get_trials(deepcopy=False)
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
        best = optuna_study.best_trial
        preset_doc = _raw_preset(preset, cfg, timesteps)
        for path, value in best.params.items():
            _set_path(preset_doc, path, value)
        preset_from_mapping(dict(preset_doc), "best.yaml")  # it is a valid preset
        preset_doc["description"] = (
            f"Best trial ({best.number}, success rate {best.value:.3f}) of study {study!r} "
            f"over preset {cfg.name!r}: {best.params}; timesteps is the trials' budget "
            "(set it for a full run)"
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
