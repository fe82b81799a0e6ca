"""The paper's figures, from training runs (``monitor.csv``) and evaluation JSONs.

| figure | paper | input |
|---|---|---|
| ``learning_curves.png`` | Fig. 4/6/8: steps and accumulated reward per episode | run folders |
| ``fixed_goal.png`` | Fig. 5: distance decay and action sequence, goal (1, 3) | evaluate JSON |
| ``heatmap.png`` | Fig. 7: normalised final error over x in [0, 4], y in [-4, 4] | evaluate JSON |
| ``histograms.png`` | Fig. 9: steps and returns over 100 trials | evaluate JSON |
| ``snapshots.png`` | Fig. 10: the vine at t = 0, 1.6, 3.2 s with the obstacle | a model |
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from vine_mujoco.config import PAPER_OBSTACLE, VineConfig  # noqa: E402
from vine_mujoco.config.outputs import atomic_path, check_output_dir  # noqa: E402
from vine_mujoco.config.task import check_goal, check_goal_clear  # noqa: E402
from vine_mujoco.envs.episodes import run_episode  # noqa: E402
from vine_mujoco.envs.nav import VineNavEnv  # noqa: E402
from vine_mujoco.rl.agents import check_agent_file  # noqa: E402
from vine_mujoco.rl.policies import make_policy  # noqa: E402

ACTION_LABELS = ["+k", "+k, grow", "hold", "grow", "-k", "-k, grow"]


def read_monitor(run: Path) -> tuple[np.ndarray, np.ndarray]:
    """Per-episode returns and lengths from a run's ``*monitor.csv`` files, in time order."""
    files = sorted(Path(run).glob("*monitor.csv"))
    if not files:
        raise ValueError(f"runs: no monitor.csv in {str(run)!r}")
    rows = []
    for f in files:
        with f.open() as fh:
            next(fh)  # the JSON header line
            rows += [(float(r["t"]), float(r["r"]), int(r["l"])) for r in csv.DictReader(fh)]
    rows.sort()
    return np.array([r[1] for r in rows]), np.array([r[2] for r in rows])


def _smooth(x: np.ndarray, n: int) -> np.ndarray:
    n = max(1, min(n, x.size))
    return np.convolve(x, np.ones(n) / n, mode="valid")


def save_figure(fig: plt.Figure, out: Path, dpi: int = 120) -> Path:
    """Write ``fig`` to ``out`` atomically and close it."""
    try:
        with atomic_path(out, name="out_dir") as tmp:
            fig.savefig(tmp, dpi=dpi)
    finally:
        plt.close(fig)
    return out


def _save(fig: plt.Figure, axes, out: Path) -> Path:
    """Grid and legend on every panel, then write the PNG."""
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    return save_figure(fig, out)


EVALUATE_KEYS = ("policy_name", "max_steps", "obstacles", "episodes", "planner_episodes")
"""Top-level keys of a ``vine-mujoco evaluate --json`` document."""
EPISODE_KEYS = ("goal", "success", "steps", "return", "final_distance_m", "actions", "distances")
"""Keys of each episode in it (trajectories kept)."""


