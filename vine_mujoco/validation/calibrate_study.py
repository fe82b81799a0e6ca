"""A calibration's Optuna study: its sampler, its settings, its workers, resumption.

A study minimises :func:`~vine_mujoco.validation.calibrate.objective` over the fitted
parameters' ranges (:mod:`~vine_mujoco.validation.calibrate_space`), with TPE
(multivariate) or CMA-ES, seeded. It lives in a storage of
:func:`~vine_mujoco.rl.storage.open_storage` (a ``.log`` journal file or an RDB URL),
as ``vine-mujoco sweep``'s studies do, so that:

- **Several workers share it**: ``workers`` processes (this one and ``workers - 1``
  started beside it; or workers on other machines with the same study and storage) take
  trials from it until the study holds ``trials_count`` finished trials (complete, or
  failed by the simulator refusing the parameters). Worker k > 0 seeds its sampler with
  ``seed + 1000 k``, plus the number of trials the study already holds when it joins (so
  that a resumed study does not propose its finished trials' parameters again). One
  worker with a seed gives the same study every time it runs uninterrupted; several
  interleave by timing.
- **It resumes**: finished trials are never run again; a rerun of the same study goes
  on to ``trials_count``. Ctrl-C (or SIGTERM) ends a worker's running trial as failed
  and queues its parameters again; a trial whose worker died (no heartbeat for
  :data:`STALE_SECONDS`) is failed and queued again by the next worker that starts.
- **It is one calibration**: the study records its settings (the fit trials, the fitted
  parameters and ranges, the base parameters, the objective, the sampler and seed) and a
  worker with other settings is refused, naming the key that differs.

The first trial of a new study is the base parameters themselves (when they lie in the
ranges), so the best trial is never worse on the fit trials than the base.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import importlib.util
import json
import multiprocessing
import os
import signal
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import optuna
from optuna.distributions import FloatDistribution
from optuna.trial import TrialState

from vine_mujoco.rl.storage import open_storage
from vine_mujoco.rl.tuning import fail_stale_trials
from vine_mujoco.validation.calibrate import (
    OBJECTIVE,
    Calibration,
    replay_summaries,
    score,
    trials_digest,
)
from vine_mujoco.validation.calibrate_space import (
    FIT_PARAMS,
    base_values,
    outside_ranges,
    space_doc,
    with_values,
)

SAMPLERS = ("tpe", "cmaes")
"""The samplers: Optuna's ``TPESampler`` (multivariate) and ``CmaEsSampler`` (needs the
``cmaes`` package)."""
STALE_SECONDS = 120.0
"""A running trial whose heartbeat (refreshed after each replayed trial) is older than
this is taken as abandoned by a dead worker."""
WORKER_SEED_STRIDE = 1000
"""Worker k seeds its sampler with ``seed + WORKER_SEED_STRIDE * k``."""
SETTING_OPTIONS = {
    "fit": "--fit",
    "fit_params": "--fit-params",
    "trials_digest": "--trials (the fit trials' data or base poses)",
    "base_params": "--params or --scale",
    "objective": "the objective",
    "tip_weight": "--tip-weight",
    "sampler": "--sampler",
    "seed": "--seed",
}
"""Each recorded setting and the option that sets it (for the refusal's message)."""


@dataclass(frozen=True)
class StudySpec:
    """What a worker needs to join a calibration's study (picklable, for a process)."""

    name: str
    storage: str
    calibration: Calibration
    fit: tuple[str, ...]
    trials_count: int
    sampler: str
    seed: int


def check_sampler(sampler: str) -> str:
    """``sampler`` if it is one of :data:`SAMPLERS` and can be made, else a ``ValueError``."""
    if sampler not in SAMPLERS:
        raise ValueError(f"sampler must be one of {SAMPLERS}, got {sampler!r}")
    if sampler == "cmaes" and importlib.util.find_spec("cmaes") is None:
        raise ValueError("sampler: cmaes needs the cmaes package (pip install cmaes)")
    return sampler


def make_sampler(sampler: str, seed: int) -> optuna.samplers.BaseSampler:
    """The Optuna sampler ``sampler`` (:data:`SAMPLERS`) seeded with ``seed``."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        if check_sampler(sampler) == "cmaes":
            return optuna.samplers.CmaEsSampler(seed=seed, warn_independent_sampling=False)
        return optuna.samplers.TPESampler(seed=seed, multivariate=True)


def distributions(names: Sequence[str]) -> dict[str, FloatDistribution]:
    """The fitted parameters' Optuna distributions."""
    return {
        n: FloatDistribution(FIT_PARAMS[n].low, FIT_PARAMS[n].high, log=FIT_PARAMS[n].log)
        for n in names
    }


def _digest(doc: Any) -> str:
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:16]


