"""The parameters a calibration fits, their search ranges, and how a sample becomes a file.

Every fitted parameter is one number of :class:`~vine_mujoco.config.replay_params.ReplayParams`
(or a ratio of two), searched in **trial units** where it is a length, so that the same
ranges suit a trial at any scale and the file's scale rule (``ReplayParams.at_scale``)
applies to the result. :data:`FIT_PARAMS` lists them:

================== ============= ======= ==========================================
name               range         scale   what it sets
================== ============= ======= ==========================================
clearance          2 - 12 units  linear  ``vine.robot_radius + wall_half_thickness``,
                                         split in the base parameters' ratio
robot_radius       1 - 8 units   linear  ``vine.robot_radius``
wall_half_thickness 0.5 - 6 units linear ``wall_half_thickness``
tip_friction       0 - 1         linear  ``vine.tip_friction``
segment_length     3 - 12 units  linear  ``vine.segment_length``
gamma_ratio        1 - 1e4 u^2   log     ``vine.gamma2 = vine.gamma1 * ratio``
                                         (``gamma1`` kept; units^2 converted to m^2)
growth_increment   0.5 - 4 units linear  ``vine.growth_increment``
kink_curvature     0 - 0.02 1/u  linear  ``vine.kink_radius = 1 / value`` (0: None, no
                                         wrinkling)
inverse_tension_length 0 - 0.035 1/u linear ``vine.tension_length = 1 / value`` (0:
                                         None, no body tension)
================== ============= ======= ==========================================

``inverse_tension_length`` stops at 1 / 28.6 units: on the DiffVine trials 1-3 (a
clearance of about 6 units) a tension length of 22-25 units and less turns the tip
head-on into a frictionless wall, where it stalls, so a fit stays a margin away from that
cliff. ``clearance`` sets both lengths it is the sum of, so it is refused beside
``robot_radius`` or ``wall_half_thickness``. Without obstacles the vine's equilibrium at
zero target curvature is straight for any weights (the paper's Eq. 3 is minimised by
kappa = 0), and under contact it depends on the weights' ratio only, so ``gamma1`` itself
is not a parameter. :data:`DEFAULT_FIT` is what ``--fit-params`` fits when not given.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from vine_mujoco.config.physical import MAX_SEGMENTS
from vine_mujoco.config.replay_params import ReplayParams


@dataclass(frozen=True)
class FitParam:
    """One fitted parameter: its range and how it is searched."""

    name: str
    low: float
    """Smallest value (trial units for a length, units^2 for ``gamma_ratio``)."""
    high: float
    """Largest value."""
    log: bool = False
    """Searched on a log scale."""
    unit: str = "units"
    """The value's unit, as the tables print it."""
    doc: str = ""
    """What it sets (one line)."""


FIT_PARAMS: dict[str, FitParam] = {
    p.name: p
    for p in (
        FitParam(
            "clearance",
            2.0,
            12.0,
            doc="robot_radius + wall_half_thickness, split in the base parameters' ratio",
        ),
        FitParam("robot_radius", 1.0, 8.0, doc="vine.robot_radius"),
        FitParam("wall_half_thickness", 0.5, 6.0, doc="wall_half_thickness"),
        FitParam("tip_friction", 0.0, 1.0, unit="", doc="vine.tip_friction"),
        FitParam("segment_length", 3.0, 12.0, doc="vine.segment_length"),
        FitParam(
            "gamma_ratio",
            1.0,
            1.0e4,
            log=True,
            unit="units^2",
            doc="vine.gamma2 / vine.gamma1 (gamma1 kept)",
        ),
        FitParam("growth_increment", 0.5, 4.0, doc="vine.growth_increment"),
        FitParam(
            "kink_curvature",
            0.0,
            0.02,
            unit="1/units",
            doc="1 / vine.kink_radius (0: no wrinkling)",
        ),
        FitParam(
            "inverse_tension_length",
            0.0,
            0.035,
            unit="1/units",
            doc="1 / vine.tension_length (0: no body tension)",
        ),
    )
}
"""The parameters a calibration can fit, by name (the module docstring's table)."""
DEFAULT_FIT = ("clearance", "tip_friction", "segment_length", "gamma_ratio", "growth_increment")
"""The parameters fitted when ``--fit-params`` is not given."""
_EXCLUSIVE = {"clearance": ("robot_radius", "wall_half_thickness")}


