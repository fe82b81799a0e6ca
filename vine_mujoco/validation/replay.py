"""Replay recorded trials in the MuJoCo simulator and measure how far it is from them.

The protocol (``vine-mujoco replay``), per trial:

1. **Lengths.** The vine's length in each frame is estimated from the points
   (:func:`~vine_mujoco.validation.trials.estimate_lengths`: smoothed, never decreasing,
   the hidden stretch at the base included).
2. **Base pose** (:func:`fit_base`). The heading and the base's offset across it are
   fitted on the trial's first frames only, those whose estimated length is below a
   third of the final one (at least frame 0): the straight line that fits all their
   points best in least squares (total least squares: the points' principal axis),
   oriented from the base toward them; the base is the file's base moved onto that line
   (its foot), the heading the line's. Deterministic; with ``fit_base=False`` the file's
   base pose is used as it is.
3. **Simulation** (:func:`set_up`, :func:`run`). A
   :class:`~vine_mujoco.physics.sim.VineSim` in metres (``params`` at the replay's
   scale, :meth:`~vine_mujoco.config.replay_params.ReplayParams.at_scale`), the trial's
   walls of ``params.wall_half_thickness`` and circles, the base pose above, starts at
   frame 0's length with zero target curvature and grows to each frame's length in one
   ``step(ds, dkappa=0)`` (the growth rule of :mod:`vine_mujoco.core.growth` slides or
   stalls it on contact).
4. **Per frame** (trial units): ``mean_error`` and ``max_error``, the distances from the
   frame's points to the simulated backbone, and ``tip_error``, the last point's to the
   simulated tip, each also as a share of the frame's estimated length (``*_share``);
   ``chord_crossings`` (:func:`~vine_mujoco.core.zones.chord_crossings`: chords of the
   simulated backbone that enter a wall, within ``params.wall_half_thickness`` of its
   centre line, or a circle); ``stalled``
   (the simulated length more than :data:`STALL_SHARE` of the length short);
   ``unconverged`` (a settle that did not converge); and ``sim_points``, the simulated
   backbone in the frame of the trial's file (for DiffVine y negated back), so that it
   overlays the file's points as they are.

Errors are one-line ``ValueError`` s that name the trial (``trial vid2: ...``).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import Obstacle, Wall
from vine_mujoco.config.physical import MAX_SEGMENTS
from vine_mujoco.config.replay_params import ReplayParams, parse_scale
from vine_mujoco.config.trial import Trial
from vine_mujoco.config.trial_files import TRIAL_FORMATS, to_file_frame
from vine_mujoco.core.geometry import nearest_gap
from vine_mujoco.core.growth import CONTACT_TOL
from vine_mujoco.core.growth3d import tip_move_bound
from vine_mujoco.core.zones import chord_crossings
from vine_mujoco.physics.sim import VineSim
from vine_mujoco.validation.backbone import polyline_distances
from vine_mujoco.validation.trials import estimate_lengths

STALL_SHARE = 0.02
"""A frame is stalled when the simulated length is more than this share of the frame's
estimated length short of it."""
FIT_SHARE = 1.0 / 3.0
"""The base pose is fitted on the frames whose estimated length is below this share of
the final length."""
POINT_DECIMALS = 4
"""``sim_points`` are rounded to this many decimals (trial units)."""


@dataclass(frozen=True)
class BaseFit:
    """The base pose a replay uses, and how it was found (trial units, rad)."""

    base: tuple[float, float, float]
    """``(x, y, heading)`` in the trial's frame."""
    fitted: bool
    """Whether it was fitted (:func:`fit_base`) or is the file's."""
    frames: int
    """The frames it was fitted on (0 when not fitted)."""


@dataclass(frozen=True)
class ReplaySetup:
    """Everything a replay of one trial needs, checked: :func:`set_up`'s result."""

    trial: Trial
    params: ReplayParams
    """The parameters at the replay's scale."""
    lengths: NDArray[np.float64]
    """The estimated length per frame (trial units, non-decreasing)."""
    base: BaseFit
    file_format: str
    """The format the trial was read from (:data:`TRIAL_FORMATS`): ``sim_points`` are in
    its files' frame."""

    @property
    def scale(self) -> float:
        """Metres per trial unit."""
        return self.params.scale

    @functools.cached_property
    def bodies(self) -> tuple[NDArray, NDArray]:
        """The trial's obstacle bodies (:func:`bodies`) at the parameters' wall thickness.

        In trial units; computed once per set-up.
        """
        return bodies(self.trial, self.params.wall_half_thickness / self.scale)