def settings(spec: StudySpec) -> dict[str, Any]:
    """The settings a study records (:data:`SETTING_OPTIONS`' keys)."""
    c = spec.calibration
    base = c.base.to_mapping()
    base.pop("description")
    return {
        "fit": list(spec.fit),
        "fit_params": space_doc(c.fit_params),
        "trials_digest": trials_digest(c.setups(spec.fit)),
        "base_params": _digest(base),
        "objective": OBJECTIVE,
        "tip_weight": c.tip_weight,
        "sampler": spec.sampler,
        "seed": spec.seed,
    }


def _claim(study: optuna.Study, spec: StudySpec) -> bool:
    """Record the settings in a new study (True) or check an old one's (False).

    Raises:
        ValueError: ``study NAME: its KEY differs ...`` naming the option.
    """
    mine = settings(spec)
    theirs = study.user_attrs.get("vine_mujoco_calibrate")
    if theirs is None:
        if study.get_trials(deepcopy=False):
            raise ValueError(
                f"study {spec.name!r}: it holds trials that are not a calibration's; give "
                "another --study"
            )
        study.set_user_attr("vine_mujoco_calibrate", mine)
        return True
    for key, option in SETTING_OPTIONS.items():
        if theirs.get(key) != mine[key]:
            raise ValueError(
                f"study {spec.name!r}: its {key} differs from this calibration's "
                f"({theirs.get(key)} != {mine[key]}; set by {option}); give another --study, "
                "or the study's own settings"
            )
    return False


def open_study(spec: StudySpec, worker: int = 0) -> optuna.Study:
    """Create or join the study (claimed; stale trials queued again; the base queued first).

    Raises:
        ValueError: For a storage :func:`~vine_mujoco.rl.storage.open_storage` refuses, or
            a study with other settings.
    """
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    store, _ = open_storage(spec.storage, Path("."))
    try:
        study = optuna.create_study(
            study_name=spec.name,
            storage=store,
            direction="minimize",
            load_if_exists=True,
        )
    except json.JSONDecodeError:  # a journal storage's file that is no journal
        raise ValueError(
            f"storage: {spec.storage!r} is not an Optuna journal (it does not parse); give "
            "another path"
        ) from None
    # A resumed study's sampler is seeded past the trials it holds: seeded as at the
    # start, its random start-up would propose the finished trials' parameters again.
    held = len(study.get_trials(deepcopy=False))
    study.sampler = make_sampler(spec.sampler, spec.seed + WORKER_SEED_STRIDE * worker + held)
    c = spec.calibration
    if _claim(study, spec) and not outside_ranges(c.base, c.fit_params):
        values = base_values(c.base)
        start = {n: values[n] for n in c.fit_params}
        study.enqueue_trial(start, user_attrs={"base": True})
    fail_stale_trials(study, stale_seconds=STALE_SECONDS)
    return study


def finished(trial: optuna.trial.FrozenTrial) -> bool:
    """Whether a trial counts toward the budget: complete, or failed by its parameters."""
    return trial.state == TrialState.COMPLETE or (
        trial.state == TrialState.FAIL and "error" in trial.user_attrs
    )


def count_finished(study: optuna.Study) -> tuple[int, int]:
    """The study's finished trials (:func:`finished`) and its running ones."""
    trials = study.get_trials(deepcopy=False)
    return sum(finished(t) for t in trials), sum(t.state == TrialState.RUNNING for t in trials)


@contextlib.contextmanager
def _no_sigint() -> Iterator[None]:
    """Ignore Ctrl-C while the storage is told an interrupted trial's end."""
    try:
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    except ValueError:  # not the main thread: signals go elsewhere
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _beat(trial: optuna.Trial) -> None:
    trial.set_user_attr("heartbeat", time.time())


