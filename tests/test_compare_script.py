"""vine-mujoco compare (vine_mujoco.report.compare): the comparison's numbers from run folders."""

import json
import re
from pathlib import Path

import pytest

from tests.helpers import cli
from vine_mujoco.report import compare

ROOT = Path(__file__).resolve().parents[1]
RECORDS = ROOT / "docs" / "results" / "compare"
TRIALS = ROOT / "docs" / "results" / "obstacle-trials"


def _run(folder: Path, rates, seconds):
    folder.mkdir()
    rows = ["timesteps,success_rate,mean_steps,mean_return"]
    rows += [f"{25000 * (i + 1)},{r},50.0,1.0" for i, r in enumerate(rates)]
    (folder / "eval.csv").write_text("\n".join(rows) + "\n")
    (folder / "summary.json").write_text(json.dumps({"train_seconds": seconds}))
    return folder


def test_seeds_are_summarised_by_mean_min_and_max_and_the_first_step_at_the_target(tmp_path):
    runs = [
        _run(tmp_path / "s0", [0.5, 0.92, 0.95], 600.0),
        _run(tmp_path / "s1", [0.3, 0.85, 0.91], 1200.0),
        _run(tmp_path / "s2", [0.2, 0.4, 0.7], 1800.0),  # never reaches 90%
    ]
    result = compare.compare_runs({"SAC": runs}, [], "varying-goal", 10, 0, 0.9)["SAC"]
    assert result["steps_to_target"] == {
        "mean": 62500.0,
        "min": 50000.0,
        "max": 75000.0,
        "missing": 1,
    }
    assert result["best_validation"]["min"] == 0.7 and result["best_validation"]["max"] == 0.95
    assert result["train_minutes"] == {"mean": 20.0, "min": 10.0, "max": 30.0, "missing": 0}
    text = compare.comparison_table({"SAC": result}, [], 0.9)
    assert "| SAC | 3 | 62,500 (50,000-75,000), 1 never | 85.3 (70.0-95.0) | 20 (10-30) |" in text
    out = tmp_path / "curves.png"
    compare.comparison_figure({"SAC": result}, out)
    assert out.stat().st_size > 10_000 and out.read_bytes()[:4] == b"\x89PNG"


def test_a_folder_without_evaluations_is_refused_by_name(tmp_path):
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match="empty: no eval.csv"):
        compare.learning_curve(tmp_path / "empty")


def test_a_run_record_gives_the_same_comparison_as_its_folder(tmp_path):
    runs = [
        _run(tmp_path / "s0", [0.5, 0.92, 0.95], 600.0),
        _run(tmp_path / "s1", [0.3, 0.85, 0.91], 1200.0),
    ]
    records: dict = {}
    direct = compare.compare_runs({"SAC": runs}, [], "varying-goal", 10, 0, 0.9, records)
    assert sorted(records) == ["s0", "s1"]
    paths = compare.write_records(records, tmp_path / "records")
    again = compare.compare_runs({"SAC": paths}, [], "varying-goal", 10, 0, 0.9)
    assert {k: v for k, v in again["SAC"].items() if k != "runs"} == {
        k: v for k, v in direct["SAC"].items() if k != "runs"
    }
    with pytest.raises(ValueError, match="s0.json: recorded with episodes 10, asked 100"):
        compare.compare_runs({"SAC": paths}, [], "varying-goal", 100, 0, 0.9)
    with pytest.raises(ValueError, match="s0.json: no evaluation at --radius 0.1"):
        compare.compare_runs({"SAC": paths}, [0.1], "varying-goal", 10, 0, 0.9)


def _results_table(heading_line: str) -> str:
    """The markdown table that follows ``heading_line``'s code block in docs/results.md."""
    text = (ROOT / "docs" / "results.md").read_text()
    assert text.count(heading_line) == 1, heading_line
    start = text.index(heading_line)
    block = text[start:].split("\n\n")[1]  # the table after the command's code block
    assert block.startswith("| algorithm"), block[:80]
    return block + "\n"


