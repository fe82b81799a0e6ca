"""The README's results table, from a folder of ``vine-mujoco evaluate --json`` documents.

Per scenario S of :data:`TABLE_SCENARIOS` the folder holds ``S.json`` (our agent) and
optionally ``paper-S*.json`` (runs of the paper's settings, named by their model's
folder) and ``greedy-S.json``; the table gives a header row per scenario, then ours,
the paper's runs, greedy and the planner (from ``S.json``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

TABLE_SCENARIOS = ("fixed-goal", "varying-goal", "obstacle")
"""The scenarios of the results table, in its order."""
HEADER = (
    "| scenario / policy | success | success, reachable | steps median / p90 | "
    "steps / planner | return (median) | final distance (m, median) |\n"
    "|---|---|---|---|---|---|---|\n"
)


def _pct(x: float | None) -> str:
    return "-" if x is None else f"{100 * x:.0f}%"


def table_row(name: str, s: dict[str, Any]) -> str:
    """One markdown row of a policy's summary (``evaluate``'s ``policy`` or ``planner``)."""
    steps = s["steps"]
    med = "-" if steps["median"] is None else f"{steps['median']:.0f}"
    p90 = "-" if steps["p90"] is None else f"{steps['p90']:.0f}"
    ratio = s["step_ratio_to_planner"]
    return (
        f"| {name} | {_pct(s['success_rate'])} | {_pct(s['success_rate_reachable'])} | "
        f"{med} / {p90} | {'-' if ratio is None else f'{ratio:.2f}'} | "
        f"{s['return']['median']:.0f} | {s['final_distance_m']['median']:.3f} |"
    )


def _read(path: Path) -> dict[str, Any]:
    try:
        doc = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise ValueError(f"table: cannot read {str(path)!r} ({exc})") from None
    keys = ("policy_name", "reachable_goals", "policy", "planner")
    if not isinstance(doc, dict) or not set(keys) <= set(doc):
        raise ValueError(f"table: {str(path)!r} is not an evaluate JSON (keys {list(keys)})")
    return doc


def results_table(folder: str | Path) -> str:
    """The markdown results table of the evaluations in ``folder`` (module docstring).

    Returns:
        The table, lines ending in a newline.

    Raises:
        ValueError: ``table: ...`` for a folder that does not exist, a missing ``S.json``
            (naming it) or a file that is not an evaluate JSON.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise ValueError(f"table: {str(folder)!r} is not a folder of evaluate JSONs")
    missing = [f"{sc}.json" for sc in TABLE_SCENARIOS if not (folder / f"{sc}.json").is_file()]
    if missing:
        raise ValueError(f"table: {str(folder)!r} holds no {', '.join(missing)}")
    lines = [HEADER]
    for sc in TABLE_SCENARIOS:
        ours = _read(folder / f"{sc}.json")
        n, reach = ours["policy"]["episodes"], ours["reachable_goals"]
        lines.append(f"| **{sc}** ({n} goals, {reach} reachable) | | | | | | |\n")
        lines.append(table_row("ours", ours["policy"]) + "\n")
        for path in sorted(folder.glob(f"paper-{sc}*.json")):
            paper = _read(path)
            run = Path(paper["policy_name"]).parent.name
            lines.append(table_row(f"paper's settings (`{run}`)", paper["policy"]) + "\n")
        greedy = folder / f"greedy-{sc}.json"
        if greedy.is_file():
            lines.append(table_row("greedy", _read(greedy)["policy"]) + "\n")
        lines.append(table_row("planner", ours["planner"]) + "\n")
    return "".join(lines)
