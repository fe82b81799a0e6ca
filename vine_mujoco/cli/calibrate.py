"""``vine-mujoco calibrate``: the replay's shared physical parameters fitted to recorded trials."""

from __future__ import annotations

import argparse
import json
import signal
import sys
from pathlib import Path
from typing import Any

from vine_mujoco.cli.common import (
    add_command,
    add_no_progress,
    check_output_files,
    count,
    interrupted,
    path,
    seed,
)
from vine_mujoco.cli.replay import scale_arg
from vine_mujoco.config.outputs import write_text
from vine_mujoco.config.replay_params import ReplayParams, load_params, write_params
from vine_mujoco.config.trial_files import TRIAL_FORMATS

DEFAULT_TRIALS = 300
"""Default ``--trials-count``: finished trials per study."""


def register_calibrate(sub: argparse._SubParsersAction) -> None:
    """Add ``calibrate`` to the subparsers ``sub``."""
    from vine_mujoco.validation.calibrate_space import DEFAULT_FIT, FIT_PARAMS

    cal = add_command(
        sub,
        "calibrate",
        run_calibrate,
        help="fit the replay's shared physical parameters to recorded trials",
        description="Fits the parameters --fit-params on the --fit trials with an Optuna "
        "study (TPE or CMA-ES) that minimises the mean over them of the frame-averaged mean "
        "backbone error as a share of length (replay's mean_error_share; + --tip-weight "
        "times the final tip error share; + 1 when a simulated body crosses a wall, its tip "
        "jumps or it stalls); each "
        "trial's base pose is fitted on its first frames only (docs/trials.md). Then replays "
        "the fit and --test trials with the base and the fitted parameters, and with "
        "--leave-one-out tests every trial on a fit over the others. The study lives in "
        "--storage and resumes: a rerun with the same --study goes on to --trials-count "
        "finished trials; one with other settings is refused. Writes --out (a parameter file "
        "replay --params reads), --json and --table, each replaced when the command "
        "succeeds. Ctrl-C stops it (exit code 130); rerun to continue.",
    )
    cal.add_argument("--trials", type=path, required=True, metavar="DIR", help="a trial folder")
    cal.add_argument(
        "--format", choices=TRIAL_FORMATS, default="diffvine", help="trial format (diffvine)"
    )
    cal.add_argument(
        "--fit",
        required=True,
        metavar="LIST",
        help="the fit trials: positions among the folder's trials sorted by name, 1-based "
        "(1,2,3 or 1-3)",
    )
    cal.add_argument(
        "--test", required=True, metavar="LIST", help="the test trials (none of --fit's)"
    )
    cal.add_argument(
        "--fit-params",
        default=None,
        metavar="NAMES",
        help=f"comma-separated, of {', '.join(FIT_PARAMS)} (default {','.join(DEFAULT_FIT)}; "
        "ranges in vine_mujoco.validation.calibrate_space, lengths in trial units)",
    )
    cal.add_argument(
        "--params",
        default=None,
        metavar="FILE",
        help="the base parameters: what is not fitted, and the study's first trial "
        "(default: replay's defaults)",
    )
    cal.add_argument(
        "--scale", type=scale_arg, default=None, metavar="S", help="metres per trial unit"
    )
    cal.add_argument("--file-base", action="store_true", help="use the files' base poses (no fit)")
    cal.add_argument(
        "--tip-weight",
        type=float,
        default=0.0,
        metavar="W",
        help="weight of the mean final tip error share in the objective (default 0)",
    )
    cal.add_argument(
        "--trials-count",
        type=count,
        default=DEFAULT_TRIALS,
        metavar="N",
        help=f"finished trials each study runs to (default {DEFAULT_TRIALS})",
    )
    cal.add_argument("--sampler", choices=("tpe", "cmaes"), default="tpe", help="default tpe")
    cal.add_argument("--seed", type=seed, default=0, help="the sampler's seed (default 0)")
    cal.add_argument(
        "--study", default="calibrate", help="the study's name (default calibrate; joined)"
    )
    cal.add_argument(
        "--storage", required=True, metavar="S", help="RDB URL or PATH.log (a journal file)"
    )
    cal.add_argument(
        "--workers", type=count, default=1, help="processes per study, this one included"
    )
    cal.add_argument(
        "--leave-one-out",
        action="store_true",
        help="also test each trial of --fit and --test on a fit over all the others "
        "(studies STUDY.loo-TRIAL)",
    )
    cal.add_argument(
        "--out", type=path, required=True, metavar="PARAMS.yaml", help="the fitted parameters"
    )
    cal.add_argument("--json", type=path, required=True, metavar="PATH", help="the whole document")
    cal.add_argument("--table", type=path, default=None, metavar="PATH.md", help="the tables")
    add_no_progress(cal)