def fit_base(trial: Trial, lengths: NDArray[np.float64]) -> BaseFit:
    """The base pose fitted on the trial's first frames (the module docstring's step 2).

    Args:
        trial: The trial.
        lengths: Its estimated lengths per frame (trial units).

    Raises:
        ValueError: If the first frames' points do not span a line (all one point).
    """
    early = [t for t in range(trial.n_frames) if lengths[t] < FIT_SHARE * lengths[-1]] or [0]
    pts = np.concatenate([trial.frames[t] for t in early])
    centre = pts.mean(axis=0)
    _, sv, vt = np.linalg.svd(pts - centre, full_matrices=False)
    if sv[0] == 0.0:
        raise ValueError(f"trial {trial.name}: its first frames' points do not span a line")
    d = vt[0]
    b = np.array(trial.base[:2])
    if float(np.dot(centre - b, d)) < 0.0:
        d = -d
    foot = centre + float(np.dot(b - centre, d)) * d
    heading = math.atan2(float(d[1]), float(d[0]))
    return BaseFit((float(foot[0]), float(foot[1]), heading), True, len(early))


def trial_params(trial: Trial, params: ReplayParams, scale: float | str | None) -> ReplayParams:
    """The parameters a trial is replayed with: ``params`` at the trial's scale.

    A trial that records its unit (``Trial.unit``, metres per unit) is replayed at it,
    with ``params``' lengths in metres as they are: the recording says how large the vine
    and its walls are. A trial without one is replayed at ``scale`` (default
    ``params.scale``) with the parameters rescaled to it
    (:meth:`~vine_mujoco.config.replay_params.ReplayParams.at_scale`: the same lengths in
    trial units).

    Raises:
        ValueError: Naming the trial, for a ``scale`` other than the unit it records.
    """
    if trial.unit is None:
        return params.at_scale(params.scale if scale is None else parse_scale(scale))
    if scale is not None and not math.isclose(parse_scale(scale), trial.unit, rel_tol=1e-9):
        raise ValueError(
            f"trial {trial.name}: it records {trial.unit:.6g} m per unit, and scale is "
            f"{parse_scale(scale):.6g}; leave the scale out (a trial with a unit is replayed "
            "at it)"
        )
    return dataclasses.replace(params, scale=trial.unit)


def set_up(
    trial: Trial,
    params: ReplayParams,
    *,
    scale: float | None = None,
    fit: bool = True,
    file_format: str = "npz",
) -> ReplaySetup:
    """Check a trial's replay and prepare it: lengths, base pose, parameters at the scale.

    Args:
        trial: The trial (trial units).
        params: The physical parameters (at ``params.scale``).
        scale: Metres per trial unit (default ``params.scale``); the parameters are
            rescaled to it (:meth:`ReplayParams.at_scale`). A trial that records its
            unit is replayed at that (:func:`trial_params`).
        fit: Fit the base pose on the first frames (:func:`fit_base`); False: the
            file's.
        file_format: The format the trial was read from (``sim_points``' frame).

    Raises:
        ValueError: Naming the trial: a scale that is not > 0, an unknown format, a
            final length that needs more than ``MAX_SEGMENTS`` segments, or a scene the
            simulator refuses (a wall over the base, walls beyond its world bound, a
            start vine through a wall).
    """
    if file_format not in TRIAL_FORMATS:
        raise ValueError(f"file_format must be one of {TRIAL_FORMATS}, got {file_format!r}")
    params = trial_params(trial, params, scale)
    lengths = estimate_lengths(trial)
    if lengths[0] <= 0.0:
        raise ValueError(f"trial {trial.name}: frame 0 has length 0 (its points on the base)")
    base = fit_base(trial, lengths) if fit else BaseFit(trial.base, False, 0)
    setup = ReplaySetup(trial, params, lengths, base, file_format)
    seg = params.vine.segment_length
    final = float(lengths[-1]) * params.scale
    if final > MAX_SEGMENTS * seg:
        raise ValueError(
            f"trial {trial.name}: its final length, {lengths[-1]:.4g} units = {final:.4g} m, "
            f"needs more than {MAX_SEGMENTS} segments of {seg:.4g} m (vine.segment_length)"
        )
    _sim(setup)  # the simulator's own checks, before any replay
    return setup