@pytest.mark.parametrize(
    "args, command",
    [
        (
            ["--runs", "DQN", "cmp-dqn-s*", "--runs", "TD3", "cmp-td3-s*", "--runs", "SAC",
             "cmp-sac-s?", "--runs", "DDPG", "cmp-ddpg-s?", "--runs", "TQC", "cmp-tqc-s*",
             "--radius", "0.1", "--radius", "0.02"],
            "--radius 0.1 --radius 0.02 --table T.md --figure media/compare.png",
        ),
        (
            ["--runs", "SAC", "cmp-sac-obst-s*", "--runs", "DDPG", "cmp-ddpg-obst-s*",
             "--scenario", "obstacle", "--radius", "0.1"],
            "--scenario obstacle --radius 0.1 --table T2.md",
        ),
    ],
)  # fmt: skip
def test_compare_redraws_the_results_tables_from_the_committed_records(
    args, command, tmp_path, capsys
):
    argv = []
    for a in args:
        argv += sorted(map(str, RECORDS.glob(f"{a}.json"))) if "*" in a or "?" in a else [a]
    table = tmp_path / "t.md"
    code, err = cli(["compare", *argv, "--table", table, "--json", tmp_path / "c.json",
                     "--figure", tmp_path / "c.png", "--no-progress"], capsys)  # fmt: skip
    assert code == 0, err
    assert table.read_text() == _results_table(command)
    assert (tmp_path / "c.png").read_bytes()[:4] == b"\x89PNG"
    doc = json.loads((tmp_path / "c.json").read_text())
    assert list(doc) == [argv[i + 1] for i, a in enumerate(argv) if a == "--runs"]


@pytest.mark.parametrize(
    "folder, pattern, scenario, radii",
    [
        (RECORDS, r"cmp-(dqn|td3|sac|ddpg|tqc)-s\d", "varying-goal", ["0.1", "0.02"]),
        (RECORDS, r"cmp-(sac|ddpg)-obst-s\d", "obstacle", ["0.1"]),
        (TRIALS, r".*", "obstacle", ["0.1"]),
    ],
)
def test_records_written_again_are_the_committed_bytes(
    folder, pattern, scenario, radii, tmp_path, capsys
):
    paths = sorted(p for p in folder.glob("*.json") if re.fullmatch(pattern, p.stem))
    assert paths
    radius = [a for r in radii for a in ("--radius", r)]
    out = tmp_path / "records"
    code, err = cli(["compare", "--runs", "ALL", *paths, "--scenario", scenario, *radius,
                     "--records", out, "--no-progress"], capsys)  # fmt: skip
    assert code == 0, err
    for p in paths:
        assert (out / p.name).read_bytes() == p.read_bytes(), p.name


@pytest.mark.parametrize(
    "args, message",
    [
        (["--runs", "SAC"], "--runs: SAC: give its run folders after the name"),
        (["--runs", "SAC", "nowhere"], "--runs: SAC nowhere: neither a record (.json) nor a"),
        (["--runs", "SAC", "REC", "--runs", "SAC", "REC"], "--runs SAC: the name is given twice"),
        (["--runs", "SAC", "REC", "--radius", "0"], "argument --radius: expected a number > 0"),
        (["--runs", "SAC", "REC", "--target", "1.5"], "--target must be in (0, 1]"),
        (["--runs", "SAC", "REC", "--scenario", "maze"], "argument --scenario: invalid choice"),
        (["--runs", "SAC", "REC", "--records", "FILE"], "--records: "),
        (["--runs", "SAC", "REC", "--figure", "c.txt"], "--figure must end in one of"),
        (["--runs", "SAC", "REC", "--radius", "0.3"], "no evaluation at --radius 0.3"),
    ],
)  # fmt: skip
def test_bad_compare_input_is_a_one_line_error_before_any_work(args, message, tmp_path, capsys):
    (tmp_path / "FILE").write_text("a file")
    subst = {"REC": RECORDS / "cmp-sac-s0.json", "FILE": tmp_path / "FILE"}
    code, err = cli(["compare", *[subst.get(a, a) for a in args], "--no-progress"], capsys)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err