def _check_outputs(args: argparse.Namespace) -> None:
    outputs = {
        "--out": (args.out, (".yaml", ".yml")),
        "--json": (args.json, (".json",)),
        "--table": (args.table, (".md",)),
    }
    taken = {} if "://" in args.storage else {Path(args.storage).resolve(): "--storage"}
    check_output_files(outputs, taken)


def _note_base_outside(c: Any) -> None:
    """Say on stderr when the base parameters lie outside the fitted ranges.

    The study then starts from a sampled trial, not from them.
    """
    from vine_mujoco.validation.calibrate_space import FIT_PARAMS, base_values, outside_ranges

    values = base_values(c.base)
    out = [
        f"{n} {values[n]:.4g} not in [{FIT_PARAMS[n].low:g}, {FIT_PARAMS[n].high:g}] "
        f"{FIT_PARAMS[n].unit}".rstrip()
        for n in outside_ranges(c.base, c.fit_params)
    ]
    if out:
        print(
            "vine-mujoco calibrate: the base parameters lie outside the fitted ranges "
            f"({'; '.join(out)}): the study does not start from them",
            file=sys.stderr,
        )


def run_calibrate(args: argparse.Namespace) -> int:
    """Calibrate; write --out, --json, --table; print the summary (130 after Ctrl-C)."""
    from vine_mujoco.config.trial_files import read_trials
    from vine_mujoco.report.calibrate import calibration_tables
    from vine_mujoco.rl.storage import open_storage
    from vine_mujoco.validation.calibrate import set_up_calibration
    from vine_mujoco.validation.calibrate_run import calibrate, check_study_args
    from vine_mujoco.validation.calibrate_study import check_sampler

    _check_outputs(args)
    check_study_args(args.study, args.trials_count, args.workers, args.seed)
    check_sampler(args.sampler)
    open_storage(args.storage, Path("."))  # a bad storage is told before any work
    base = ReplayParams() if args.params is None else load_params(args.params)
    trials = read_trials(args.trials, args.format)
    c = set_up_calibration(
        trials,
        args.fit,
        args.test,
        base,
        fit_params=args.fit_params,
        scale=args.scale,
        fit_base=not args.file_base,
        file_format=args.format,
        tip_weight=args.tip_weight,
    )
    _note_base_outside(c)
    bar = None
    if not args.no_progress:
        from tqdm import tqdm

        folds = len(c.trials) if args.leave_one_out else 0
        total = args.trials_count * (1 + folds)
        bar = tqdm(total=total, desc="calibrate", unit="trial", leave=False, file=sys.stderr)

    def progress(done: int, total: int) -> None:
        bar.total = total
        bar.n = done
        bar.refresh()

    previous = signal.signal(signal.SIGTERM, signal.default_int_handler)
    try:
        doc, params = calibrate(
            c,
            study=args.study,
            storage=args.storage,
            trials_count=args.trials_count,
            sampler=args.sampler,
            seed=args.seed,
            workers=args.workers,
            leave_one_out=args.leave_one_out,
            on_progress=None if bar is None else progress,
        )
    finally:
        signal.signal(signal.SIGTERM, previous)
        if bar is not None:
            bar.close()
    doc = {"trials_folder": str(args.trials), **doc}
    split = doc["split"]
    short = {
        "study": doc["study"],
        "best": {k: v for k, v in (split.get("best") or {}).items() if k != "trials"},
        "means": split.get("means"),
        "interrupted": doc["interrupted"],
        "seconds": doc["seconds"],
    }
    if doc.get("leave_one_out"):
        short["leave_one_out"] = {
            f["test"][0]: {k: v["test"] for k, v in f["means"].items()}
            for f in doc["leave_one_out"]
            if "means" in f
        }
    print(json.dumps(short, indent=2))
    if params is None:
        return interrupted(
            "vine-mujoco calibrate: interrupted; the finished trials are in the study: continue "
            "with the same --study and --storage"
        )
    write_params(args.out, params)
    if args.table is not None:
        write_text(args.table, calibration_tables(doc), "--table")
    write_text(args.json, json.dumps(doc, indent=1) + "\n", "--json")
    return 0
