"""``vine-mujoco report`` (the paper's figures, the results table) and ``compare``."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from vine_mujoco.cli.common import (
    add_command,
    add_no_progress,
    count,
    finite,
    need,
    path,
    positive,
    seed,
)
from vine_mujoco.config.outputs import check_output_dir, check_output_file, write_text
from vine_mujoco.config.task import SCENARIOS

FIGURE_INPUTS = ("--runs", "--fixed-goal", "--heatmap", "--histogram", "--snapshots")
"""The options of ``report`` that each draw a figure."""


def register_report(sub: argparse._SubParsersAction) -> None:
    """Add ``report`` to the subparsers ``sub``."""
    rep = add_command(
        sub,
        "report",
        run_report,
        help="the paper's figures from training runs and evaluations, and the results table",
        description="Writes PNGs to --out-dir: learning curves (steps and return per "
        "episode), fixed-goal distance decay and actions, final-error heatmap, histograms "
        "of steps and returns, and trajectory snapshots with the obstacle. --table DIR "
        "instead prints the README's results table from the evaluate JSONs in DIR "
        "(S.json, our agent; greedy-S.json and paper-S*.json if there; S = fixed-goal, "
        "varying-goal, obstacle), also written to --table-out.",
    )
    rep.add_argument("--runs", type=path, nargs="*", default=[], help="training run folders")
    rep.add_argument("--fixed-goal", type=path, default=None, help="evaluate JSON, fixed goal")
    rep.add_argument(
        "--heatmap",
        type=path,
        default=None,
        help="evaluate JSON over a grid (evaluate --goal-grid)",
    )
    rep.add_argument("--histogram", type=path, default=None, help="evaluate JSON, 100 trials")
    rep.add_argument("--snapshots", type=path, default=None, help="a model .zip (obstacle)")
    rep.add_argument(
        "--snapshot-goal",
        type=finite,
        nargs=2,
        default=(0.5, 3.0),
        metavar=("X", "Y"),
        help="the snapshots' goal (m; default 0.5 3)",
    )
    rep.add_argument(
        "--out-dir",
        type=path,
        default=Path("runs/figures"),
        help="the figures' folder (default runs/figures)",
    )
    rep.add_argument(
        "--table",
        type=path,
        default=None,
        metavar="DIR",
        help="print the results table of the evaluate JSONs in DIR (no figures)",
    )
    rep.add_argument(
        "--table-out",
        type=path,
        default=None,
        metavar="FILE",
        help="with --table: also write the table here (markdown)",
    )


def register_compare(sub: argparse._SubParsersAction) -> None:
    """Add ``compare`` to the subparsers ``sub``."""
    cmp = add_command(
        sub,
        "compare",
        run_compare,
        help="the algorithm comparison's table and learning curves, from runs or records",
        description="Per --runs NAME DIR [DIR ...] (an algorithm and its runs, one per seed: "
        "training run folders or run records .json), the mean (min-max) over the seeds of: "
        "at each --radius R, the share of the planner's goals its best model reaches on the "
        "--scenario's --episodes test goals (MuJoCo, the planner at the same R) and its "
        "median steps against the planner and the lower bound; the first step its "
        "validation success reached --target; its best validation; its training minutes. "
        "Prints the markdown table; --table, --figure (learning curves: mean and min-max "
        "band) and --json write them, --records DIR each run's record (DIR/RUN.json, "
        "committable; docs/results/compare/ holds the shipped ones).",
    )
    cmp.add_argument(
        "--runs",
        nargs="+",
        action="append",
        required=True,
        metavar="NAME DIR",
        help="an algorithm's name and its run folders or records; repeat per algorithm",
    )
    cmp.add_argument(
        "--scenario",
        choices=tuple(SCENARIOS),
        default="varying-goal",
        help="the test goals' scenario (default varying-goal)",
    )
    cmp.add_argument(
        "--radius",
        type=positive,
        action="append",
        default=[],
        metavar="R",
        help="evaluate each best model at success radius R (m); repeatable",
    )
    cmp.add_argument("--episodes", type=count, default=100, help="test goals (default 100)")
    cmp.add_argument("--seed", type=seed, default=0, help="seed of the test goals (default 0)")
    cmp.add_argument(
        "--target",
        type=finite,
        default=0.9,
        help="validation success rate (0-1] whose first step is reported (default 0.9)",
    )
    cmp.add_argument("--table", type=path, default=None, help="write the markdown table here")
    cmp.add_argument("--figure", type=path, default=None, help="write the learning curves here")
    cmp.add_argument("--json", type=path, default=None, metavar="PATH", help="write JSON here")
    cmp.add_argument(
        "--records", type=path, default=None, metavar="DIR", help="write each run's record here"
    )
    add_no_progress(cmp)


def run_report(args: argparse.Namespace) -> int:
    """Draw the figures (print their paths as JSON), or print the results table."""
    from vine_mujoco.report import make_report

    given = [
        name
        for name, value in zip(
            FIGURE_INPUTS,
            (args.runs, args.fixed_goal, args.heatmap, args.histogram, args.snapshots),
            strict=True,
        )
        if value
    ]
    if args.table is not None:
        if given:
            raise ValueError(f"--table: {given[0]} is not allowed with it (draw figures apart)")
        return _print_table(args)
    need("--table", {"--table-out": args.table_out})
    if not given:
        raise ValueError(f"give at least one of {', '.join(FIGURE_INPUTS)}, or --table DIR")
    check_output_dir(args.out_dir, "--out-dir")
    written = make_report(
        runs=args.runs,
        fixed_goal=args.fixed_goal,
        heatmap=args.heatmap,
        histogram=args.histogram,
        snapshots=args.snapshots,
        snapshot_goal=tuple(args.snapshot_goal),
        out_dir=args.out_dir,
    )
    print(json.dumps({"figures": [str(p) for p in written]}, indent=2))
    return 0


def _print_table(args: argparse.Namespace) -> int:
    from vine_mujoco.report.tables import results_table

    if args.table_out is not None:
        check_output_file(args.table_out, "--table-out")
    text = results_table(args.table)
    print(text, end="")
    if args.table_out is not None:
        write_text(args.table_out, text, name="--table-out")
    return 0


def run_compare(args: argparse.Namespace) -> int:
    """Compare the algorithms; print the table, write what was asked."""
    from vine_mujoco.config.outputs import write_json
    from vine_mujoco.report.compare import (
        check_runs,
        compare_runs,
        comparison_figure,
        comparison_table,
        write_records,
    )

    groups: dict[str, list[Path]] = {}
    for name, *dirs in args.runs:
        if name in groups:
            raise ValueError(f"--runs {name}: the name is given twice")
        groups[name] = [Path(d) for d in dirs]
    if not 0.0 < args.target <= 1.0:
        raise ValueError(f"--target must be in (0, 1], got {args.target}")
    check_runs(groups)  # before any evaluation: a record, or a finished run
    for out, flag in ((args.table, "--table"), (args.json, "--json")):
        if out is not None:
            check_output_file(out, flag)
    if args.figure is not None:
        check_output_file(args.figure, "--figure", (".png", ".pdf", ".svg"))
    if args.records is not None:
        check_output_dir(args.records, "--records")
    records: dict = {}
    result = compare_runs(
        groups,
        args.radius,
        args.scenario,
        args.episodes,
        args.seed,
        args.target,
        records,
        progress=not args.no_progress,
    )
    if args.records is not None:
        write_records(records, args.records)
    text = comparison_table(result, args.radius, args.target)
    print(text, end="")
    if args.table is not None:
        write_text(args.table, text, name="--table")
    if args.figure is not None:
        comparison_figure(result, args.figure)
    if args.json is not None:
        write_json(args.json, result, name="--json")
    return 0
