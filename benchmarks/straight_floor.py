"""The error floors of a replay: a straight or an arc vine on each trial's first frames, and noise.

Quoted in docs/trials.md ("Limits").

    .venv/bin/python benchmarks/straight_floor.py --trials DiffVineSimPy/videoparser/data/frames

For each trial (``read_trials``, the replay's length estimate), on the frames the replay
fits its base pose on (estimated length below ``FIT_SHARE`` of the final one): the mean
over those frames of ``mean_error_share`` (the replay's per-frame number: the mean
distance from the frame's points to the simulated backbone, over the frame's length) for
a straight vine of each frame's length from the base, (a) at the replay's fitted base
pose (``fit_base``) and (b) at the heading and base offset that minimise that mean
itself (Nelder-Mead from (a)). While nothing is touched the simulated vine is that
straight line, so (b) bounds from below what any zero-curvature replay can score on
those frames. (d) The same for a constant-curvature arc of each frame's length (Eq. 1-2,
one curvature shared by those frames, with the heading and offset; Nelder-Mead from (b)
at curvatures 0 and +-2e-3 per unit): what a replay with a fitted curvature nuisance
could score there. Also (c) ``noise_share``, the recordings' own scatter: the mean over every
frame of the mean distance from its points to a degree-6 polynomial curve fitted through
them (x and y against the points' cumulative chord length), over the frame's length.
Prints JSON. Public APIs only.
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np
from scipy.optimize import minimize

from vine_mujoco.config.trial_files import TRIAL_FORMATS, read_trials
from vine_mujoco.reference.kinematics import planar_backbone
from vine_mujoco.validation.backbone import polyline_distances
from vine_mujoco.validation.replay import FIT_SHARE, fit_base
from vine_mujoco.validation.trials import estimate_lengths


def _line(base, heading: float, kappa: float, length: float) -> np.ndarray:
    """The free arc of Eq. 1-2 (a straight line at ``kappa = 0``) from ``base`` at ``heading``."""
    c, s = math.cos(heading), math.sin(heading)
    return base + planar_backbone(length, kappa, 63) @ np.array([[c, s], [-s, c]])


def _score(trial, lengths, frames, heading: float, offset: float, kappa: float = 0.0) -> float:
    d = np.array([math.cos(heading), math.sin(heading)])
    base = np.array(trial.base[:2]) + offset * np.array([-d[1], d[0]])
    return float(
        np.mean(
            [
                polyline_distances(trial.frames[t], _line(base, heading, kappa, lengths[t])).mean()
                / lengths[t]
                for t in frames
            ]
        )
    )


def _best_arc(trial, lengths, frames, start) -> tuple[float, float]:
    """The least (d) and its curvature (1/unit), from the straight optimum ``start``."""
    best = None
    for k0 in (0.0, 2e-3, -2e-3):
        r = minimize(
            lambda v: _score(trial, lengths, frames, v[0], v[1], float(v[2])),
            [start[0], start[1], k0],
            method="Nelder-Mead",
            options={"xatol": 1e-7, "fatol": 1e-10, "maxiter": 4000},
        )
        if best is None or r.fun < best.fun:
            best = r
    return float(best.fun), float(best.x[2])


def _noise(trial, lengths) -> float:
    shares = []
    for t, pts in enumerate(trial.frames):
        u = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
        u = u / u[-1]
        deg = min(6, len(pts) - 1)
        grid = np.linspace(0.0, 1.0, 400)
        curve = np.stack([np.polyval(np.polyfit(u, pts[:, k], deg), grid) for k in (0, 1)], 1)
        shares.append(polyline_distances(pts, curve).mean() / lengths[t])
    return float(np.mean(shares))


def main() -> None:
    """Print the floors of every trial of ``--trials`` as JSON."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--trials", required=True, help="a folder of trials")
    ap.add_argument("--format", default="diffvine", choices=TRIAL_FORMATS)
    args = ap.parse_args()
    out = []
    for trial in read_trials(args.trials, args.format):
        lengths = estimate_lengths(trial)
        frames = [t for t in range(trial.n_frames) if lengths[t] < FIT_SHARE * lengths[-1]] or [0]
        fit = fit_base(trial, lengths)
        x, y, heading = fit.base
        d = np.array([math.cos(heading), math.sin(heading)])
        offset = float((np.array([x, y]) - np.array(trial.base[:2])) @ np.array([-d[1], d[0]]))
        best = minimize(
            lambda v, tr=trial, ls=lengths, fr=frames: _score(tr, ls, fr, v[0], v[1]),
            [heading, offset],
            method="Nelder-Mead",
            options={"xatol": 1e-6, "fatol": 1e-9},
        )
        arc, kappa = _best_arc(trial, lengths, frames, best.x)
        out.append(
            {
                "trial": trial.name,
                "frames": len(frames),
                "fitted_pose_share": _score(trial, lengths, frames, heading, offset),
                "best_straight_share": float(best.fun),
                "best_heading_deg": math.degrees(best.x[0]),
                "best_arc_share": arc,
                "best_arc_kappa_per_unit": kappa,
                "fitted_heading_deg": math.degrees(heading),
                "noise_share": _noise(trial, lengths),
            }
        )
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
