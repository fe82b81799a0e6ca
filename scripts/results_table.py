"""Print the README's results table from evaluation JSONs (``vine-mujoco evaluate``).

    python scripts/results_table.py runs/eval

Expects ``{scenario}.json`` (our agent) and optionally ``greedy-{scenario}.json`` and
``paper-{scenario}*.json`` for scenario in fixed-goal, varying-goal, obstacle.
"""

import json
import sys
from pathlib import Path


def row(name: str, s: dict) -> str:
    def pct(x):
        return "-" if x is None else f"{100 * x:.0f}%"

    steps = s["steps"]
    med = "-" if steps["median"] is None else f"{steps['median']:.0f}"
    p90 = "-" if steps["p90"] is None else f"{steps['p90']:.0f}"
    ratio = s["step_ratio_to_planner"]
    return (
        f"| {name} | {pct(s['success_rate'])} | {pct(s['success_rate_reachable'])} | "
        f"{med} / {p90} | {'-' if ratio is None else f'{ratio:.2f}'} | "
        f"{s['return']['median']:.0f} | {s['final_distance_m']['median']:.3f} |"
    )


def main() -> None:
    folder = Path(sys.argv[1] if len(sys.argv) > 1 else "runs/eval")
    print(
        "| scenario / policy | success | success, reachable | steps median / p90 | "
        "steps / planner | return (median) | final distance (m, median) |"
    )
    print("|---|---|---|---|---|---|---|")
    for sc in ("fixed-goal", "varying-goal", "obstacle"):
        ours = json.loads((folder / f"{sc}.json").read_text())
        n, reach = ours["policy"]["episodes"], ours["reachable_goals"]
        print(f"| **{sc}** ({n} goals, {reach} reachable) | | | | | | |")
        print(row("ours", ours["policy"]))
        for path in sorted(folder.glob(f"paper-{sc}*.json")):
            run = Path(json.loads(path.read_text())["policy_name"]).parent.name
            print(row(f"paper's settings (`{run}`)", json.loads(path.read_text())["policy"]))
        greedy = folder / f"greedy-{sc}.json"
        if greedy.is_file():
            print(row("greedy", json.loads(greedy.read_text())["policy"]))
        print(row("planner", ours["planner"]))


if __name__ == "__main__":
    main()
