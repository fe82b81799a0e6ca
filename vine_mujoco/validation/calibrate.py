"""Calibration of the replay's shared physical parameters on recorded trials: set-up, score.

A calibration (``vine-mujoco calibrate``) fits the parameters named in
:mod:`~vine_mujoco.validation.calibrate_space` on the **fit** trials and reports the
result on the **test** trials, which take no part in the choice:

1. **Per-trial nuisances.** Each trial's length schedule and base pose (heading and the
   base's offset across it) come from :func:`~vine_mujoco.validation.replay.set_up`: the
   pose is fitted on the trial's first frames only (estimated length below a third of
   the final one) by a straight line through their points, before and independently of
   the shared parameters, never by the error the calibration scores.
2. **Objective** (:func:`objective`), minimised: the mean over the fit trials of each
   trial's ``mean_error_share`` (the mean over its frames of the frame's mean distance
   from the recorded points to the simulated backbone, as a share of the frame's
   length; ``vine-mujoco replay``'s number), plus ``tip_weight`` times the mean of
   their ``final_tip_error_share``, plus :data:`CROSSING_PENALTY` when, in any frame, a
   simulated backbone crosses a wall, its tip jumps
   (:func:`~vine_mujoco.validation.replay.jumped`) or it stalls (falls more than
   ``STALL_SHARE`` of the length short of the recorded one): a body through a wall, one
   that snapped off the growth's equilibrium branch, or one that cannot grow as the
   real vine did, is no fit.
3. **Search** (:mod:`~vine_mujoco.validation.calibrate_study`): an Optuna study over the
   fitted parameters, TPE or CMA-ES, resumable through its storage.

The scored frames include the first ones the base pose was fitted on: the issue's
target is the replay's mean over every frame. :func:`trial_summary` also gives
``after_fit_mean_error_share``, the mean over the frames after them.
"""

from __future__ import annotations

import dataclasses
import hashlib
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from vine_mujoco.config.replay_params import ReplayParams
from vine_mujoco.config.trial import Trial
from vine_mujoco.validation.calibrate_space import corner, parse_fit_params, with_values
from vine_mujoco.validation.replay import ReplaySetup, run, set_up, trial_params

CROSSING_PENALTY = 1.0
"""Added to the objective (a share of length: 100%) when a fit trial's simulated
backbone crosses a wall's centre line, its tip jumps or it stalls, in some frame."""
OBJECTIVE = (
    "mean over the fit trials of mean_error_share (frame-averaged mean backbone error / "
    "length) + tip_weight * mean final_tip_error_share, + 1 if a simulated backbone "
    "crosses a wall, its tip jumps or it stalls"
)
"""The objective in words (the JSON and the study's settings record it)."""


@dataclass(frozen=True)
class Calibration:
    """What a calibration fits and on what, checked: :func:`set_up_calibration`'s result."""

    trials: tuple[ReplaySetup, ...]
    """Every trial named by ``fit`` or ``test``, set up at the base parameters, in the
    folder's order."""
    fit: tuple[str, ...]
    """The fit trials' names."""
    test: tuple[str, ...]
    """The test trials' names."""
    fit_params: tuple[str, ...]
    """The fitted parameters (:data:`~vine_mujoco.validation.calibrate_space.FIT_PARAMS`)."""
    base: ReplayParams
    """The parameters the fit starts from and keeps where it fits nothing (at the scale)."""
    tip_weight: float
    """Weight of the final tip error in :func:`objective` (>= 0)."""

    def setups(self, names: Sequence[str]) -> tuple[ReplaySetup, ...]:
        """The set-ups of the trials named, in ``names``' order."""
        by_name = {s.trial.name: s for s in self.trials}
        return tuple(by_name[n] for n in names)


