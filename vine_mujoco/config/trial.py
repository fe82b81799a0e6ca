"""Trials: recorded growths of a vine robot (real or simulated), as data.

A :class:`Trial` is what a camera saw of one growth: per frame the backbone points, base
first, among fixed obstacles, all in the trial's units (``unit`` metres each, or None
when the recording has no scale, as video pixels). Everything is in one plane frame, the
walls' frame, where the base pose is ``base = (x, y, heading)`` (heading in rad from +x
toward +y). The files that hold trials (the public DiffVine format, an npz format of
ours) are read and written by :mod:`~vine_mujoco.config.trial_files`.

Invalid fields raise a one-line ``ValueError`` naming the field (``times must be strictly
increasing ...``, ``frames[3] point 7 is not finite ...``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

TIME_UNITS = ("s", "frame")
"""The units a trial's times can be in: seconds, or frame indices (no timestamps)."""


def _float_tuple(name: str, value: Any, size: int) -> tuple[float, ...]:
    """``value`` as a tuple of ``size`` finite floats, or a ``ValueError`` naming ``name``."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {size} finite numbers, got {value!r}") from None
    if arr.shape != (size,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be {size} finite numbers, got {value!r}")
    return tuple(float(v) for v in arr)


def _frozen(arr: NDArray[np.float64]) -> NDArray[np.float64]:
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Trial:
    """One recorded growth: the backbone per frame, the obstacles and the base pose.

    Equality compares every field exactly (arrays element by element). The arrays are
    read-only copies.
    """

    name: str
    """The trial's name (a DiffVine trial's folder name, an npz trial's file stem)."""
    frames: tuple[NDArray[np.float64], ...]
    """Per frame the backbone points, base first, shape (n_t, 2), n_t >= 2 (trial units,
    the walls' frame). The first point is where the vine is first seen, which may be a
    stretch from the base (the base region can be hidden)."""
    times: NDArray[np.float64]
    """The frames' times, shape (T,), strictly increasing (in :attr:`time_unit`)."""
    walls: tuple[tuple[float, float, float, float], ...] = ()
    """Wall segments ``(x1, y1, x2, y2)`` (trial units, non-zero length; lines with no
    thickness as measured)."""
    circles: tuple[tuple[float, float, float], ...] = ()
    """Circular obstacles ``(x, y, r)`` (trial units, r > 0)."""
    unit: float | None = None
    """Metres per trial unit (> 0), or None when the recording has no scale."""
    base: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """The base pose ``(x, y, heading)``: position in trial units, heading in rad from +x
    toward +y (the direction the vine grows from the base)."""
    time_unit: str = "s"
    """The unit of :attr:`times`: ``"s"`` or ``"frame"`` (frame indices)."""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise ValueError(f"name must be a string, got {self.name!r}")
        frames = []
        for t, frame in enumerate(self.frames):
            try:
                arr = np.array(frame, dtype=np.float64)
            except (TypeError, ValueError):
                raise ValueError(f"frames[{t}] must be numbers, shape (n, 2)") from None
            if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 2:
                raise ValueError(
                    f"frames[{t}] must have shape (n, 2) with n >= 2 points, got {arr.shape}"
                )
            if not np.all(np.isfinite(arr)):
                bad = int(np.flatnonzero(~np.all(np.isfinite(arr), axis=1))[0])
                raise ValueError(f"frames[{t}] point {bad} is not finite: {arr[bad].tolist()}")
            frames.append(_frozen(arr))
        if len(frames) < 2:
            raise ValueError(f"frames must hold at least 2 frames, got {len(frames)}")
        object.__setattr__(self, "frames", tuple(frames))
        try:
            times = np.array(self.times, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError("times must be numbers, one per frame") from None
        if times.shape != (len(frames),):
            raise ValueError(f"times must have shape ({len(frames)},), got {times.shape}")
        if not np.all(np.isfinite(times)):
            raise ValueError(f"times must be finite, got {times[~np.isfinite(times)][0]}")
        if np.any(np.diff(times) <= 0.0):
            k = int(np.flatnonzero(np.diff(times) <= 0.0)[0])
            raise ValueError(
                f"times must be strictly increasing, got {times[k]} then {times[k + 1]} "
                f"(frames {k} and {k + 1})"
            )
        object.__setattr__(self, "times", _frozen(times))
        walls = tuple(_float_tuple(f"walls[{k}]", w, 4) for k, w in enumerate(self.walls))
        for k, (x1, y1, x2, y2) in enumerate(walls):
            if x1 == x2 and y1 == y2:
                raise ValueError(f"walls[{k}] must have non-zero length, got ({x1}, {y1}) twice")
        object.__setattr__(self, "walls", walls)
        circles = tuple(_float_tuple(f"circles[{k}]", c, 3) for k, c in enumerate(self.circles))
        for k, (_, _, r) in enumerate(circles):
            if r <= 0.0:
                raise ValueError(f"circles[{k}] radius must be > 0, got {r}")
        object.__setattr__(self, "circles", circles)
        if self.unit is not None:
            if (
                isinstance(self.unit, bool)
                or not isinstance(self.unit, (int, float, np.floating, np.integer))
                or not math.isfinite(self.unit)
                or self.unit <= 0.0
            ):
                raise ValueError(f"unit must be None or a finite number > 0, got {self.unit!r}")
            object.__setattr__(self, "unit", float(self.unit))
        object.__setattr__(self, "base", _float_tuple("base", self.base, 3))
        if self.time_unit not in TIME_UNITS:
            raise ValueError(f"time_unit must be one of {TIME_UNITS}, got {self.time_unit!r}")

    @property
    def n_frames(self) -> int:
        """Number of frames T."""
        return len(self.frames)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Trial):
            return NotImplemented
        return (
            self.name == other.name
            and self.walls == other.walls
            and self.circles == other.circles
            and self.unit == other.unit
            and self.base == other.base
            and self.time_unit == other.time_unit
            and np.array_equal(self.times, other.times)
            and len(self.frames) == len(other.frames)
            and all(np.array_equal(a, b) for a, b in zip(self.frames, other.frames, strict=True))
        )
