"""scripts/compare_algorithms.py: the comparison's numbers from run folders."""

import importlib.util
import json
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "compare_algorithms.py"


@pytest.fixture(scope="module")
def compare():
    spec = importlib.util.spec_from_file_location("compare_algorithms", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _run(folder: Path, rates, seconds):
    folder.mkdir()
    rows = ["timesteps,success_rate,mean_steps,mean_return"]
    rows += [f"{25000 * (i + 1)},{r},50.0,1.0" for i, r in enumerate(rates)]
    (folder / "eval.csv").write_text("\n".join(rows) + "\n")
    (folder / "summary.json").write_text(json.dumps({"train_seconds": seconds}))
    return folder


def test_seeds_are_summarised_by_mean_min_and_max_and_the_first_step_at_the_target(
    compare, tmp_path
):
    runs = [
        _run(tmp_path / "s0", [0.5, 0.92, 0.95], 600.0),
        _run(tmp_path / "s1", [0.3, 0.85, 0.91], 1200.0),
        _run(tmp_path / "s2", [0.2, 0.4, 0.7], 1800.0),  # never reaches 90%
    ]
    result = compare.compare({"SAC": runs}, [], "varying-goal", 10, 0, 0.9)["SAC"]
    assert result["steps_to_target"] == {
        "mean": 62500.0,
        "min": 50000.0,
        "max": 75000.0,
        "missing": 1,
    }
    assert result["best_validation"]["min"] == 0.7 and result["best_validation"]["max"] == 0.95
    assert result["train_minutes"] == {"mean": 20.0, "min": 10.0, "max": 30.0, "missing": 0}
    text = compare.table({"SAC": result}, [], 0.9)
    assert "| SAC | 3 | 62,500 (50,000-75,000), 1 never | 85.3 (70.0-95.0) | 20 (10-30) |" in text
    out = tmp_path / "curves.png"
    compare.figure({"SAC": result}, out)
    assert out.stat().st_size > 10_000 and out.read_bytes()[:4] == b"\x89PNG"


def test_a_folder_without_evaluations_is_refused_by_name(compare, tmp_path):
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match="empty: no eval.csv"):
        compare.learning_curve(tmp_path / "empty")


def test_a_run_record_gives_the_same_comparison_as_its_folder(compare, tmp_path):
    runs = [
        _run(tmp_path / "s0", [0.5, 0.92, 0.95], 600.0),
        _run(tmp_path / "s1", [0.3, 0.85, 0.91], 1200.0),
    ]
    records: dict = {}
    direct = compare.compare({"SAC": runs}, [], "varying-goal", 10, 0, 0.9, records)
    assert sorted(records) == ["s0", "s1"]
    paths = []
    for name, rec in records.items():
        paths.append(tmp_path / f"{name}.json")
        paths[-1].write_text(json.dumps(rec))
    again = compare.compare({"SAC": paths}, [], "varying-goal", 10, 0, 0.9)
    assert {k: v for k, v in again["SAC"].items() if k != "runs"} == {
        k: v for k, v in direct["SAC"].items() if k != "runs"
    }
    with pytest.raises(ValueError, match="s0.json: recorded with episodes 10, asked 100"):
        compare.compare({"SAC": paths}, [], "varying-goal", 100, 0, 0.9)
    with pytest.raises(ValueError, match="s0.json: no evaluation at --radius 0.1"):
        compare.compare({"SAC": paths}, [0.1], "varying-goal", 10, 0, 0.9)