def parse_indices(value: str | Sequence[int], n_trials: int, name: str) -> tuple[int, ...]:
    """Trial indices, 1-based positions among ``n_trials`` trials (sorted by name).

    Args:
        value: ``"1,2,3"``, ``"1-3"``, a mix (``"1-2,5"``), or a sequence of integers.
        n_trials: How many trials were read.
        name: The parameter's name in errors (``fit``, ``test``).

    Returns:
        The 0-based indices, in the order given.

    Raises:
        ValueError: ``NAME: ...`` for an empty or malformed list, an index outside
            ``1..n_trials`` or one named twice.
    """
    out: list[int] = []
    if isinstance(value, str):
        for part in value.split(","):
            m = re.fullmatch(r"\s*(\d+)\s*(?:-\s*(\d+)\s*)?", part)
            if m is None:
                raise ValueError(
                    f"{name} must be trial numbers such as 1,2,3 or 1-3, got {value!r}"
                )
            lo, hi = int(m.group(1)), int(m.group(2) or m.group(1))
            if hi < lo:
                raise ValueError(f"{name}: the range {part.strip()!r} runs backwards")
            out.extend(range(lo, hi + 1))
    else:
        out = [int(v) for v in value]
    if not out:
        raise ValueError(f"{name} must name at least one trial, got {value!r}")
    for k in out:
        if not 1 <= k <= n_trials:
            raise ValueError(
                f"{name}: trial {k} is out of range; the folder holds trials 1..{n_trials}"
            )
    if len(set(out)) != len(out):
        raise ValueError(f"{name}: a trial is named twice in {value!r}")
    return tuple(k - 1 for k in out)


