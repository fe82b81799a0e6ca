"""How close a straight vine can come to each trial's first frames: the error floor of a
replay at zero target curvature there.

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
those frames. Prints JSON. Public APIs only.
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np
from scipy.optimize import minimize

from vine_mujoco.config.trial_files import TRIAL_FORMATS, read_trials
from vine_mujoco.validation.backbone import polyline_distances
from vine_mujoco.validation.replay import FIT_SHARE, fit_base
from vine_mujoco.validation.trials import estimate_lengths


def _score(trial, lengths, frames, heading: float, offset: float) -> float:
    d = np.array([math.cos(heading), math.sin(heading)])
    base = np.array(trial.base[:2]) + offset * np.array([-d[1], d[0]])
    return float(
        np.mean(
            [
                polyline_distances(trial.frames[t], np.stack([base, base + lengths[t] * d])).mean()
                / lengths[t]
                for t in frames
            ]
        )
    )


def main() -> None:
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
            lambda v: _score(trial, lengths, frames, v[0], v[1]),
            [heading, offset],
            method="Nelder-Mead",
            options={"xatol": 1e-6, "fatol": 1e-9},
        )
        out.append(
            {
                "trial": trial.name,
                "frames": len(frames),
                "fitted_pose_share": _score(trial, lengths, frames, heading, offset),
                "best_straight_share": float(best.fun),
                "best_heading_deg": math.degrees(best.x[0]),
                "fitted_heading_deg": math.degrees(heading),
            }
        )
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