def _sim(setup: ReplaySetup) -> VineSim:
    """The trial's simulator at frame 0, in metres, its base at the origin of its world.

    The world is the trial's frame moved by the base position and scaled to metres, so
    that the simulator's world bound holds around the base.
    """
    p, s = setup.params, setup.scale
    bx, by, heading = setup.base.base
    obstacles: list[Wall | Obstacle] = [
        Wall((x1 - bx) * s, (y1 - by) * s, (x2 - bx) * s, (y2 - by) * s, p.wall_half_thickness)
        for x1, y1, x2, y2 in setup.trial.walls
    ]
    obstacles += [Obstacle((x - bx) * s, (y - by) * s, r * s) for x, y, r in setup.trial.circles]
    final = float(setup.lengths[-1]) * s
    vine = dataclasses.replace(p.vine, max_length=max(final, p.vine.segment_length))
    try:
        return VineSim(
            vine=vine,
            obstacles=obstacles,
            length=float(setup.lengths[0]) * s,
            kappa=0.0,
            sim=p.sim,
            contact=p.contact,
            base=(0.0, 0.0, heading),
        )
    except ValueError as exc:
        text = " ".join(str(exc).split())
        raise ValueError(
            f"trial {setup.trial.name}: {text} (the obstacles are its walls, then its circles)"
        ) from None


def bodies(trial: Trial, half_thickness: float) -> tuple[NDArray, NDArray]:
    """The trial's obstacles as bodies in its units: centre lines (K, 4) and radii (K,).

    The walls (of ``half_thickness``, trial units), then the circles (a centre twice);
    for :func:`~vine_mujoco.core.zones.chord_crossings`.
    """
    walls = np.array(trial.walls, dtype=float).reshape(-1, 4)
    circles = np.array(trial.circles, dtype=float).reshape(-1, 3)
    axes = np.vstack([walls, np.hstack([circles[:, :2], circles[:, :2]])])
    radius = np.concatenate([np.full(len(walls), half_thickness), circles[:, 2]])
    return axes, radius


def _touching(setup: ReplaySetup, tip: NDArray[np.float64]) -> bool:
    """Whether a tip (trial units) lies within ``CONTACT_TOL`` of a safe zone (Eq. 4)."""
    p, s = setup.params, setup.scale
    axes, radius = setup.bodies
    gap = nearest_gap(float(tip[0]), float(tip[1]), axes, radius + p.vine.robot_radius / s)
    return gap <= CONTACT_TOL * p.vine.length_scale / s


def jumped(
    setup: ReplaySetup,
    before: NDArray[np.float64],
    after: NDArray[np.float64],
    grown: float,
    blocked: bool,
) -> bool:
    """Whether the simulated tip moved farther than growing ``grown`` units can move it.

    ``before`` and ``after`` are the tip in trial units. The bound is the stress test's
    (:func:`~vine_mujoco.core.growth3d.tip_move_bound` at zero curvature change: the
    growth, or a slide of ``grown / sin(atan(mu))`` when the tip touched an obstacle
    before or after or was blocked, plus 1 cm of the vine's length scale; a frictionless
    tip that touches may slide without bound).

    A settle past it left the equilibrium branch the growth follows (a snap of the
    body, as a follower tension with wrinkling can make round a wall's end).
    """
    p, s = setup.params, setup.scale
    touched = blocked or _touching(setup, before) or _touching(setup, after)
    bound = tip_move_bound(grown, 0.0, 0.0, touched, p.vine.tip_friction, p.vine.length_scale / s)
    return float(np.hypot(*(after - before))) > bound


