"""Validators shared by every configuration: a ``ValueError`` naming the value, never a clamp."""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable


def check_finite(name: str, value: float) -> float:
    """Return ``value`` as float, or raise if it is not a finite number.

    Args:
        name: Parameter name used in the error message.
        value: The value to check.

    Raises:
        ValueError: If ``value`` is NaN, infinite or not a number.
    """
    kind = type(value)
    if kind is not float and kind is not int:  # the common cases first: this runs per step
        if kind is bool or not isinstance(value, numbers.Real):
            raise ValueError(f"{name} must be a finite number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return v


def check_positive(name: str, value: float) -> float:
    """Return ``value`` as float, or raise unless it is finite and > 0."""
    v = check_finite(name, value)
    if v <= 0.0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return v


def check_length(name: str, value: float, max_length: float) -> float:
    """A vine length: finite, > 0 and <= ``max_length`` (to 1e-9 m; returned clipped to it)."""
    v = check_positive(name, value)
    if v > max_length + 1e-9:
        raise ValueError(f"{name} must be <= max_length = {max_length} m, got {v} m")
    return min(v, max_length)


def check_nonnegative(name: str, value: float) -> float:
    """Return ``value`` as float, or raise unless it is finite and >= 0."""
    v = check_finite(name, value)
    if v < 0.0:
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    return v


def check_int_at_least(name: str, value: int, minimum: int) -> int:
    """Return ``value`` as int, or raise unless it is an integer >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    v = int(value)
    if v < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return v


def check_in_range(
    name: str,
    value: float,
    low: float,
    high: float,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """Return ``value`` as float, or raise unless it is finite and within the interval.

    Args:
        name: Parameter name used in the error message.
        value: The value to check.
        low: Lower bound.
        high: Upper bound.
        low_open: Exclude ``low`` itself.
        high_open: Exclude ``high`` itself.
    """
    v = check_finite(name, value)
    below = v <= low if low_open else v < low
    above = v >= high if high_open else v > high
    if below or above:
        interval = f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
        raise ValueError(f"{name} must be in {interval}, got {value!r}")
    return v


def check_probability(name: str, value: float) -> float:
    """Return ``value`` as float, or raise unless it is a probability in [0, 1]."""
    if isinstance(value, bool):
        raise ValueError(f"{name} must be a number in [0, 1], got {value!r}")
    return check_in_range(name, value, 0.0, 1.0)


def check_int_in(name: str, value: int, low: int, high: int) -> int:
    """Return ``value`` as int, or raise unless it is an integer in ``[low, high]``."""
    if (
        isinstance(value, bool)
        or not isinstance(value, numbers.Integral)
        or not low <= value <= high
    ):
        raise ValueError(f"{name} must be an integer in [{low}, {high}], got {value!r}")
    return int(value)


def check_kvec(name: str, k: object, limit: float) -> tuple[float, float]:
    """A curvature vector: two finite numbers with ``|k| <= limit`` (1/m).

    Raises:
        ValueError: Naming ``name`` otherwise.
    """
    if isinstance(k, (str, bytes)) or not isinstance(k, Iterable):
        raise ValueError(f"{name} must be a curvature vector (k1, k2) in 1/m, got {k!r}")
    values = list(k)
    if len(values) != 2:
        raise ValueError(f"{name} must be a curvature vector (k1, k2) in 1/m, got {k!r}")
    k1, k2 = (check_finite(f"{name}[{i}]", v) for i, v in enumerate(values))
    if math.hypot(k1, k2) > limit:
        raise ValueError(
            f"{name} must have |k| <= {limit:.4g} 1/m (a segment turns by at most pi), "
            f"got |k| = {math.hypot(k1, k2):.4g}"
        )
    return k1, k2


MAX_WIDTH, MAX_HEIGHT = 1280, 960
"""The largest frame a render may ask for (pixels): the base scenes' offscreen buffer."""


def check_frame_size(width: object, height: object) -> None:
    """Refuse a frame size outside 16..1280 by 16..960 pixels (one-line ``ValueError``)."""
    for name, value, top in (("width", width, MAX_WIDTH), ("height", height, MAX_HEIGHT)):
        if isinstance(value, bool) or not isinstance(value, int) or not 16 <= value <= top:
            raise ValueError(f"{name} must be an integer in [16, {top}], got {value!r}")
