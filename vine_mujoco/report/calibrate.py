"""Markdown tables of a calibration (``vine-mujoco calibrate --table``).

From :func:`~vine_mujoco.validation.calibrate_run.calibrate`'s document: the fitted
values beside the base ones, the fit and test trials' errors with the base and the
fitted parameters, and, when it was run, leave-one-out (each trial tested on a fit over
the others).
"""

from __future__ import annotations

from typing import Any


def _pct(value: float) -> str:
    return f"{100.0 * value:.2f}%"


def _pair(rows: dict[str, dict[str, Any]], name: str, key: str) -> str:
    return f"{_pct(rows['base'][name][key])} -> {_pct(rows['fitted'][name][key])}"


def _value(value: float, unit: str) -> str:
    text = f"{value:.4g}"
    return f"{text} {unit}" if unit else text


def values_table(doc: dict[str, Any], values: dict[str, float]) -> str:
    """The fitted parameters: range, base value, fitted value (trial units)."""
    lines = ["| parameter | range | base | fitted |", "|---|---|---|---|"]
    for name, r in doc["fit_params"].items():
        scale = ", log" if r["log"] else ""
        lines.append(
            f"| {name} | {r['low']:g}-{r['high']:g} {r['unit']}{scale} | "
            f"{_value(doc['base_values'][name], r['unit'])} | "
            f"{_value(values[name], r['unit'])} |"
        )
    return "\n".join(lines)


def split_table(split: dict[str, Any]) -> str:
    """Per trial of the fit and test sets: the errors with the base and fitted parameters."""
    lines = [
        "| trial | set | mean error / length | after the base-fit frames | final tip error / "
        "length | stalled frames | crossing frames | jump frames |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for part in ("fit", "test"):
        rows = {k: v[part] for k, v in split["replays"].items()}
        for name in rows["fitted"]:
            f = rows["fitted"][name]
            lines.append(
                f"| {name} | {part} | {_pair(rows, name, 'mean_error_share')} | "
                f"{_pair(rows, name, 'after_fit_mean_error_share')} | "
                f"{_pair(rows, name, 'final_tip_error_share')} | "
                f"{rows['base'][name]['stalled_frames']} -> {f['stalled_frames']} | "
                f"{rows['base'][name]['crossing_frames']} -> {f['crossing_frames']} | "
                f"{rows['base'][name]['jump_frames']} -> {f['jump_frames']} |"
            )
        means = {k: v[part] for k, v in split["means"].items()}
        if means["fitted"]:
            lines.append(
                f"| mean | {part} | "
                f"{_pct(means['base']['mean_error_share'])} -> "
                f"{_pct(means['fitted']['mean_error_share'])} | "
                f"{_pct(means['base']['after_fit_mean_error_share'])} -> "
                f"{_pct(means['fitted']['after_fit_mean_error_share'])} | "
                f"{_pct(means['base']['final_tip_error_share'])} -> "
                f"{_pct(means['fitted']['final_tip_error_share'])} | | | |"
            )
    return "\n".join(lines)


def loo_table(doc: dict[str, Any]) -> str:
    """Leave-one-out: each trial tested on the fit over the others."""
    names = list(doc["fit_params"])
    lines = [
        "| held out | fitted on | mean error / length | final tip error / length | "
        + " | ".join(names)
        + " |",
        "|---|---|---|---|" + "---|" * len(names),
    ]
    for fold in doc["leave_one_out"]:
        if "replays" not in fold:
            continue
        (name,) = fold["test"]
        rows = {k: v["test"] for k, v in fold["replays"].items()}
        values = fold["best"]["values"]
        lines.append(
            f"| {name} | {', '.join(fold['fit'])} | {_pair(rows, name, 'mean_error_share')} | "
            f"{_pair(rows, name, 'final_tip_error_share')} | "
            + " | ".join(f"{values[n]:.4g}" for n in names)
            + " |"
        )
    return "\n".join(lines)


def calibration_tables(doc: dict[str, Any]) -> str:
    """The whole markdown: values, fit/test, leave-one-out (each when present)."""
    split = doc["split"]
    parts = [
        f"Study `{doc['study']}` ({doc['sampler']}, seed {doc['seed']}, "
        f"{doc['trials_count']} trials); base -> fitted.",
    ]
    if split.get("best") and "replays" in split:
        parts += [values_table(doc, split["best"]["values"]), split_table(split)]
    if doc.get("leave_one_out"):
        parts.append(loo_table(doc))
    return "\n\n".join(parts) + "\n"