def check_tip_weight(value: float) -> float:
    """``tip_weight``, a finite number >= 0, else a ``ValueError`` naming it."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 <= value < 1e9:
        raise ValueError(f"tip_weight must be a finite number >= 0, got {value!r}")
    return float(value)


def set_up_calibration(
    trials: Sequence[Trial],
    fit: str | Sequence[int],
    test: str | Sequence[int],
    params: ReplayParams,
    *,
    fit_params: str | Sequence[str] | None = None,
    scale: float | None = None,
    fit_base: bool = True,
    file_format: str = "npz",
    tip_weight: float = 0.0,
) -> Calibration:
    """Check a calibration's inputs and set up its trials, before any fit.

    Args:
        trials: The trials read (1-based ``fit`` and ``test`` positions index them).
        fit: The fit trials (:func:`parse_indices`).
        test: The test trials, none of them a fit trial.
        params: The base parameters (the values of what is not fitted).
        fit_params: The fitted parameters (:func:`parse_fit_params`; None: the defaults).
        scale: Metres per trial unit (default ``params.scale``; trials that record
            their unit are fitted at it, :func:`~vine_mujoco.validation.replay.trial_params`).
        fit_base: Fit each trial's base pose on its first frames (False: the file's).
        file_format: The format the trials were read from.
        tip_weight: Weight of the final tip error in the objective (>= 0).

    Raises:
        ValueError: Naming the input: bad indices, fit and test sharing a trial, an
            unknown fitted parameter, a bad scale or tip weight, or a trial the simulator
            cannot hold at the base parameters or at the fitted ranges' most demanding
            ends (:func:`~vine_mujoco.validation.calibrate_space.corner`).
    """
    if not trials:
        raise ValueError("trials must hold at least one trial, got none")
    names = parse_fit_params(fit_params)
    fit_i = parse_indices(fit, len(trials), "fit")
    test_i = parse_indices(test, len(trials), "test")
    shared = sorted(set(fit_i) & set(test_i))
    if shared:
        raise ValueError(
            f"fit and test share trial {shared[0] + 1} ({trials[shared[0]].name}); a test "
            "trial takes no part in the fit"
        )
    tip_weight = check_tip_weight(tip_weight)
    used = sorted({*fit_i, *test_i})
    units = sorted({trials[k].unit for k in used}, key=lambda u: -1.0 if u is None else u)
    if len(units) > 1:
        raise ValueError(
            "the fit and test trials record different units "
            f"({', '.join('none' if u is None else f'{u:g} m' for u in units)}); a "
            "calibration fits trials of one scale"
        )
    base = trial_params(trials[used[0]], params, scale)  # the trials' own unit, if any
    edge = corner(base, names)
    setups = []
    for k in used:
        setups.append(set_up(trials[k], base, fit=fit_base, file_format=file_format))
        set_up(trials[k], edge, fit=fit_base, file_format=file_format)
    return Calibration(
        trials=tuple(setups),
        fit=tuple(trials[k].name for k in fit_i),
        test=tuple(trials[k].name for k in test_i),
        fit_params=names,
        base=base,
        tip_weight=tip_weight,
    )


def trial_summary(result: dict[str, Any]) -> dict[str, Any]:
    """A replayed trial's numbers as a calibration reports them (shares of length).

    Returns:
        ``mean_error_share``, ``after_fit_mean_error_share`` (the frames after those the
        base pose was fitted on; the same as the first when nothing was fitted),
        ``final_tip_error_share``, ``max_error_share``, ``frames``, ``stalled_frames``,
        ``crossing_frames``, ``jump_frames``, ``unconverged``.
    """
    s = result["summary"]
    skip = result["base"]["fit_frames"]
    later = result["frames"][skip:] or result["frames"][-1:]
    keys = ("frames", "stalled_frames", "crossing_frames", "jump_frames", "unconverged")
    return {
        "mean_error_share": s["mean_error_share"],
        "after_fit_mean_error_share": float(np.mean([f["mean_error_share"] for f in later])),
        "final_tip_error_share": s["final_tip_error_share"],
        "max_error_share": s["max_error_share"],
        **{k: s[k] for k in keys},
    }


def replay_summaries(
    setups: Sequence[ReplaySetup],
    params: ReplayParams,
    on_trial: Callable[[], None] | None = None,
) -> dict[str, dict[str, Any]]:
    """Replay ``setups`` with ``params`` (at their scale); each trial's :func:`trial_summary`.

    Raises:
        ValueError: Naming the trial, for parameters the simulator refuses on it.
    """
    out = {}
    for s in setups:
        out[s.trial.name] = trial_summary(run(dataclasses.replace(s, params=params), points=False))
        if on_trial is not None:
            on_trial()
    return out


def score(summaries: dict[str, dict[str, Any]], tip_weight: float) -> float:
    """The objective of the module docstring from the fit trials' summaries."""
    rows = list(summaries.values())
    value = float(np.mean([r["mean_error_share"] for r in rows]))
    value += tip_weight * float(np.mean([r["final_tip_error_share"] for r in rows]))
    if any(r["crossing_frames"] or r["jump_frames"] or r["stalled_frames"] for r in rows):
        value += CROSSING_PENALTY
    return value


def objective(
    calibration: Calibration, values: dict[str, float], fit: Sequence[str]
) -> tuple[float, dict[str, dict[str, Any]]]:
    """The objective of the fitted ``values`` (trial units) on the trials named ``fit``.

    Returns:
        The value and each fit trial's :func:`trial_summary`.

    Raises:
        ValueError: For values out of range, or parameters the simulator refuses.
    """
    params = with_values(calibration.base, values)
    summaries = replay_summaries(calibration.setups(fit), params)
    return score(summaries, calibration.tip_weight), summaries


def trials_digest(setups: Sequence[ReplaySetup]) -> str:
    """A digest of the trials' data and their lengths and base poses (a study's settings)."""
    h = hashlib.sha256()
    for s in setups:
        t = s.trial
        h.update(t.name.encode())
        for frame in t.frames:
            h.update(np.ascontiguousarray(frame, dtype=np.float64).tobytes())
        h.update(np.asarray(t.walls, dtype=np.float64).tobytes())
        h.update(np.asarray(t.circles, dtype=np.float64).tobytes())
        h.update(np.asarray(s.base.base, dtype=np.float64).tobytes())
    return h.hexdigest()[:16]
