"""What a replay of recorded trials shows: its table, an overlay video and a still figure.

Inputs are :func:`vine_mujoco.validation.replay.replay_trials`' document and the trials
it replayed (:class:`~vine_mujoco.config.trial.Trial`), drawn in the trial's frame (the
walls' frame, y up), in trial units:

* :func:`replay_table`: one markdown row per trial, and one for all;
* :func:`write_replay_video`: per frame, the recorded points over the simulated body,
  walls and circles drawn, one trial after another (mp4 or gif);
* :func:`write_replay_figure`: the final frame of every trial.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

from vine_mujoco.config.outputs import atomic_path  # noqa: E402
from vine_mujoco.config.trial import Trial  # noqa: E402
from vine_mujoco.config.trial_files import to_file_frame  # noqa: E402
from vine_mujoco.report.video import write_video  # noqa: E402

VIDEO_SUFFIXES = (".mp4", ".gif")
"""The overlay video's formats."""
FIGURE_SUFFIXES = (".png", ".pdf", ".svg")
"""The still figure's formats."""
TABLE_HEADER = (
    "| trial | frames | final length (units) | mean error / length | final tip error / length "
    "| max error / length | stalled frames | crossing frames | jump frames | unconverged "
    "| seconds |\n"
    "|---|---|---|---|---|---|---|---|---|---|---|\n"
)


def _pct(x: float) -> str:
    return f"{100.0 * x:.2f}%"


def replay_table(doc: dict[str, Any]) -> str:
    """The markdown table of a replay document: a line naming it, a row per trial, ``all``.

    The first line names the trials' folder and format, the scale, the base pose (fitted
    or the file's) and the parameters' description, so that two tables can be told
    apart. The ``all`` row gives the mean over trials of the error shares (the final
    tip's largest in brackets), the summed frames and counts, and the seconds per trial.
    """
    base = "fitted on the first frames" if doc["fit_base"] else "the file's"
    about = " ".join(str(doc["params"].get("description") or "(no description)").split())
    scales = {t["scale"] for t in doc["trials"]}
    scale = f"{doc['scale']:.6g} m per unit" if len(scales) == 1 else "each trial's own unit"
    rows = [
        f"Replay of `{doc['trials_folder']}` (format {doc['format']}) at {scale}; base pose "
        f"{base}; parameters: {about}\n\n",
        TABLE_HEADER,
    ]
    for t in doc["trials"]:
        s = t["summary"]
        rows.append(
            f"| {t['name']} | {s['frames']} | {s['final_length']:.1f} | "
            f"{_pct(s['mean_error_share'])} | {_pct(s['final_tip_error_share'])} | "
            f"{_pct(s['max_error_share'])} | {s['stalled_frames']} | {s['crossing_frames']} | "
            f"{s['jump_frames']} | {s['unconverged']} | {s['seconds']:.2f} |\n"
        )
    a = doc["summary"]
    frames = sum(t["summary"]["frames"] for t in doc["trials"])
    rows.append(
        f"| all ({a['trials']}) | {frames} | - | {_pct(a['mean_error_share'])} | "
        f"{_pct(a['final_tip_error_share'])} ({_pct(a['final_tip_error_share_max'])}) | "
        f"{_pct(a['max_error_share'])} | {a['stalled_frames']} | {a['crossing_frames']} | "
        f"{a['jump_frames']} | {a['unconverged']} | {a['seconds_per_trial']:.2f} |\n"
    )
    return "".join(rows)


def _limits(trial: Trial, record: dict[str, Any], fmt: str) -> tuple[float, float, float, float]:
    pts = [np.concatenate(trial.frames), np.array([trial.base[:2]])]
    pts.append(to_file_frame(np.asarray(record["frames"][-1]["sim_points"]), fmt))
    for x1, y1, x2, y2 in trial.walls:
        pts.append(np.array([[x1, y1], [x2, y2]]))
    for x, y, r in trial.circles:
        pts.append(np.array([[x - r, y - r], [x + r, y + r]]))
    p = np.concatenate(pts)
    lo, hi = p.min(axis=0), p.max(axis=0)
    pad = 0.05 * float(max(hi - lo)) + 1.0
    return lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad


