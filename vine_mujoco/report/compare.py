"""The algorithm comparison: its table, learning-curve figure and run records.

Each algorithm is a name and its runs, one per seed: training run folders (``vine-mujoco
train --seed K``, or the trial folders of ``vine-mujoco sweep --seeds K``) or run
records. Per run (:func:`run_record`):

* from ``eval.csv``, the learning curve on the run's validation goals (its periodic
  evaluation) and the first environment step at which it reached ``target``;
* from ``summary.json``, the training wall time;
* at each success radius R of ``radii`` (the env's ``d_max``), its ``best_model.zip``
  evaluated by :func:`vine_mujoco.rl.evaluate.evaluate`: the scenario's test goals
  (``episodes`` from ``seed``), MuJoCo, the planner run at the same R; the share of the
  planner's goals reached and the median steps against the planner and (without
  obstacles) against the continuous lower bound.

:func:`comparison_table` gives, per algorithm, the mean over seeds with the minimum and
maximum; :func:`comparison_figure` the mean learning curve with the band between the worst
and best seed. A seed that never reached the target counts as not reaching it (``-``),
not as a number.

A run record (``RUN.json``, :data:`RECORD_VERSION`) holds what the comparison takes from
a run folder: its learning curve, training minutes and evaluations at each radius, small
enough to commit (the shipped ones are under ``docs/results/compare/`` and
``docs/results/obstacle-trials/``). Read back, it gives the same comparison as its
folder; written again (:func:`write_records`), the same bytes.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from vine_mujoco.config.outputs import atomic_path, check_output_dir, write_json


def learning_curve(run: Path) -> tuple[np.ndarray, np.ndarray]:
    """``(timesteps, success_rate)`` of a run's periodic evaluations (``eval.csv``)."""
    path = run / "eval.csv"
    if not path.is_file():
        raise ValueError(f"{run}: no eval.csv (not a training run folder?)")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise ValueError(f"{path}: no periodic evaluation yet")
    steps = np.array([int(r["timesteps"]) for r in rows])
    rate = np.array([float(r["success_rate"]) for r in rows])
    return steps, rate


def steps_to(steps: np.ndarray, rate: np.ndarray, target: float) -> int | None:
    """The first evaluated step whose success rate is at least ``target`` (None: never)."""
    hit = np.nonzero(rate >= target)[0]
    return int(steps[hit[0]]) if hit.size else None


def train_minutes(run: Path) -> float:
    """Training wall time of a run (``summary.json``), in minutes."""
    try:
        summary = json.loads((run / "summary.json").read_text())
        return float(summary["train_seconds"]) / 60.0
    except (OSError, ValueError, KeyError, TypeError):
        raise ValueError(f"{run}: summary.json holds no train_seconds") from None


def spread(values: list[float | None]) -> dict:
    """Mean, min and max of the values that exist, and how many are missing."""
    have = [v for v in values if v is not None and not math.isnan(v)]
    if not have:
        return {"mean": None, "min": None, "max": None, "missing": len(values)}
    return {
        "mean": float(np.mean(have)),
        "min": float(np.min(have)),
        "max": float(np.max(have)),
        "missing": len(values) - len(have),
    }


RECORD_VERSION = 1
"""Version of a run record's keys (:func:`run_record`)."""