def _frame_record(
    setup: ReplaySetup,
    t: int,
    sim: VineSim,
    converged: bool,
    blocked: bool,
    points: bool,
    before: tuple[NDArray[np.float64], float] | None = None,
) -> dict[str, Any]:
    """Frame ``t``'s record (the module docstring's step 4).

    ``before`` is the simulated tip and length before the frame's step (trial units);
    None for frame 0, which has no ``jumped``.
    """
    s, (bx, by, _) = setup.scale, setup.base.base
    trial, length = setup.trial, float(setup.lengths[t])
    body = sim.world_points() / s + np.array([bx, by])  # trial frame and units
    real = trial.frames[t]
    dist = polyline_distances(real, body)
    tip = float(np.hypot(*(real[-1] - body[-1])))
    sim_length = sim.length / s
    record = {
        "t": float(trial.times[t]),
        "length": length,
        "sim_length": sim_length,
        "mean_error": float(dist.mean()),
        "max_error": float(dist.max()),
        "tip_error": tip,
        "mean_error_share": float(dist.mean()) / length,
        "max_error_share": float(dist.max()) / length,
        "tip_error_share": tip / length,
        "chord_crossings": chord_crossings(body, *setup.bodies),
        "stalled": bool(sim_length < (1.0 - STALL_SHARE) * length),
        "blocked": bool(blocked),
        "jumped": before is not None
        and jumped(setup, before[0], body[-1], sim_length - before[1], blocked),
        "unconverged": not converged,
    }
    if points:
        body = to_file_frame(body, setup.file_format)
        record["sim_points"] = np.round(body, POINT_DECIMALS).tolist()
    return record


def run(
    setup: ReplaySetup,
    on_frame: Callable[[int], None] | None = None,
    *,
    points: bool = True,
) -> dict[str, Any]:
    """Replay one trial (the module docstring's steps 3 and 4).

    Args:
        setup: From :func:`set_up`.
        on_frame: Called with each frame's index once it is recorded (a progress bar).
        points: Record each frame's ``sim_points`` (False: the records hold every other
            key; a calibration's objective needs no points).

    Returns:
        ``{"name", "scale" (m per unit, :func:`trial_params`), "frames": [per-frame
        records], "base": {...}, "summary": {...}}`` (:func:`summarize_trial`), lengths
        and errors in trial units.
    """
    start = time.perf_counter()
    sim = _sim(setup)
    s = setup.scale
    info = sim.reset(float(setup.lengths[0]) * s, 0.0)  # the settle's report of frame 0
    frames = [_frame_record(setup, 0, sim, info.converged, False, points)]
    if on_frame is not None:
        on_frame(0)
    offset = np.array(setup.base.base[:2])
    for t in range(1, setup.trial.n_frames):
        ds = float(setup.lengths[t]) * s - sim.length
        before = (sim.world_points()[-1] / s + offset, sim.length / s)
        converged, blocked = True, False
        if ds > 0.0:
            g = sim.step(ds=ds, dkappa=0.0)
            converged, blocked = g.converged, g.blocked
        frames.append(_frame_record(setup, t, sim, converged, blocked, points, before))
        if on_frame is not None:
            on_frame(t)
    seconds = time.perf_counter() - start
    b = setup.base
    return {
        "name": setup.trial.name,
        "scale": setup.scale,
        "base": {
            "file": list(setup.trial.base),
            "used": list(b.base),
            "fitted": b.fitted,
            "fit_frames": b.frames,
            "heading_deg": math.degrees(b.base[2]),
            "offset": float(
                math.hypot(b.base[0] - setup.trial.base[0], b.base[1] - setup.trial.base[1])
            ),
        },
        "summary": summarize_trial(frames, seconds),
        "frames": frames,
    }