def load_evaluation(path: Path, name: str = "evaluation") -> dict:
    """Read a ``vine-mujoco evaluate --json`` document, checking its schema.

    Args:
        path: The JSON file.
        name: The parameter that named it, the start of error messages (``heatmap``).

    Raises:
        ValueError: If the file is missing, not JSON, or not an evaluation with
            trajectories (naming the first missing key).
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{name}: evaluation file {str(path)!r} does not exist")
    try:
        doc = json.loads(path.read_text())
    except (ValueError, UnicodeDecodeError) as exc:
        raise ValueError(f"{name}: {str(path)!r} is not JSON ({exc})") from None
    if not isinstance(doc, dict):
        raise ValueError(f"{name}: {str(path)!r} is not an evaluate JSON (not a mapping)")
    for key in EVALUATE_KEYS:
        if key not in doc:
            raise ValueError(f"{name}: {str(path)!r} is not an evaluate JSON (no {key!r})")
    for which in ("episodes", "planner_episodes"):
        eps = doc[which]
        if not isinstance(eps, list) or not eps:
            raise ValueError(f"{name}: {str(path)!r}: {which!r} must be a non-empty list")
        for i, e in enumerate(eps):
            missing = [k for k in EPISODE_KEYS if not isinstance(e, dict) or k not in e]
            if missing:
                raise ValueError(
                    f"{name}: {str(path)!r}: {which}[{i}] has no {missing[0]!r} (evaluate "
                    "keeps trajectories by default)"
                )
    return doc


def learning_curves(runs: list[Path], out: Path) -> Path:
    """Write :func:`learning_curves_figure` of ``runs`` to ``out``."""
    fig = learning_curves_figure(runs)
    return _save(fig, fig.axes, out)


def learning_curves_figure(runs: list[Path]) -> plt.Figure:
    """Steps per episode and accumulated reward per episode (moving averages).

    Each run is smoothed over a window of 1% of its episodes (at least one episode).

    Tick labels are plain numbers: no offset, no ``x 10^k`` on a narrow range.
    """
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for run in runs:
        r, steps = read_monitor(run)
        w = max(1, r.size // 100)
        label = Path(run).name
        axes[0].plot(np.arange(w, r.size + 1), _smooth(steps, w), label=label, lw=1)
        axes[1].plot(np.arange(w, r.size + 1), _smooth(r, w), label=label, lw=1)
    axes[0].set(
        xlabel="episode", ylabel="steps per episode", title="Steps (moving average, 1% of episodes)"
    )
    axes[1].set(
        xlabel="episode",
        ylabel="accumulated reward",
        title="Return (moving average, 1% of episodes)",
    )
    axes[0].ticklabel_format(axis="y", style="plain", useOffset=False)
    _return_scale(axes[1])
    return fig


def _is_decade(value: float) -> bool:
    exponent = np.log10(value)
    return bool(np.isclose(exponent, np.round(exponent)))


def _return_scale(ax: plt.Axes, linthresh: float = 100.0) -> None:
    """Symlog for returns over decades (early failures beside late successes), else linear.

    A view with fewer than two symlog decades would label its ticks as ``9.117 x 10^0``;
    there the axis is linear with plain numbers (no offset, no scientific notation).
    """
    ax.set_yscale("symlog", linthresh=linthresh)
    lo, hi = ax.get_ylim()
    decades = [t for t in ax.get_yticks() if lo <= t <= hi and (t == 0 or _is_decade(abs(t)))]
    if len(decades) < 2:
        ax.set_yscale("linear")
        ax.ticklabel_format(axis="y", style="plain", useOffset=False)


def fixed_goal_figure(ev: dict, out: Path) -> Path:
    """Distance to the goal over time and the action sequence (policy and planner)."""
    pol, plan = ev["episodes"][0], ev["planner_episodes"][0]
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for e, name in ((pol, ev["policy_name"]), (plan, "planner")):
        t = 0.1 * np.arange(len(e["distances"]))
        axes[0].plot(t, e["distances"], label=f"{Path(name).name} ({e['steps']} steps)")
        axes[1].step(0.1 * np.arange(len(e["actions"])), e["actions"], where="post", label=name)
    axes[0].axhline(0.1, color="k", ls=":", lw=1, label="d_max")
    axes[0].set(xlabel="time (s)", ylabel="tip-goal distance (m)", title="Distance decay")
    axes[1].set(xlabel="time (s)", ylabel="action", title="Action sequence")
    axes[1].set_yticks(range(6), ACTION_LABELS)
    gx, gy = ev["episodes"][0]["goal"]
    fig.suptitle(f"Fixed goal ({gx:.2f}, {gy:.2f})")
    return _save(fig, axes, out)


def heatmap_figure(ev: dict, out: Path) -> Path:
    """Final distance / initial distance per goal, policy beside planner."""
    fig, axes = plt.subplots(1, 2, figsize=(9, 6), sharey=True)
    for ax, key, name in (
        (axes[0], "episodes", Path(ev["policy_name"]).name),
        (axes[1], "planner_episodes", "planner"),
    ):
        g = np.array([e["goal"] for e in ev[key]])
        err = np.array([e["final_distance_m"] / max(e["distances"][0], 1e-9) for e in ev[key]])
        sc = ax.scatter(
            g[:, 0], g[:, 1], c=np.clip(err, 0, 1), cmap="viridis", marker="s", s=40, vmin=0, vmax=1
        )
        for o in ev["obstacles"]:
            ax.add_patch(plt.Circle((o[0], o[1]), o[2], color="0.4", alpha=0.6))
        ax.set(xlabel="goal x (m)", title=name, aspect="equal", xlim=(-0.2, 4.2), ylim=(-4.2, 4.2))
    axes[0].set_ylabel("goal y (m)")
    fig.colorbar(sc, ax=axes, label="normalised final error (final / initial distance)")
    return save_figure(fig, out)


def histogram_figure(ev: dict, out: Path) -> Path:
    """Histograms of steps and returns over the evaluation's trials."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for key, name in (("episodes", Path(ev["policy_name"]).name), ("planner_episodes", "planner")):
        steps = [e["steps"] for e in ev[key]]
        rets = [e["return"] for e in ev[key]]
        axes[0].hist(steps, bins=20, range=(0, ev["max_steps"]), alpha=0.6, label=name)
        axes[1].hist(rets, bins=20, alpha=0.6, label=name)
    axes[0].set(xlabel="steps", ylabel="trials", title=f"Steps ({len(ev['episodes'])} trials)")
    axes[1].set(xlabel="return", ylabel="trials", title="Accumulated reward")
    return _save(fig, axes, out)