def run_record(run: Path, radii: list[float], scenario: str, episodes: int, seed: int) -> dict:
    """What the comparison takes from a run folder, as a JSON-ready mapping.

    A path ending in ``.json`` is read as a record instead (written by ``--records``);
    it must hold the same scenario, episodes and seed and an evaluation at each radius.
    """
    if run.suffix == ".json":
        if not run.is_file():
            raise ValueError(f"{run}: no such record")
        rec = json.loads(run.read_text())
        if rec.get("version") != RECORD_VERSION:
            raise ValueError(f"{run}: not a run record of version {RECORD_VERSION}")
        asked = {"scenario": scenario, "episodes": episodes, "seed": seed}
        for key, value in asked.items():
            if rec[key] != value:
                raise ValueError(f"{run}: recorded with {key} {rec[key]!r}, asked {value!r}")
        for radius in radii:
            if f"R={radius:g}" not in rec["evaluations"]:
                raise ValueError(f"{run}: no evaluation at --radius {radius:g}")
        return rec
    steps, rate = learning_curve(run)
    trained = {}
    if (run / "config.json").is_file():  # what was trained: preset, seed, algorithm
        preset = json.loads((run / "config.json").read_text()).get("preset", {})
        trained = {
            "preset": preset.get("name"),
            "seed": preset.get("seed"),
            "algorithm": preset.get("algorithm", {}).get("name"),
            "timesteps": preset.get("timesteps"),
        }
    return {
        "version": RECORD_VERSION,
        "run": run.name,
        "trained": trained,
        "scenario": scenario,
        "episodes": episodes,
        "seed": seed,
        "curve": {"timesteps": steps.tolist(), "success_rate": rate.tolist()},
        "train_minutes": train_minutes(run),
        "evaluations": {f"R={r:g}": evaluate_run(run, scenario, r, episodes, seed) for r in radii},
    }


def evaluate_run(run: Path, scenario: str, radius: float, episodes: int, seed: int) -> dict:
    """The best model of ``run`` at success radius ``radius``: reached, step ratios."""
    from vine_mujoco.rl.evaluate import evaluate

    out = evaluate(
        str(run / "best_model.zip"),
        scenario=scenario,
        episodes=episodes,
        seed=seed,
        success_radius=radius,
        progress=False,
        keep_trajectories=False,
    )
    p = out["policy"]
    return {
        "success_rate_reachable": p["success_rate_reachable"],
        "step_ratio_to_planner": p["step_ratio_to_planner"],
        "step_ratio_to_lower_bound": p["step_ratio_to_lower_bound"],
    }


def check_runs(groups: dict[str, list[Path]]) -> None:
    """Check, before any evaluation, that every run is a record or a finished run folder.

    Raises:
        ValueError: ``runs: NAME DIR: ...`` for an algorithm without runs or a run that is
            neither a ``.json`` record nor a folder with ``summary.json``.
    """
    if not groups:
        raise ValueError("runs: give at least one algorithm: NAME DIR [DIR ...]")
    for name, runs in groups.items():
        if not runs:
            raise ValueError(f"runs: {name}: give its run folders after the name")
        for run in runs:
            if not (run.is_file() if run.suffix == ".json" else (run / "summary.json").is_file()):
                raise ValueError(f"runs: {name} {run}: neither a record (.json) nor a finished run")


def compare_runs(
    groups: dict[str, list[Path]],
    radii: list[float],
    scenario: str,
    episodes: int,
    seed: int,
    target: float,
    records: dict | None = None,
    progress: bool = False,
) -> dict:
    """The comparison's numbers per algorithm (see the module docstring).

    Args:
        groups: Algorithm name to its run folders or run records (one per seed).
        radii: Success radii R (m, > 0) the best models are evaluated at.
        scenario: The test goals' scenario (a key of ``SCENARIOS``).
        episodes: Test goals (>= 1), drawn from ``seed``.
        seed: Seed of the test goals (>= 0).
        target: The validation success rate (0-1] whose first step is reported.
        records: When given, collects every run's record by folder name.
        progress: Show a progress bar over the runs.

    Returns:
        Per algorithm: ``runs``, ``steps_to_target``, ``best_validation`` and
        ``train_minutes`` (each ``{mean, min, max, missing}``), ``curves``, and per
        radius ``R=<r>`` the spreads of ``success_rate_reachable``,
        ``step_ratio_to_planner`` and ``step_ratio_to_lower_bound``.

    Raises:
        ValueError: For a run that is no run folder or a record that does not match.
    """
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=sum(map(len, groups.values())), desc="compare", unit="run")
    out = {}
    try:
        for name, runs in groups.items():
            recs = []
            for run in runs:
                recs.append(run_record(run, radii, scenario, episodes, seed))
                if bar is not None:
                    bar.update(1)
            if records is not None:
                records.update({rec["run"]: rec for rec in recs})
            out[name] = _summary(runs, recs, radii, target)
    finally:
        if bar is not None:
            bar.close()
    return out


