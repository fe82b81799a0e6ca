"""A whole calibration: the fit/test split, leave-one-out, and the document they give.

:func:`calibrate` runs the split's study on the fit trials
(:mod:`~vine_mujoco.validation.calibrate_study`), replays the fit and test trials with
the base parameters and with the best trial's, and with ``leave_one_out`` does the same
for every trial of the calibration on a study fitted over all the others (each such
study named ``STUDY.loo-TRIAL``, in the same storage, with the same budget). Nothing of a
test trial enters its own fit.
"""

from __future__ import annotations

import dataclasses
import re
import time
from collections.abc import Callable
from typing import Any

from vine_mujoco.config.replay_params import ReplayParams
from vine_mujoco.rl.storage import masked_url
from vine_mujoco.validation.calibrate import (
    CROSSING_PENALTY,
    OBJECTIVE,
    Calibration,
    replay_summaries,
    score,
)
from vine_mujoco.validation.calibrate_space import base_values, space_doc, with_values
from vine_mujoco.validation.calibrate_study import (
    StudySpec,
    best,
    check_sampler,
    run_study,
    trial_rows,
)


def check_study_args(study: str, trials_count: int, workers: int, seed: int) -> None:
    """Refuse a bad study name, trial count, worker count or seed (one line each)."""
    if not isinstance(study, str) or not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9._-]*", study):
        raise ValueError(
            f"study must be a name of letters, digits, '.', '_' and '-', got {study!r}"
        )
    for name, value, low in (("trials_count", trials_count, 1), ("workers", workers, 1)):
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")


def _mean(rows: dict[str, dict[str, Any]], key: str) -> float:
    return sum(r[key] for r in rows.values()) / len(rows)


def _fit(
    c: Calibration,
    spec: StudySpec,
    workers: int,
    on_progress: Callable[[int], None] | None,
    held_out: tuple[str, ...],
) -> dict[str, Any]:
    """Run one study and replay its fit and held-out trials with the base and the best."""
    study, interrupted = run_study(spec, workers, on_progress)
    top = best(study)
    out: dict[str, Any] = {
        "study": spec.name,
        "fit": list(spec.fit),
        "test": list(held_out),
        "interrupted": interrupted,
        "trials": trial_rows(study),
        "best": top,
    }
    if interrupted or top is None:
        return out
    fitted = with_values(c.base, top["values"])
    rows = {}
    for label, params in (("base", c.base), ("fitted", fitted)):
        rows[label] = {
            "fit": replay_summaries(c.setups(spec.fit), params),
            "test": replay_summaries(c.setups(held_out), params) if held_out else {},
        }
    out["replays"] = rows
    out["fit_score"] = {k: score(v["fit"], c.tip_weight) for k, v in rows.items()}
    out["params"] = fitted
    return out


def _means(replays: dict[str, Any]) -> dict[str, Any]:
    keys = ("mean_error_share", "after_fit_mean_error_share", "final_tip_error_share")
    return {
        label: {
            part: {k: _mean(rows, k) for k in keys} if rows else {} for part, rows in parts.items()
        }
        for label, parts in replays.items()
    }


def calibrate(
    c: Calibration,
    *,
    study: str,
    storage: str,
    trials_count: int,
    sampler: str = "tpe",
    seed: int = 0,
    workers: int = 1,
    leave_one_out: bool = False,
    description: str = "",
    on_progress: Callable[[int, int], None] | None = None,
) -> tuple[dict[str, Any], ReplayParams | None]:
    """Fit the shared parameters on the fit trials and report them on the test trials.

    Args:
        c: From :func:`~vine_mujoco.validation.calibrate.set_up_calibration`.
        study: The split's study name; leave-one-out's are ``STUDY.loo-TRIAL``.
        storage: A ``.log`` journal path or an RDB URL (shared by every study).
        trials_count: Finished trials each study runs to (a resumed study goes on).
        sampler: ``tpe`` or ``cmaes``.
        seed: The samplers' seed.
        workers: Processes per study (this one included).
        leave_one_out: Also test every trial of ``c`` (fit and test) on a fit over all the
            others.
        description: The fitted parameters' description (default: what they were
            fitted on).
        on_progress: Called with (finished trials over every study so far, the total).

    Returns:
        The document (the JSON of ``vine-mujoco calibrate``) and the split's fitted
        parameters (None when interrupted before a trial completed, or when
        interrupted at all: ``doc["interrupted"]``).

    Raises:
        ValueError: For bad arguments, a bad storage or a study with other settings,
            before its first trial.
    """
    check_study_args(study, trials_count, workers, seed)
    check_sampler(sampler)
    start = time.perf_counter()
    folds = [s.trial.name for s in c.trials] if leave_one_out else []
    total = trials_count * (1 + len(folds))

    def progress(offset: int) -> Callable[[int], None] | None:
        if on_progress is None:
            return None
        return lambda n: on_progress(offset + min(n, trials_count), total)

    spec = StudySpec(study, str(storage), c, c.fit, trials_count, sampler, seed)
    split = _fit(c, spec, workers, progress(0), c.test)
    doc: dict[str, Any] = {
        "study": study,
        "storage": masked_url(str(storage)),
        "scale": c.base.scale,
        "fit_params": space_doc(c.fit_params),
        "base_values": {n: base_values(c.base)[n] for n in c.fit_params},
        "objective": OBJECTIVE,
        "crossing_penalty": CROSSING_PENALTY,
        "tip_weight": c.tip_weight,
        "sampler": sampler,
        "seed": seed,
        "trials_count": trials_count,
        "workers": workers,
        "base_params": c.base.to_mapping(),
    }
    params = split.pop("params", None)
    if "replays" in split:
        split["means"] = _means(split["replays"])
    doc["split"] = split
    interrupted = split["interrupted"]
    loo = []
    for k, name in enumerate(folds):
        if interrupted:
            break
        others = tuple(n for n in folds if n != name)
        fold_spec = dataclasses.replace(spec, name=f"{study}.loo-{name}", fit=others)
        fold = _fit(c, fold_spec, workers, progress(trials_count * (k + 1)), (name,))
        fold.pop("params", None)
        if "replays" in fold:
            fold["means"] = _means(fold["replays"])
        interrupted = fold["interrupted"]
        loo.append(fold)
    if leave_one_out:
        doc["leave_one_out"] = loo
    doc["interrupted"] = interrupted
    doc["seconds"] = time.perf_counter() - start
    if interrupted or params is None:
        return doc, None
    if not description:
        top = split["best"]
        description = (
            f"Fitted by vine-mujoco calibrate on trials {', '.join(c.fit)} (study {study!r}, "
            f"{trials_count} trials, {sampler} seed {seed}; fitted {', '.join(c.fit_params)}): "
            f"objective {top['value']:.5f} on them, base {split['fit_score']['base']:.5f}"
        )
    params = dataclasses.replace(params, description=description)
    doc["params"] = params.to_mapping()
    return doc, params