def parse_fit_params(names: str | Sequence[str] | None) -> tuple[str, ...]:
    """The fitted parameters' names, checked, in :data:`FIT_PARAMS`' order.

    Args:
        names: Comma-separated names or a sequence of names; None: :data:`DEFAULT_FIT`.

    Raises:
        ValueError: ``fit_params: ...`` for no name, an unknown or repeated name, or
            ``clearance`` beside one of the lengths it sets.
    """
    if names is None:
        return DEFAULT_FIT
    items = [n.strip() for n in names.split(",")] if isinstance(names, str) else list(names)
    if not items or any(not n for n in items):
        raise ValueError(f"fit_params must name parameters of {sorted(FIT_PARAMS)}, got {names!r}")
    for n in items:
        if n not in FIT_PARAMS:
            raise ValueError(f"fit_params: unknown parameter {n!r}; known: {sorted(FIT_PARAMS)}")
    if len(set(items)) != len(items):
        raise ValueError(f"fit_params: a parameter is named twice in {names!r}")
    for name, others in _EXCLUSIVE.items():
        both = [o for o in others if o in items]
        if name in items and both:
            raise ValueError(
                f"fit_params: {name} sets {' and '.join(others)}; it cannot be fitted beside "
                f"{both[0]}"
            )
    return tuple(n for n in FIT_PARAMS if n in items)


def base_values(params: ReplayParams) -> dict[str, float]:
    """Every :data:`FIT_PARAMS` value of ``params`` (trial units at ``params.scale``)."""
    v, s = params.vine, params.scale
    return {
        "clearance": params.clearance / s,
        "robot_radius": v.robot_radius / s,
        "wall_half_thickness": params.wall_half_thickness / s,
        "tip_friction": v.tip_friction,
        "segment_length": v.segment_length / s,
        "gamma_ratio": v.gamma2 / v.gamma1 / s**2,
        "growth_increment": v.growth_increment / s,
        "kink_curvature": 0.0 if v.kink_radius is None else s / v.kink_radius,
        "inverse_tension_length": 0.0 if v.tension_length is None else s / v.tension_length,
    }


def outside_ranges(params: ReplayParams, names: Sequence[str]) -> list[str]:
    """The parameters of ``names`` whose value in ``params`` lies outside its fitted range."""
    values = base_values(params)
    return [n for n in names if not FIT_PARAMS[n].low <= values[n] <= FIT_PARAMS[n].high]


def with_values(params: ReplayParams, values: Mapping[str, float]) -> ReplayParams:
    """``params`` with the fitted ``values`` set (trial units at ``params.scale``).

    Raises:
        ValueError: For an unknown name, a value outside its range (naming both), or
            parameters :class:`ReplayParams` refuses.
    """
    for name, value in values.items():
        p = FIT_PARAMS.get(name)
        if p is None:
            raise ValueError(f"fit_params: unknown parameter {name!r}; known: {sorted(FIT_PARAMS)}")
        if not (isinstance(value, (int, float)) and math.isfinite(value)):
            raise ValueError(f"{name} must be a finite number, got {value!r}")
        if not p.low <= value <= p.high:
            raise ValueError(f"{name} must be in [{p.low:g}, {p.high:g}] {p.unit}, got {value!r}")
    s, v = params.scale, params.vine
    vine: dict[str, float] = {}
    wall = params.wall_half_thickness
    if "clearance" in values:
        share = v.robot_radius / params.clearance
        vine["robot_radius"] = values["clearance"] * s * share
        wall = values["clearance"] * s * (1.0 - share)
    if "robot_radius" in values:
        vine["robot_radius"] = values["robot_radius"] * s
    if "wall_half_thickness" in values:
        wall = values["wall_half_thickness"] * s
    if "tip_friction" in values:
        vine["tip_friction"] = float(values["tip_friction"])
    if "segment_length" in values:
        vine["segment_length"] = values["segment_length"] * s
        vine["max_length"] = MAX_SEGMENTS * vine["segment_length"]  # ReplayParams' rule
    if "gamma_ratio" in values:
        vine["gamma2"] = v.gamma1 * values["gamma_ratio"] * s**2
    if "growth_increment" in values:
        vine["growth_increment"] = values["growth_increment"] * s
    if "kink_curvature" in values:
        k = float(values["kink_curvature"])
        vine["kink_radius"] = None if k == 0.0 else s / k
    if "inverse_tension_length" in values:
        k = float(values["inverse_tension_length"])
        vine["tension_length"] = None if k == 0.0 else s / k
    return dataclasses.replace(
        params, vine=dataclasses.replace(v, **vine), wall_half_thickness=wall
    )


def corner(params: ReplayParams, names: Sequence[str]) -> ReplayParams:
    """``params`` at the most demanding end of each fitted range (checked before a fit).

    The shortest segments (most segments per trial) and the largest clearance, robot
    radius and half-thickness (a start vine nearest a wall); the other parameters as in
    ``params``.
    """
    ends = {"segment_length": "low"}
    values = {
        n: getattr(FIT_PARAMS[n], ends.get(n, "high"))
        for n in names
        if n in ("segment_length", "clearance", "robot_radius", "wall_half_thickness")
    }
    return with_values(params, values)


def space_doc(names: Sequence[str]) -> dict[str, dict[str, object]]:
    """The fitted parameters' ranges as plain data (a study's settings, the JSON)."""
    return {
        n: {
            "low": FIT_PARAMS[n].low,
            "high": FIT_PARAMS[n].high,
            "log": FIT_PARAMS[n].log,
            "unit": FIT_PARAMS[n].unit,
        }
        for n in names
    }
