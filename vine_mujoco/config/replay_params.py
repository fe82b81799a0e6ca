"""The physical parameters of a replay of recorded trials (:class:`ReplayParams`), as YAML.

``vine-mujoco replay --params FILE`` reads them and a calibration writes them: the scale
they were made at, the vine, the simulator's settings, the contact form and the walls'
half-thickness, shared by every trial of a replay. A parameter file::

    description: the defaults (not calibrated)
    scale: 1/150                  # m per trial unit: a number, or "1/N"
    wall_half_thickness: 0.015    # m
    contact: ends                 # or chords
    vine:                         # VineConfig fields (m, J m, J m^3), all optional
      segment_length: 0.04
      robot_radius: 0.025
      gamma1: 1.0
      gamma2: 0.01
      tip_friction: 0.3
      growth_increment: 0.01
      length_scale: 1.0           # the tolerances' scale (VineConfig.length_scale)
    sim:                          # SimConfig fields, optional
      max_substeps: 400

Every key is optional (missing ones take :class:`ReplayParams`' defaults); an unknown
key, a wrong type or a value out of range is a one-line ``ValueError`` that starts with
the file and names the key (``FILE: vine.robot_radius must be > 0, got -1``).
``vine.max_length`` is not a parameter: a replay sets it per trial from the trial's
final length.

**Scales.** The lengths hold at ``scale`` metres per trial unit. At another scale S a
replay uses :meth:`ReplayParams.at_scale`: every length is multiplied by ``f = S /
scale`` (segment length, robot radius, growth increment, ``tension_length``,
``kink_radius``, the walls' half-thickness, and the vine's declared ``length_scale``,
which scales every length tolerance, ``sim.max_penetration`` included), ``gamma1`` (J m)
by f and ``gamma2``
(J m^3) by f^3. The strain energy (the paper's Eq. 3) of a joint configuration is then
the same, so the equilibria are the same shapes in trial units, and every tolerance is
the same number of units; the vine's robot radius, for example, stays the same number
of units.

**Shipped files** are package data in ``vine_mujoco/calibration/`` and are named by name
(``default``) or by the path ``models/calibration/NAME.yaml`` (:func:`params_path`).
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Literal

import yaml

from vine_mujoco.config.checks import check_positive
from vine_mujoco.config.outputs import write_text
from vine_mujoco.config.physical import MAX_SEGMENTS, SimConfig, VineConfig
from vine_mujoco.config.schema import parse
from vine_mujoco.config.yamlload import read_yaml_file

DEFAULT_SCALE = 1.0 / 150.0
"""The default scale (m per trial unit): the DiffVine trials' vines, 220-360 pixels
long, are then 1.5-2.4 m."""
SHIPPED_PREFIX = "models/calibration/"
"""A path under it names a shipped parameter file wherever the command runs."""
_SUFFIXES = (".yaml", ".yml")


def parse_scale(value: Any, name: str = "scale") -> float:
    """A scale (m per trial unit, finite and > 0) from a number or a ``"1/N"`` string.

    Raises:
        ValueError: Naming ``name``, for anything else.
    """
    if isinstance(value, str):
        match = re.fullmatch(r"\s*1\s*/\s*([0-9.eE+-]+)\s*", value)
        try:
            number = 1.0 / float(match.group(1)) if match else float(value)
        except (ValueError, ZeroDivisionError):
            number = math.nan
    elif isinstance(value, (int, float)) and not isinstance(value, bool):
        number = float(value)
    else:
        number = math.nan
    if not (math.isfinite(number) and number > 0.0):
        raise ValueError(f"{name} must be a number > 0 (m per trial unit) or 1/N, got {value!r}")
    return number


def _default_vine() -> VineConfig:
    return VineConfig(
        segment_length=0.04,
        robot_radius=0.025,
        growth_increment=0.01,
        max_length=MAX_SEGMENTS * 0.04,
    )


@dataclass(frozen=True)
class ReplayParams:
    """The shared physical parameters of a replay (see the module docstring).

    The defaults are a first guess for the DiffVine trials' vine at 1/150 m per unit (not
    calibrated): a vine 3.75 units in radius (2.5 cm), walls 2.25 units in
    half-thickness, so the vine's centre line keeps 6 units (4 cm) from a wall's centre
    line; segments of 6 units (4 cm), at most 60 over the longest trial; growth
    increments of 1.5 units (1 cm) while sliding; the package's bending weights and tip
    friction.
    """

    scale: float = DEFAULT_SCALE
    """Metres per trial unit at which the lengths below hold (> 0)."""
    vine: VineConfig = field(default_factory=_default_vine)
    """The vine (m). Its ``max_length`` is not a parameter: it is set to the longest vine
    of :data:`MAX_SEGMENTS` segments, and a replay sets each trial's from the trial's
    final length."""
    sim: SimConfig = field(default_factory=SimConfig)
    """The simulator's settings."""
    contact: Literal["ends", "chords"] = "ends"
    """Where the vine collides (``VineSim``'s ``contact``)."""
    wall_half_thickness: float = 0.015
    """Half-thickness of the trial's walls (m, >= 1e-4): the walls are measured as
    lines; the vine keeps ``robot_radius + wall_half_thickness`` from their centre line."""
    description: str = ""
    """Free text: what the parameters are (a calibration says what it fitted them on)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "scale", parse_scale(self.scale))
        if not isinstance(self.vine, VineConfig):
            raise ValueError(f"vine must be a VineConfig, got {self.vine!r}")
        longest = MAX_SEGMENTS * self.vine.segment_length
        if self.vine.max_length != longest:  # not a parameter: a replay sets it per trial
            object.__setattr__(self, "vine", dataclasses.replace(self.vine, max_length=longest))
        if not isinstance(self.sim, SimConfig):
            raise ValueError(f"sim must be a SimConfig, got {self.sim!r}")
        if self.contact not in ("ends", "chords"):
            raise ValueError(f"contact must be one of ['ends', 'chords'], got {self.contact!r}")
        check_positive("wall_half_thickness", self.wall_half_thickness)
        if self.wall_half_thickness < 1e-4:
            raise ValueError(
                f"wall_half_thickness must be >= 0.0001 m, got {self.wall_half_thickness!r}"
            )
        object.__setattr__(self, "wall_half_thickness", float(self.wall_half_thickness))
        if not isinstance(self.description, str):
            raise ValueError(f"description must be a string, got {self.description!r}")

    @property
    def clearance(self) -> float:
        """Distance the vine's centre line keeps from a wall's centre line (m)."""
        return self.vine.robot_radius + self.wall_half_thickness

    def at_scale(self, scale: float) -> ReplayParams:
        """These parameters at ``scale`` m per unit: lengths times ``scale / self.scale``.

        The vine's declared ``length_scale`` is multiplied by the factor too (so every
        length tolerance, ``sim.max_penetration`` included, is the same in units),
        ``gamma1`` by the factor and ``gamma2`` by its cube (the strain energy of a joint
        configuration is unchanged); the vine's ``max_length`` is the
        longest vine of :data:`MAX_SEGMENTS` segments. At ``self.scale`` itself the
        parameters are returned as they are.

        Raises:
            ValueError: For a scale that is not > 0.
        """
        scale = parse_scale(scale)
        if scale == self.scale:
            return self
        f = scale / self.scale
        v = self.vine
        segment = v.segment_length * f
        vine = dataclasses.replace(
            v,
            segment_length=segment,
            robot_radius=v.robot_radius * f,
            growth_increment=v.growth_increment * f,
            gamma1=v.gamma1 * f,
            gamma2=v.gamma2 * f**3,
            max_length=MAX_SEGMENTS * segment,
            tension_length=None if v.tension_length is None else v.tension_length * f,
            kink_radius=None if v.kink_radius is None else v.kink_radius * f,
            length_scale=v.length_scale * f,
        )
        return dataclasses.replace(
            self, scale=scale, vine=vine, wall_half_thickness=self.wall_half_thickness * f
        )

    def env_mapping(self) -> dict[str, Any]:
        """The env's physical configuration from these parameters, as a preset's ``env`` keys.

        ``{"vine": {...}, "sim": {...}}``: the vine (m, as written; its ``max_length`` left
        out, the env sets it to ``s_max``) and the solver's settings. The walls'
        half-thickness and the contact form are a replay's: an env's walls carry their own
        thickness and it collides at segment ends.
        """
        vine = dataclasses.asdict(self.vine)
        vine.pop("max_length")
        return {"vine": vine, "sim": dataclasses.asdict(self.sim)}

    def to_mapping(self) -> dict[str, Any]:
        """The parameters as the mapping a file holds (every key; ``max_length`` left out)."""
        vine = dataclasses.asdict(self.vine)
        vine.pop("max_length")
        return {
            "description": self.description,
            "scale": self.scale,
            "wall_half_thickness": self.wall_half_thickness,
            "contact": self.contact,
            "vine": vine,
            "sim": dataclasses.asdict(self.sim),
        }

    @classmethod
    def from_mapping(cls, data: Any, source: str = "params") -> ReplayParams:
        """Parameters from a file's mapping (see the module docstring).

        Raises:
            ValueError: One line starting with ``source``: not a mapping, an unknown
                key, ``vine.max_length``, a wrong type or a value out of range (naming
                its key).
        """
        try:
            return _from_mapping(cls, data)
        except ValueError as exc:
            raise ValueError(f"{source}: {' '.join(str(exc).split())}") from None


def _from_mapping(cls: type[ReplayParams], data: Any) -> ReplayParams:
    if not isinstance(data, dict):
        raise ValueError(f"must be a mapping of parameters, got {data!r}")
    known = [f.name for f in dataclasses.fields(cls)]
    for key in data:
        if key not in known:
            raise ValueError(f"{key}: unknown key; known keys: {sorted(known)}")
    kwargs: dict[str, Any] = {}
    if "scale" in data:
        kwargs["scale"] = parse_scale(data["scale"])
    if "vine" in data:
        vine = data["vine"]
        if not isinstance(vine, dict):
            raise ValueError(f"vine must be a mapping of VineConfig fields, got {vine!r}")
        if "max_length" in vine:
            raise ValueError(
                "vine.max_length: not a parameter (a replay sets it per trial from the "
                "trial's final length)"
            )
        fields = sorted(f.name for f in dataclasses.fields(VineConfig) if f.name != "max_length")
        for key in vine:
            if key not in fields:
                raise ValueError(f"vine.{key}: unknown key; known keys: {fields}")
        segment = vine.get("segment_length", _default_vine().segment_length)
        defaults = dataclasses.asdict(_default_vine())
        defaults.pop("max_length")
        merged = {**defaults, **vine}
        if isinstance(segment, (int, float)) and not isinstance(segment, bool) and segment > 0:
            merged["max_length"] = MAX_SEGMENTS * float(segment)
        kwargs["vine"] = parse(VineConfig, merged, "vine")
    if "sim" in data:
        kwargs["sim"] = parse(SimConfig, data["sim"], "sim")
    rest = {k: data[k] for k in ("contact", "wall_half_thickness", "description") if k in data}
    if rest:
        parsed = parse(cls, rest)
        kwargs.update({k: getattr(parsed, k) for k in rest})
    return cls(**kwargs)


def _shipped_dir() -> Path:
    return Path(str(resources.files("vine_mujoco") / "calibration"))


def shipped_params() -> list[str]:
    """The names of the parameter files that ship with the package (``default``)."""
    return sorted(p.stem for p in _shipped_dir().glob("*.yaml"))


def params_path(value: str | os.PathLike[str]) -> Path:
    """The parameter file ``value`` names: a file, else a shipped file's.

    An existing file is used as it is. Otherwise a bare name (no folder, no ``.yaml``)
    or a path ``models/calibration/NAME.yaml`` names the shipped file ``NAME``.

    Raises:
        ValueError: If it is neither, listing the shipped names.
    """
    p = Path(value)
    if p.is_file():
        return p
    text = os.fspath(value).replace(os.sep, "/")
    name = text.removeprefix(SHIPPED_PREFIX)
    if name.lower().endswith(_SUFFIXES) and text.startswith(SHIPPED_PREFIX):
        name = name.rsplit(".", 1)[0]
    if "/" not in name and not name.lower().endswith(_SUFFIXES):
        shipped = _shipped_dir() / f"{name}.yaml"
        if shipped.is_file():
            return shipped
    raise ValueError(
        f"params: {str(value)!r} is no file and names no shipped parameter file "
        f"(shipped: {', '.join(shipped_params())})"
    )


def load_params(value: str | os.PathLike[str]) -> ReplayParams:
    """Read the parameter file ``value`` names (:func:`params_path`).

    Raises:
        ValueError: One line naming the file: missing, unreadable, invalid YAML, empty,
            or a key :meth:`ReplayParams.from_mapping` refuses.
    """
    path = params_path(value)
    data = read_yaml_file(path, "parameter file", "write '{}' for the defaults")
    return ReplayParams.from_mapping(data, str(path))


def write_params(path: str | os.PathLike[str], params: ReplayParams) -> Path:
    """Write ``params`` to ``path`` as YAML, atomically (an existing file is replaced).

    Every key is written; :func:`load_params` reads back equal parameters.

    Returns:
        The path written.

    Raises:
        ValueError: If ``path`` does not end in ``.yaml``/``.yml`` or cannot be written.
    """
    path = Path(path)
    if path.suffix.lower() not in _SUFFIXES:
        raise ValueError(f"params must end in one of {_SUFFIXES}, got {str(path)!r}")
    text = yaml.safe_dump(params.to_mapping(), default_flow_style=False, sort_keys=False)
    return write_text(path, text, "params")
