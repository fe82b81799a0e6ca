"""The algorithm comparison's table and learning-curve figure, from run folders.

    python scripts/compare_algorithms.py \\
        --runs DQN runs/dqn-s0 runs/dqn-s1 runs/dqn-s2 \\
        --runs SAC runs/sac-s0 runs/sac-s1 runs/sac-s2 \\
        --scenario varying-goal --radius 0.1 --radius 0.02 \\
        --table runs/compare.md --figure media/compare.png --json runs/compare.json

Each ``--runs`` names an algorithm and its run folders, one per seed (``vine-mujoco train
--seed K``, or the trial folders of ``vine-mujoco sweep --seeds K``). Per folder:

* from ``eval.csv``, the learning curve on the run's validation goals (its periodic
  evaluation) and the first environment step at which it reached ``--target`` (90%);
* from ``summary.json``, the training wall time;
* with ``--radius`` (repeatable), its ``best_model.zip`` evaluated by
  :func:`vine_mujoco.rl.evaluate.evaluate` at each radius R (the env's ``d_max``): the
  scenario's test goals (``--episodes`` from ``--seed``), MuJoCo, the planner run at the
  same R; the share of the planner's goals reached and the median steps against the
  planner and (without obstacles) against the continuous lower bound.

The table gives, per algorithm, the mean over seeds with the minimum and maximum; the
figure the mean learning curve with the band between the worst and best seed. A seed
that never reached the target counts as not reaching it (``-``), not as a number.

Run folders live under the git-ignored ``runs/``, so a fresh clone has none. ``--records
DIR`` writes what the comparison takes from each run folder (its learning curve, its
training minutes and its evaluations at each ``--radius``) to ``DIR/<folder name>.json``,
small enough to commit (the shipped ones are under ``docs/results/compare/``); a
``--runs`` entry may name such a record instead of a folder::

    python scripts/compare_algorithms.py --runs TD3 docs/results/compare/cmp-td3-s*.json ...
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path

import numpy as np

from vine_mujoco.config.outputs import atomic_path, check_output_file, write_json, write_text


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
    summary = json.loads((run / "summary.json").read_text())
    return float(summary["train_seconds"]) / 60.0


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


def compare(
    groups: dict[str, list[Path]],
    radii: list[float],
    scenario: str,
    episodes: int,
    seed: int,
    target: float,
    records: dict | None = None,
) -> dict:
    """The comparison's numbers per algorithm (see the module docstring).

    ``groups`` maps a name to run folders or run records; ``records`` (optional) collects
    the record of every run, by folder name.
    """
    out = {}
    for name, runs in groups.items():
        recs = [run_record(r, radii, scenario, episodes, seed) for r in runs]
        if records is not None:
            records.update({rec["run"]: rec for rec in recs})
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
        out[name] = row
    return out


def _cell(s: dict, scale: float = 1.0, fmt: str = "{:.0f}") -> str:
    if s["mean"] is None:
        return "-"
    text = f"{fmt.format(scale * s['mean'])} ({fmt.format(scale * s['min'])}-"
    text += f"{fmt.format(scale * s['max'])})"
    return text + (f", {s['missing']} never" if s["missing"] else "")


def table(result: dict, radii: list[float], target: float) -> str:
    """A markdown table of :func:`compare`'s result: mean (min-max) over seeds."""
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


def figure(result: dict, path: Path) -> None:
    """Learning curves: per algorithm the mean over seeds and the min-max band."""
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
    with atomic_path(path, "--figure") as tmp:
        fig.savefig(tmp)
    plt.close(fig)


def main() -> None:
    """The command line (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", nargs="+", action="append", required=True, metavar="NAME DIR")
    p.add_argument("--scenario", default="varying-goal")
    p.add_argument("--radius", type=float, action="append", default=[])
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--target", type=float, default=0.9)
    p.add_argument("--table", type=Path)
    p.add_argument("--figure", type=Path)
    p.add_argument("--json", type=Path)
    p.add_argument("--records", type=Path, help="write each run's record here (DIR/RUN.json)")
    args = p.parse_args()
    groups: dict[str, list[Path]] = {}
    for name, *dirs in args.runs:
        if not dirs:
            p.error(f"--runs {name}: give its run folders after the name")
        groups[name] = [Path(d) for d in dirs]
        for d in groups[name]:  # before any evaluation: a record, or a finished run
            if not (d.is_file() if d.suffix == ".json" else (d / "summary.json").is_file()):
                p.error(f"--runs {name} {d}: neither a record (.json) nor a finished run")
    if any(r <= 0 for r in args.radius):
        p.error("--radius must be > 0 (m)")
    for path, flag in ((args.table, "--table"), (args.figure, "--figure"), (args.json, "--json")):
        if path is not None:
            check_output_file(path, flag)
    if args.records is not None and args.records.exists() and not args.records.is_dir():
        p.error(f"--records {args.records}: not a folder")
    records: dict = {}
    result = compare(
        groups, args.radius, args.scenario, args.episodes, args.seed, args.target, records
    )
    if args.records is not None:
        args.records.mkdir(parents=True, exist_ok=True)
        for run, rec in records.items():
            write_json(args.records / f"{run}.json", rec)
    text = table(result, args.radius, args.target)
    print(text, end="")
    if args.table is not None:
        write_text(args.table, text)
    if args.figure is not None:
        figure(result, args.figure)
    if args.json is not None:
        write_json(args.json, result)


if __name__ == "__main__":
    main()
