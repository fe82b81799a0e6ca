"""``vine-mujoco replay``: recorded vine trials replayed in the simulator, and its errors."""

from __future__ import annotations

import argparse
import json
import sys

from vine_mujoco.cli.common import add_command, add_no_progress, check_output_files, path
from vine_mujoco.config.outputs import write_text
from vine_mujoco.config.replay_params import (
    DEFAULT_SCALE,
    ReplayParams,
    load_params,
    parse_scale,
    shipped_params,
)
from vine_mujoco.config.trial_files import TRIAL_FORMATS


def scale_arg(text: str) -> float:
    """An argparse type: a scale, m per trial unit, as a number or ``1/N``."""
    try:
        return parse_scale(text, "--scale")
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc).removeprefix("--scale ")) from None


def register_replay(sub: argparse._SubParsersAction) -> None:
    """Add ``replay`` to the subparsers ``sub``."""
    rep = add_command(
        sub,
        "replay",
        run_replay,
        help="replay recorded vine trials in the simulator and measure its errors",
        description="Each trial's length over time is estimated from its points; a MuJoCo "
        "vine with the trial's walls, its base pose fitted on the first frames, grows to "
        "each frame's length with zero curvature, and its backbone is compared with the "
        "recorded points (vine_mujoco.validation.replay, docs/trials.md). Writes a JSON "
        "document (per trial per frame, per-trial and overall summaries) and prints the "
        "summaries; --json, --table, --video and --figure are replaced when the command "
        "succeeds.",
    )
    rep.add_argument(
        "--trials",
        type=path,
        required=True,
        metavar="DIR",
        help="a folder of trials: DiffVine trial folders (each holding points.npy and "
        "tf_walls.npy; or DIR is one) or *.npz trial files, per --format",
    )
    rep.add_argument(
        "--format",
        choices=TRIAL_FORMATS,
        default="diffvine",
        help="the trials' file format (default diffvine)",
    )
    rep.add_argument(
        "--scale",
        type=scale_arg,
        default=None,
        metavar="S",
        help="metres per trial unit, a number or 1/N (default: the parameters' scale, "
        f"1/{1 / DEFAULT_SCALE:.0f} for the defaults); the parameters' lengths are "
        "multiplied by S / their scale",
    )
    rep.add_argument(
        "--params",
        default=None,
        metavar="FILE",
        help="the physical parameters: a YAML file, or a shipped file by its name (shipped: "
        f"{', '.join(shipped_params())}) or as models/calibration/NAME.yaml (without it: "
        "the defaults, those of the shipped default; docs/trials.md)",
    )
    rep.add_argument(
        "--file-base",
        action="store_true",
        help="use the base pose of the trial's file as it is (default: fit the heading "
        "and base offset on the first frames)",
    )
    rep.add_argument(
        "--json",
        type=path,
        required=True,
        metavar="PATH",
        help="write the JSON document here (per trial per frame, and the summaries)",
    )
    rep.add_argument(
        "--table", type=path, default=None, metavar="PATH.md", help="write the summary table"
    )
    rep.add_argument(
        "--video",
        type=path,
        default=None,
        metavar="PATH.mp4",
        help="write the overlay video (recorded points over the simulated body; .mp4 or "
        ".gif), one trial after another",
    )
    rep.add_argument(
        "--figure",
        type=path,
        default=None,
        metavar="PATH.png",
        help="write a figure of every trial's final frame (.png, .pdf or .svg)",
    )
    add_no_progress(rep, "the progress bars")


def _check_outputs(args: argparse.Namespace) -> None:
    from vine_mujoco.report.replay import FIGURE_SUFFIXES, VIDEO_SUFFIXES

    outputs = {"--json": (args.json, (".json",)), "--table": (args.table, (".md",))}
    outputs["--video"] = (args.video, VIDEO_SUFFIXES)
    outputs["--figure"] = (args.figure, FIGURE_SUFFIXES)
    check_output_files(outputs)


def _bar(show: bool, total: int, desc: str):
    if not show:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="frame", leave=False, file=sys.stderr)


def run_replay(args: argparse.Namespace) -> int:
    """Replay the trials; write the JSON (and table, video, figure), print the summaries."""
    from vine_mujoco.config.trial_files import read_trials
    from vine_mujoco.validation.replay import replay_trials

    _check_outputs(args)
    params = ReplayParams() if args.params is None else load_params(args.params)
    trials = read_trials(args.trials, args.format)
    total = sum(t.n_frames for t in trials)
    bar = _bar(not args.no_progress, total, "replay")
    try:
        doc = replay_trials(
            trials,
            params,
            scale=args.scale,
            fit=not args.file_base,
            file_format=args.format,
            on_frame=None if bar is None else (lambda _t: bar.update()),
        )
    finally:
        if bar is not None:
            bar.close()
    doc = {"trials_folder": str(args.trials), **doc}
    if args.video is not None:
        from vine_mujoco.report.replay import write_replay_video

        bar = _bar(not args.no_progress, total, "video")
        try:
            write_replay_video(
                args.video, trials, doc, on_frame=None if bar is None else bar.update
            )
        finally:
            if bar is not None:
                bar.close()
    if args.figure is not None:
        from vine_mujoco.report.replay import write_replay_figure

        write_replay_figure(args.figure, trials, doc)
    if args.table is not None:
        from vine_mujoco.report.replay import replay_table

        write_text(args.table, replay_table(doc), "--table")
    write_text(args.json, json.dumps(doc) + "\n", "--json")  # compact: a point per number
    summary = {
        "scale": doc["scale"],
        "trials": {t["name"]: {**t["summary"], "base": t["base"]} for t in doc["trials"]},
        "summary": doc["summary"],
    }
    print(json.dumps(summary, indent=2))
    return 0
