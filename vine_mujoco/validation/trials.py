"""Recorded trials (:class:`~vine_mujoco.config.trial.Trial`): length estimates, synthetic trials.

* :func:`estimate_lengths`: the vine's length in each frame of a trial (trial units),
  robust to the pixel jitter and backward jumps of points extracted from video;
* :func:`synthetic_trial`: a trial recorded from the MuJoCo simulator
  (:class:`~vine_mujoco.physics.sim.VineSim`) as a camera would see it (points about a
  unit apart, jitter, the base region hidden), so that tests and calibration have trials
  with a known truth and no licence question;
* :func:`measured_lengths`, :func:`median_filter`, :func:`isotonic_fit`: the steps of
  the estimate.

Lengths and positions are in trial units (``trial.unit`` metres each, when known) unless
a name says metres. Invalid arguments raise a one-line ``ValueError`` naming the argument.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config import VineConfig, Wall, check_nonnegative, check_positive
from vine_mujoco.config.checks import check_int_at_least
from vine_mujoco.config.trial import Trial
from vine_mujoco.physics.sim import VineSim

LENGTH_STRIDE = 8
"""Default point stride of :func:`measured_lengths`: chords over every 8th point (about 8
units for points a unit apart, as the DiffVine trials' pixels are)."""
LENGTH_WINDOW = 5
"""Default median-filter window of :func:`estimate_lengths` (frames): a backward (or
forward) jump lasting up to two frames is removed whole."""

SYNTHETIC_WALLS: tuple[Wall, ...] = (Wall(0.9, -0.3, 1.9, 0.7, 0.02),)
"""The default wall of :func:`synthetic_trial` (the vine's frame, m): slanted 45 degrees
across the straight vine's path (its centre line crosses +x at 1.2 m), so that the tip
meets it at about 1.13 m (its reach, half-thickness plus robot radius, is 0.07 m) and
slides along it up-left of the wall's normal, the friction cone being 16.7 degrees."""


def measured_lengths(trial: Trial, stride: int = LENGTH_STRIDE) -> NDArray[np.float64]:
    """Per frame, the length the points show plus the hidden stretch at the base.

    ``L_t = |q_0 - base| + sum_i |q_{i+1} - q_i|`` (trial units), with ``q`` every
    ``stride``-th point of the frame (base first, the first and the last point always
    kept) and ``base`` the trial's base position: chords through the points, and the
    straight line from the base to the first point seen (the base region is often hidden).
    No smoothing.

    Points traced on a pixel grid are a staircase whose polyline is longer than the curve
    (up to 8% for a line 22.5 degrees off the grid's axes); chords over ``stride`` points
    keep that excess and the jitter's (about ``n sigma^2 / (stride^2 spacing)`` for n
    points ``spacing`` apart with jitter sigma) small, while a chord of a bend of
    curvature kappa is short of its arc by only ``kappa^2 c^3 / 24``.

    Args:
        trial: The trial.
        stride: Take every ``stride``-th point, an integer >= 1 (1: every point).

    Returns:
        Shape (T,), trial units.

    Raises:
        ValueError: If ``stride`` is not an integer >= 1.
    """
    stride = check_int_at_least("stride", stride, 1)
    base = np.array(trial.base[:2])
    out = np.empty(trial.n_frames)
    for t, f in enumerate(trial.frames):
        q = f[::stride] if (len(f) - 1) % stride == 0 else np.vstack([f[::stride], f[-1:]])
        out[t] = float(np.hypot(*(q[0] - base)) + np.sum(np.hypot(*np.diff(q, axis=0).T)))
    return out


def median_filter(values: NDArray[np.float64], window: int) -> NDArray[np.float64]:
    """The running median of ``values`` over ``window`` samples centred on each.

    Near the ends the window shrinks symmetrically to the samples there are (sample i < h
    = ``window // 2`` from an end takes the median of the ``2 i + 1`` centred on it; the
    end samples are kept as they are), so that a steady trend is not shifted there.

    Raises:
        ValueError: If ``window`` is not an odd integer >= 1 or ``values`` is not 1-D.
    """
    window = check_int_at_least("window", window, 1)
    if window % 2 == 0:
        raise ValueError(f"window must be odd, got {window}")
    values = np.asarray(values, dtype=np.float64)
    if values.ndim != 1:
        raise ValueError(f"values must be 1-D, got shape {values.shape}")
    h, n = window // 2, values.size
    return np.array(
        [
            np.median(values[i - w : i + w + 1])
            for i, w in ((i, min(h, i, n - 1 - i)) for i in range(n))
        ]
    )


def isotonic_fit(values: NDArray[np.float64]) -> NDArray[np.float64]:
    """The non-decreasing sequence closest to ``values`` in least squares.

    Pool-adjacent-violators: runs that decrease are replaced by their mean until none
    does. Exact (no tolerance); a non-decreasing input is returned unchanged.

    Raises:
        ValueError: If ``values`` is not 1-D.
    """
    values = np.asarray(values, dtype=np.float64)
    if values.ndim != 1:
        raise ValueError(f"values must be 1-D, got shape {values.shape}")
    means: list[float] = []
    sizes: list[int] = []
    for v in values:
        means.append(float(v))
        sizes.append(1)
        while len(means) > 1 and means[-2] > means[-1]:
            m2, n2 = means.pop(), sizes.pop()
            m1, n1 = means.pop(), sizes.pop()
            means.append((m1 * n1 + m2 * n2) / (n1 + n2))
            sizes.append(n1 + n2)
    return np.repeat(np.array(means), sizes)


def estimate_lengths(
    trial: Trial, window: int = LENGTH_WINDOW, stride: int = LENGTH_STRIDE
) -> NDArray[np.float64]:
    """The vine's length in each frame of ``trial`` (trial units), never decreasing.

    The measured lengths (:func:`measured_lengths`: chords over every ``stride``-th point
    plus the straight stretch from the base to the first point) are smoothed by a running
    median over ``window`` frames (:func:`median_filter`; a jump of up to ``window // 2``
    frames is removed whole), then replaced by their least-squares non-decreasing fit
    (:func:`isotonic_fit`): a vine grows from its tip and never gets shorter. On a steady
    growth an outlier inside the median's window shifts it by up to one frame's growth;
    what is left is the points' own bias (:func:`measured_lengths`), and a hidden base
    region that is not straight is measured by its chord.

    Args:
        trial: The trial.
        window: The median filter's window (frames), an odd integer >= 1 (1: none).
        stride: The point stride of :func:`measured_lengths`, an integer >= 1.

    Returns:
        Shape (T,), trial units, non-decreasing.

    Raises:
        ValueError: For a ``window`` or ``stride`` out of range.
    """
    return isotonic_fit(median_filter(measured_lengths(trial, stride), window))


def _resample(points: NDArray[np.float64], start: float, spacing: float) -> NDArray[np.float64]:
    """Points along the polyline ``points``, arc length ``start`` to the end, <= ``spacing`` apart.

    Evenly spaced, the end included; linear interpolation between the polyline's points.
    """
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
    n = int(math.ceil((s[-1] - start) / spacing - 1e-9)) + 1
    at = np.linspace(start, s[-1], max(n, 2))
    return np.column_stack([np.interp(at, s, points[:, 0]), np.interp(at, s, points[:, 1])])


def synthetic_trial(
    *,
    name: str = "synthetic",
    walls: Sequence[Wall] = SYNTHETIC_WALLS,
    vine: VineConfig | None = None,
    start_length: float = 0.2,
    final_length: float = 1.67,
    frames: int = 150,
    unit: float = 1.0 / 150.0,
    base: tuple[float, float, float] = (0.0, 0.0, 0.0),
    spacing: float = 1.0,
    hidden: float = 10.0,
    jitter: float = 0.0,
    seed: int = 0,
) -> Trial:
    """A trial recorded from the simulator: a straight vine grown into the walls.

    The vine (:class:`~vine_mujoco.physics.sim.VineSim`, zero target curvature, no
    steering) starts at ``start_length`` and grows by equal steps to ``final_length``
    (unless a wall stalls its tip), one frame per control step, frame 0 the start. Each
    frame is what a camera sees of the backbone: points evenly spaced by at most
    ``spacing`` along it, from arc length ``hidden`` (the base region is hidden) to the
    tip, converted to trial units (``unit`` metres each), rotated by the base heading and
    moved to the base position, then jittered by independent normal noise of standard
    deviation ``jitter`` on each coordinate (seeded by ``seed``). The defaults give a
    vine of about 250 units (1.67 m) that meets the slanted wall :data:`SYNTHETIC_WALLS`
    at about 170 units and slides along it for the last 80.

    The simulation is in the vine's frame, in metres (``walls``, ``vine``,
    ``start_length``, ``final_length``: base at the origin, heading +x); the camera's
    numbers are in trial units (``base`` position, ``spacing``, ``hidden``, ``jitter``).
    The trial's walls are the walls' centre lines; its times are the frame indices
    (``time_unit="frame"``) and its ``unit`` is ``unit``.

    Args:
        name: The trial's name.
        walls: The walls (vine's frame, m).
        vine: The vine's parameters; default :class:`~vine_mujoco.config.VineConfig` with
            ``max_length = final_length``.
        start_length: Length at frame 0 (m), longer than ``hidden`` units.
        final_length: Length at the last frame (m), at least ``start_length`` and at most
            ``vine.max_length``.
        frames: Number of frames T >= 2.
        unit: Metres per trial unit, > 0.
        base: Base pose ``(x, y, heading)`` in the trial's frame (trial units, rad).
        spacing: Largest distance between successive points along the backbone (units).
        hidden: Length of the hidden base region (units, >= 0).
        jitter: Standard deviation of the points' noise (units, >= 0).
        seed: Seed of the noise.

    Raises:
        ValueError: For an invalid argument (naming it), or walls the simulator refuses.
    """
    frames = check_int_at_least("frames", frames, 2)
    unit = check_positive("unit", unit)
    spacing = check_positive("spacing", spacing)
    hidden = check_nonnegative("hidden", hidden)
    jitter = check_nonnegative("jitter", jitter)
    start_length = check_positive("start_length", start_length)
    final_length = check_positive("final_length", final_length)
    if final_length < start_length:
        raise ValueError(
            f"final_length must be >= start_length = {start_length} m, got {final_length} m"
        )
    if start_length / unit <= hidden:
        raise ValueError(
            f"start_length must be longer than the hidden {hidden} units "
            f"({hidden * unit:.4g} m), got {start_length} m"
        )
    bx, by, heading = (float(v) for v in base)
    for label, v in (("base x", bx), ("base y", by), ("base heading", heading)):
        if not math.isfinite(v):
            raise ValueError(f"{label} must be a finite number, got {v!r}")
    if vine is None:
        vine = VineConfig(max_length=final_length)
    sim = VineSim(vine=vine, obstacles=list(walls), length=start_length, kappa=0.0)
    rot = np.array(
        [[math.cos(heading), -math.sin(heading)], [math.sin(heading), math.cos(heading)]]
    )
    offset = np.array([bx, by])

    def to_trial(p: NDArray[np.float64]) -> NDArray[np.float64]:
        return (np.asarray(p, dtype=np.float64) / unit) @ rot.T + offset

    rng = np.random.default_rng(seed)
    ds = (final_length - start_length) / (frames - 1)
    seen = []
    for t in range(frames):
        if t > 0:  # the last step ends at final_length exactly (no rounding past it)
            sim.step(ds=max(min(ds, final_length - sim.length), 0.0), dkappa=0.0)
        pts = _resample(to_trial(sim.points()), hidden, spacing)
        if jitter > 0.0:
            pts = pts + rng.normal(0.0, jitter, pts.shape)
        seen.append(pts)
    trial_walls = []
    for w in walls:
        (x1, y1), (x2, y2) = to_trial([[w.x1, w.y1], [w.x2, w.y2]])
        trial_walls.append((float(x1), float(y1), float(x2), float(y2)))
    return Trial(
        name=name,
        frames=tuple(seen),
        times=np.arange(frames, dtype=np.float64),
        walls=tuple(trial_walls),
        unit=unit,
        base=(bx, by, heading),
        time_unit="frame",
    )