def _summary(runs: list[Path], recs: list[dict], radii: list[float], target: float) -> dict:
    """One algorithm's row of :func:`compare_runs` from its runs' records."""
    curves = [
        (np.array(rec["curve"]["timesteps"]), np.array(rec["curve"]["success_rate"]))
        for rec in recs
    ]
    row: dict = {
        "runs": [str(r) for r in runs],
        "steps_to_target": spread([steps_to(s, v, target) for s, v in curves]),
        "best_validation": spread([float(v.max()) for _, v in curves]),
        "train_minutes": spread([rec["train_minutes"] for rec in recs]),
        "curves": [rec["curve"] for rec in recs],
    }
    for radius in radii:
        ev = [rec["evaluations"][f"R={radius:g}"] for rec in recs]
        row[f"R={radius:g}"] = {k: spread([e[k] for e in ev]) for k in ev[0]}
    return row


def write_records(records: dict[str, dict], folder: str | Path) -> list[Path]:
    """Write each record to ``folder/<run>.json`` (atomically; an existing one replaced).

    Raises:
        ValueError: ``records: ...`` if ``folder`` cannot be a folder or written.
    """
    folder = check_output_dir(folder, "records")
    return [write_json(folder / f"{run}.json", rec, name="records") for run, rec in records.items()]


def _cell(s: dict, scale: float = 1.0, fmt: str = "{:.0f}") -> str:
    if s["mean"] is None:
        return "-"
    text = f"{fmt.format(scale * s['mean'])} ({fmt.format(scale * s['min'])}-"
    text += f"{fmt.format(scale * s['max'])})"
    return text + (f", {s['missing']} never" if s["missing"] else "")


def comparison_table(result: dict, radii: list[float], target: float) -> str:
    """A markdown table of :func:`compare_runs`' result: mean (min-max) over seeds."""
    head = ["algorithm", "seeds"]
    for r in radii:
        head += [f"reachable goals reached, R = {r:g} m (%)", f"steps / planner, R = {r:g}"]
        head += [f"steps / lower bound, R = {r:g}"]
    head += [f"steps to {100 * target:.0f}% (validation)", "best validation (%)", "minutes"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for name, row in result.items():
        cells = [name, str(len(row["runs"]))]
        for r in radii:
            ev = row[f"R={r:g}"]
            cells += [
                _cell(ev["success_rate_reachable"], 100.0, "{:.1f}"),
                _cell(ev["step_ratio_to_planner"], fmt="{:.2f}"),
                _cell(ev["step_ratio_to_lower_bound"], fmt="{:.2f}"),
            ]
        cells += [
            _cell(row["steps_to_target"], fmt="{:,.0f}"),
            _cell(row["best_validation"], 100.0, "{:.1f}"),
            _cell(row["train_minutes"]),
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def comparison_figure(result: dict, path: str | Path) -> Path:
    """Learning curves: per algorithm the mean over seeds and the min-max band (PNG etc.).

    Written atomically to ``path``; returns it.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=120)
    for name, row in result.items():
        curves = row["curves"]
        n = min(len(c["timesteps"]) for c in curves)  # the steps all seeds evaluated
        steps = np.array(curves[0]["timesteps"][:n])
        rates = np.array([c["success_rate"][:n] for c in curves]) * 100.0
        seeds = f"{len(curves)} seed" + ("s" if len(curves) != 1 else "")
        (line,) = ax.plot(steps, rates.mean(axis=0), label=f"{name} ({seeds})")
        ax.fill_between(
            steps, rates.min(axis=0), rates.max(axis=0), alpha=0.2, color=line.get_color()
        )
    ax.set_xlabel("environment steps")
    ax.set_ylabel("validation goals reached (%)")
    ax.set_ylim(0, 100)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    fig.tight_layout()
    try:
        with atomic_path(path, "figure") as tmp:
            fig.savefig(tmp)
    finally:
        plt.close(fig)
    return Path(path)