def work(study: optuna.Study, spec: StudySpec, on_trial: Callable[[], None] | None = None) -> bool:
    """Run trials until the study holds ``trials_count`` finished ones (or Ctrl-C).

    Returns:
        True when Ctrl-C (or SIGTERM) stopped it: its trial failed and queued again.
    """
    c, dists = spec.calibration, distributions(spec.calibration.fit_params)
    while True:
        done, running = count_finished(study)
        if done + running >= spec.trials_count:
            return False
        trial = study.ask(dists)
        try:
            trial.set_user_attr("heartbeat", time.time())
            params = with_values(c.base, trial.params)

            beat = functools.partial(_beat, trial)
            summaries = replay_summaries(c.setups(spec.fit), params, beat)
        except KeyboardInterrupt:
            with _no_sigint():
                study.tell(trial.number, state=TrialState.FAIL)
                study.enqueue_trial(dict(trial.params), user_attrs={"retry_of": trial.number})
            return True
        except ValueError as exc:
            trial.set_user_attr("error", " ".join(str(exc).split())[:300])
            study.tell(trial.number, state=TrialState.FAIL)
        else:
            trial.set_user_attr("trials", summaries)
            study.tell(trial.number, score(summaries, c.tip_weight))
        if on_trial is not None:
            on_trial()


def _child(spec: StudySpec, worker: int) -> None:  # pragma: no cover - runs in a process
    """A worker process: join the study and work; Ctrl-C and SIGTERM end it cleanly."""
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    warnings.simplefilter("ignore")
    try:
        work(open_study(spec, worker), spec)
    except KeyboardInterrupt:
        pass


def _stop(children: Sequence[multiprocessing.process.BaseProcess]) -> None:
    """Ask the worker processes to stop (SIGINT: each queues its trial again); wait."""
    deadline = time.monotonic() + 3.0
    for p in children:  # a terminal's Ctrl-C reached them already
        p.join(max(deadline - time.monotonic(), 0.0))
    for p in children:
        if p.is_alive() and p.pid is not None:
            os.kill(p.pid, signal.SIGINT)
    for p in children:
        p.join(30.0)
        if p.is_alive():
            p.terminate()
            p.join()


def run_study(
    spec: StudySpec, workers: int = 1, on_progress: Callable[[int], None] | None = None
) -> tuple[optuna.Study, bool]:
    """Run the study with ``workers`` processes (this one included) to its budget.

    Args:
        spec: The study.
        workers: Processes, >= 1 (``workers - 1`` are started beside this one).
        on_progress: Called with the study's finished trials after each of this
            process's trials and while waiting for the others.

    Returns:
        The study and whether Ctrl-C (or SIGTERM) stopped it before its budget.

    Raises:
        ValueError: For a bad storage or a study with other settings (before any trial),
            or a worker process that failed.
    """
    study = open_study(spec)

    def progress() -> None:
        if on_progress is not None:
            on_progress(count_finished(study)[0])

    progress()
    ctx = multiprocessing.get_context("spawn")
    children = [ctx.Process(target=_child, args=(spec, k), daemon=True) for k in range(1, workers)]
    for p in children:
        p.start()
    interrupted = False
    try:
        interrupted = work(study, spec, progress)
        while any(p.is_alive() for p in children):
            for p in children:
                p.join(0.5)
            progress()
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if interrupted:
            with _no_sigint():
                _stop(children)
    bad = [p.exitcode for p in children if p.exitcode not in (0, None)]
    progress()
    if bad and not interrupted:
        raise ValueError(f"workers: a worker process failed (exit code {bad[0]})")
    return study, interrupted


def best(study: optuna.Study) -> dict[str, Any] | None:
    """The best complete trial, None before any completed.

    Returns:
        ``number``, ``value``, ``values`` (fitted, trial units) and ``trials`` (its fit
        trials' summaries).
    """
    complete = study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
    if not complete:
        return None
    t = min(complete, key=lambda t: (t.value, t.number))
    return {
        "number": t.number,
        "value": t.value,
        "values": dict(t.params),
        "trials": t.user_attrs.get("trials", {}),
    }


def trial_rows(study: optuna.Study) -> list[dict[str, Any]]:
    """Every trial of the study: number, state, value, values, error (the JSON)."""
    return [
        {
            "number": t.number,
            "state": t.state.name,
            "value": t.value,
            "values": t.params,
            "error": t.user_attrs.get("error"),
        }
        for t in study.get_trials(deepcopy=False)
    ]