def snapshots_figure(
    model: Path, goal: tuple[float, float], out: Path, times: tuple[float, ...] = (0.0, 1.6, 3.2)
) -> Path:
    """The vine at ``times`` (s) on its way to ``goal`` past the paper's obstacle."""
    env = VineNavEnv(render_mode="rgb_array", width=480, height=480, obstacles=[PAPER_OBSTACLE])
    policy = make_policy(str(model), env=env)
    at = [round(t / env.config.dt) for t in times]
    frames: dict[int, np.ndarray] = {}
    step = [0]

    def snap(env: VineNavEnv, info: dict) -> None:
        if step[0] in at:
            frames[step[0]] = env.render()
        step[0] += 1

    run_episode(env, policy, goal, 0, max(at), on_step=snap)
    last = env.render()  # after the goal is reached the vine stays put
    frames = {k: frames.get(k, last) for k in at}
    env.close()
    fig, axes = plt.subplots(1, len(times), figsize=(4 * len(times), 4))
    for ax, t, k in zip(np.atleast_1d(axes), times, at, strict=True):
        ax.imshow(frames[k])
        ax.set_title(f"t = {t:.1f} s")
        ax.axis("off")
    fig.tight_layout()
    return save_figure(fig, out, dpi=100)


def make_report(
    runs: list[Path] = (),
    fixed_goal: Path | None = None,
    heatmap: Path | None = None,
    histogram: Path | None = None,
    snapshots: Path | None = None,
    snapshot_goal: tuple[float, float] = (0.5, 3.0),
    out_dir: Path = Path("media"),
) -> list[Path]:
    """Write every figure whose input is given; returns the paths written.

    Every input is read and checked before any figure is drawn.

    Raises:
        ValueError: Naming the parameter (``heatmap: ...``) for an input that is missing
            or malformed, or ``out_dir`` that cannot be written; for no input at all.
    """
    out_dir = check_output_dir(out_dir, "out_dir")
    if not (runs or fixed_goal or heatmap or histogram or snapshots):
        raise ValueError(
            "report: give at least one of runs, fixed_goal, heatmap, histogram, snapshots"
        )
    docs = {
        name: load_evaluation(path, name)
        for name, path in (
            ("fixed_goal", fixed_goal),
            ("heatmap", heatmap),
            ("histogram", histogram),
        )
        if path is not None
    }
    for run in runs:
        read_monitor(Path(run))
    if snapshots is not None:
        try:
            check_agent_file(snapshots)
            check_goal_clear(
                check_goal(snapshot_goal), (PAPER_OBSTACLE,), VineConfig().robot_radius
            )
        except ValueError as exc:
            raise ValueError(f"snapshots: {exc}") from None
    written = []
    if runs:
        written.append(learning_curves([Path(r) for r in runs], out_dir / "learning_curves.png"))
    if fixed_goal is not None:
        written.append(fixed_goal_figure(docs["fixed_goal"], out_dir / "fixed_goal.png"))
    if heatmap is not None:
        written.append(heatmap_figure(docs["heatmap"], out_dir / "heatmap.png"))
    if histogram is not None:
        written.append(histogram_figure(docs["histogram"], out_dir / "histograms.png"))
    if snapshots is not None:
        written.append(snapshots_figure(Path(snapshots), snapshot_goal, out_dir / "snapshots.png"))
    return written