def _scene(ax: Any, trial: Trial, record: dict[str, Any], fmt: str) -> tuple[Any, Any, Any]:
    """Draw a trial's walls, circles and base on ``ax``; the real, simulated and title artists."""
    x0, x1, y0, y1 = _limits(trial, record, fmt)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    for wx1, wy1, wx2, wy2 in trial.walls:
        ax.plot([wx1, wx2], [wy1, wy2], color="tab:red", lw=2.5)
    for x, y, r in trial.circles:
        ax.add_patch(Circle((x, y), r, color="tab:red", alpha=0.5))
    ax.plot(*record["base"]["used"][:2], "ks", ms=4)
    (sim,) = ax.plot([], [], "-", color="tab:blue", lw=3, alpha=0.6, label="simulated")
    (real,) = ax.plot([], [], ".", color="black", ms=2, label="recorded")
    ax.legend(loc="upper left", fontsize=7)
    title = ax.set_title("", fontsize=9)
    return real, sim, title


def _show(trial, record, fmt, t, real, sim, title) -> None:
    f = record["frames"][t]
    body = to_file_frame(np.asarray(f["sim_points"]), fmt)  # back to the trial's frame
    real.set_data(trial.frames[t][:, 0], trial.frames[t][:, 1])
    sim.set_data(body[:, 0], body[:, 1])
    title.set_text(
        f"{trial.name}  frame {t}  length {f['length']:.0f}  "
        f"this frame's mean error {_pct(f['mean_error_share'])}"
        + ("  stalled" if f["stalled"] else "")
    )


def _check(trials: Sequence[Trial], doc: dict[str, Any]) -> None:
    names = [t["name"] for t in doc["trials"]]
    if names != [t.name for t in trials] or any(
        len(r["frames"]) != t.n_frames for r, t in zip(doc["trials"], trials, strict=True)
    ):
        raise ValueError("trials must be the replayed trials, in the replay's order")


def write_replay_video(
    path: str | Path,
    trials: Sequence[Trial],
    doc: dict[str, Any],
    *,
    fps: int = 20,
    size: tuple[int, int] = (640, 480),
    on_frame: Callable[[], None] | None = None,
) -> Path:
    """Write the overlay video (mp4 or gif) of a replay, atomically.

    Args:
        path: The video (``.mp4`` or ``.gif``).
        trials: The replayed trials, in the document's order.
        doc: :func:`~vine_mujoco.validation.replay.replay_trials`' document.
        fps: Frames per second (a trial's frame is a video frame; each trial's last is
            held half a second).
        size: Width and height in pixels (multiples of 16 for mp4).
        on_frame: Called after each video frame (a progress bar).

    Raises:
        ValueError: For trials that are not the document's, or a file that cannot be
            written.
    """
    _check(trials, doc)
    path = Path(path)
    fmt = doc["format"]
    w, h = size
    fig = plt.figure(figsize=(w / 100, h / 100), dpi=100)
    images = []
    try:
        for trial, record in zip(trials, doc["trials"], strict=True):
            fig.clear()
            ax = fig.add_subplot(1, 1, 1)
            artists = _scene(ax, trial, record, fmt)
            fig.canvas.draw()  # the scene once; each frame redraws only what moves
            background = fig.canvas.copy_from_bbox(fig.bbox)
            for t in range(trial.n_frames):
                _show(trial, record, fmt, t, *artists)
                fig.canvas.restore_region(background)
                for artist in artists:
                    artist.axes.draw_artist(artist) if artist.axes else fig.draw_artist(artist)
                images.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())
                if on_frame is not None:
                    on_frame()
            images.extend([images[-1]] * max(1, fps // 2))
    finally:
        plt.close(fig)
    write_video(images, path, fps, name="video")
    return path


def write_replay_figure(path: str | Path, trials: Sequence[Trial], doc: dict[str, Any]) -> Path:
    """Write the final frame of every replayed trial in one figure, atomically.

    Raises:
        ValueError: For trials that are not the document's, or a file that cannot be
            written.
    """
    _check(trials, doc)
    path = Path(path)
    n = len(trials)
    cols = min(n, 3)
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.6 * rows), squeeze=False)
    try:
        for ax in axes.ravel()[n:]:
            ax.axis("off")
        for ax, trial, record in zip(axes.ravel(), trials, doc["trials"], strict=False):
            artists = _scene(ax, trial, record, doc["format"])
            _show(trial, record, doc["format"], trial.n_frames - 1, *artists)
        fig.tight_layout()
        with atomic_path(path, "figure") as tmp:
            fig.savefig(tmp, dpi=120)
    finally:
        plt.close(fig)
    return path