def summarize_trial(frames: Sequence[dict[str, Any]], seconds: float) -> dict[str, Any]:
    """A trial's summary from its frame records.

    Returns:
        ``frames``; ``final_length`` (units); ``mean_error_share`` (the mean over frames
        of each frame's mean error share); ``final_tip_error_share``; ``max_error_share``
        (the largest over frames); ``stalled_frames``, ``blocked_frames``,
        ``crossing_frames`` (frames with a chord crossing), ``chord_crossings`` (summed
        over frames), ``jump_frames`` (frames whose tip :func:`jumped`), ``unconverged``;
        ``seconds`` (the replay's wall time).
    """
    return {
        "frames": len(frames),
        "final_length": frames[-1]["length"],
        "mean_error_share": float(np.mean([f["mean_error_share"] for f in frames])),
        "final_tip_error_share": frames[-1]["tip_error_share"],
        "max_error_share": float(max(f["max_error_share"] for f in frames)),
        "stalled_frames": sum(f["stalled"] for f in frames),
        "blocked_frames": sum(f["blocked"] for f in frames),
        "crossing_frames": sum(f["chord_crossings"] > 0 for f in frames),
        "chord_crossings": sum(f["chord_crossings"] for f in frames),
        "jump_frames": sum(f["jumped"] for f in frames),
        "unconverged": sum(f["unconverged"] for f in frames),
        "seconds": seconds,
    }


def summarize(trials: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The overall summary of several trials' replays (:func:`run`'s results).

    Returns:
        ``trials``; ``mean_error_share`` (the mean over trials of their
        ``mean_error_share``); ``final_tip_error_share`` (mean over trials) and
        ``final_tip_error_share_max``; ``max_error_share`` (the largest); the totals of
        ``stalled_frames``, ``crossing_frames``, ``chord_crossings``, ``jump_frames``,
        ``unconverged`` and ``seconds``; ``trials_stalled`` (trials with a stalled frame);
        ``seconds_per_trial``.
    """
    sums = [t["summary"] for t in trials]
    total = float(sum(s["seconds"] for s in sums))
    return {
        "trials": len(sums),
        "mean_error_share": float(np.mean([s["mean_error_share"] for s in sums])),
        "final_tip_error_share": float(np.mean([s["final_tip_error_share"] for s in sums])),
        "final_tip_error_share_max": float(max(s["final_tip_error_share"] for s in sums)),
        "max_error_share": float(max(s["max_error_share"] for s in sums)),
        "stalled_frames": sum(s["stalled_frames"] for s in sums),
        "trials_stalled": sum(s["stalled_frames"] > 0 for s in sums),
        "crossing_frames": sum(s["crossing_frames"] for s in sums),
        "chord_crossings": sum(s["chord_crossings"] for s in sums),
        "jump_frames": sum(s["jump_frames"] for s in sums),
        "unconverged": sum(s["unconverged"] for s in sums),
        "seconds": total,
        "seconds_per_trial": total / len(sums),
    }


def replay_trials(
    trials: Sequence[Trial],
    params: ReplayParams,
    *,
    scale: float | None = None,
    fit: bool = True,
    file_format: str = "npz",
    on_frame: Callable[[int], None] | None = None,
) -> dict[str, Any]:
    """Replay every trial; every trial is set up (and checked) before the first runs.

    Args:
        trials: The trials, at least one.
        params: The physical parameters.
        scale: Metres per trial unit (default ``params.scale``).
        fit: Fit each trial's base pose (:func:`fit_base`).
        file_format: The format the trials were read from.
        on_frame: Called once per replayed frame.

    Returns:
        ``{"scale", "fit_base", "format", "params" (at the scale), "trials": [...],
        "summary": {...}}`` (:func:`run`, :func:`summarize`; the summary also gives
        ``setup_seconds``, the set-up of every trial, the simulator's first build and
        its compiled kernels' loading included).

    Raises:
        ValueError: For no trials, or a trial :func:`set_up` refuses.
    """
    if not trials:
        raise ValueError("trials must hold at least one trial, got none")
    start = time.perf_counter()
    setups = [set_up(t, params, scale=scale, fit=fit, file_format=file_format) for t in trials]
    setup_seconds = time.perf_counter() - start
    results = [run(s, on_frame) for s in setups]
    return {
        "scale": setups[0].scale,
        "fit_base": fit,
        "format": file_format,
        "params": setups[0].params.to_mapping(),
        "trials": results,
        "summary": {**summarize(results), "setup_seconds": setup_seconds},
    }
