"""Scenes: the obstacles of a run (circles and walls), read from and written to YAML.

A scene file holds the top-level key ``obstacles``, a list of one-key mappings (SI
units, metres), and optionally ``base``, where the vine's base stands and heads::

    obstacles:
      - circle: [1.0, 2.0, 0.5]             # centre x, y and radius
      - wall: [2.0, -1.0, 3.0, 1.0, 0.05]   # from (x1, y1) to (x2, y2), half-thickness
    base: [0.0, 0.0, 0.0]                   # x, y (m) and heading (rad); the default

The index of an entry in :attr:`Scene.obstacles` is its identity everywhere (contact
records say ``obstacle: k``). Errors are one ``ValueError`` whose message starts with
the source (the file's path) and names the key path, e.g. ``scene.yaml: obstacles[1]:
wall must be [x1, y1, x2, y2, half_thickness], got [1.0, 2.0]``. The world bound and the
base check need the robot's radius and are
:func:`~vine_mujoco.config.obstacles.check_obstacles`'s.

The shipped scenes (:data:`SHIPPED_SCENES`) are the YAML files in ``vine_mujoco/scenes``;
``paper`` is the obstacle of the paper's third experiment.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from vine_mujoco.config.obstacles import (
    MIN_OBSTACLE_SIZE,
    BasePose,
    Obstacle,
    SceneObstacle,
    Wall,
    as_base,
    as_obstacles,
)
from vine_mujoco.config.outputs import write_text
from vine_mujoco.config.yamlload import read_yaml_file

_FIELDS = {
    "circle": ("x", "y", "radius"),
    "wall": ("x1", "y1", "x2", "y2", "half_thickness"),
}
"""The entry kinds of a scene file and the names of their numbers, in order."""
_SUFFIXES = (".yaml", ".yml")


def _scene_dir() -> Path:
    return Path(str(resources.files("vine_mujoco").joinpath("scenes")))


SHIPPED_SCENES: tuple[str, ...] = tuple(sorted(p.stem for p in _scene_dir().glob("*.yaml")))
"""Names of the scenes shipped with the package (``vine_mujoco/scenes/NAME.yaml``)."""


def _number(value: Any, path: str) -> float:
    """``value`` as a finite float (a bool or a string is not a number), or a ``ValueError``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{path} must be a finite number, got {value!r}")
    return float(value)


def _entry(entry: Any, path: str) -> SceneObstacle:
    """One ``{circle: [...]}`` or ``{wall: [...]}`` entry at key path ``path``."""
    if not isinstance(entry, Mapping) or len(entry) != 1 or next(iter(entry)) not in _FIELDS:
        raise ValueError(
            f"{path} must be a mapping with one key, 'circle' or 'wall', got {entry!r}"
        )
    kind, values = next(iter(entry.items()))
    names = _FIELDS[kind]
    if not isinstance(values, (list, tuple)) or len(values) != len(names):
        raise ValueError(f"{path}: {kind} must be [{', '.join(names)}], got {values!r}")
    nums = [_number(v, f"{path}.{kind}[{i}]") for i, v in enumerate(values)]
    if nums[-1] <= 0.0:
        last = f"{path}.{kind}[{len(nums) - 1}]"
        raise ValueError(f"{last}: {names[-1]} must be > 0, got {values[-1]!r}")
    try:
        return Obstacle(*nums) if kind == "circle" else Wall(*nums)
    except ValueError as exc:
        raise ValueError(f"{path}.{kind}: {exc}") from None


@dataclass(frozen=True)
class Scene:
    """The obstacles of a run: circles (:class:`Obstacle`) and walls (:class:`Wall`)."""

    obstacles: tuple[SceneObstacle, ...] = ()
    """The obstacles, in order: an entry's index is its identity (``obstacle: k`` in
    contact records). Any form :func:`~vine_mujoco.config.obstacles.as_obstacles` takes
    (a list becomes a tuple)."""
    base: BasePose = BasePose()
    """Where the vine's base stands and heads (default the origin, heading +x); the
    obstacles are in the world frame (:class:`~vine_mujoco.config.obstacles.BasePose`)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "obstacles", as_obstacles(self.obstacles))
        object.__setattr__(self, "base", as_base(self.base))

    @property
    def circles(self) -> tuple[Obstacle, ...]:
        """The circular obstacles, in scene order."""
        return tuple(o for o in self.obstacles if isinstance(o, Obstacle))

    @property
    def walls(self) -> tuple[Wall, ...]:
        """The walls, in scene order."""
        return tuple(o for o in self.obstacles if isinstance(o, Wall))

    @classmethod
    def from_mapping(cls, data: Any, source: str = "scene") -> Scene:
        """Parse a scene mapping (as read from YAML, see the module docstring).

        Args:
            data: A mapping with the key ``obstacles``, a list (``[]`` for a scene
                without obstacles), and optionally ``base: [x, y, heading]`` (m, m, rad).
            source: Where ``data`` came from (a file's path), the start of error messages.

        Raises:
            ValueError: ``"{source}: {key path} ..."`` for a non-mapping, an unknown key,
                a missing or non-list ``obstacles`` or a malformed entry (a missing or
                null list is refused: an empty scene is written ``obstacles: []``).
        """
        if not isinstance(data, Mapping):
            raise ValueError(f"{source}: must be a mapping with the key 'obstacles', got {data!r}")
        unknown = [k for k in data if k not in ("obstacles", "base")]
        if "dimension" in unknown:
            raise ValueError(
                f"{source}: dimension: a 3D scene file, read by the --3d forms of shape, "
                "export-model, render and stress (a planar one has no dimension key)"
            )
        if unknown:
            raise ValueError(
                f"{source}: {unknown[0]}: unknown key; known keys: ['obstacles', 'base']"
            )
        if data.get("obstacles") is None:
            raise ValueError(
                f"{source}: no obstacles list (write 'obstacles: []' for a scene without obstacles)"
            )
        entries = data["obstacles"]
        if not isinstance(entries, (list, tuple)):
            raise ValueError(f"{source}: obstacles must be a list, got {entries!r}")
        try:
            obstacles = tuple(_entry(e, f"obstacles[{k}]") for k, e in enumerate(entries))
            base = data.get("base")
            if base is not None:
                if not isinstance(base, (list, tuple)) or len(base) != 3:
                    raise ValueError(f"base must be [x, y, heading], got {base!r}")
                base = BasePose(*(_number(v, f"base[{i}]") for i, v in enumerate(base)))
            return cls(obstacles, as_base(base))
        except ValueError as exc:
            raise ValueError(f"{source}: {exc}") from None

    def to_mapping(self) -> dict[str, Any]:
        """The scene file's form (floats): ``Scene.from_mapping(s.to_mapping()) == s``."""
        out = []
        for o in self.obstacles:
            kind = "circle" if isinstance(o, Obstacle) else "wall"
            out.append({kind: [float(getattr(o, name)) for name in _FIELDS[kind]]})
        if self.base.identity:
            return {"obstacles": out}
        return {"obstacles": out, "base": [self.base.x, self.base.y, self.base.heading]}


def load_scene(path: str | os.PathLike[str]) -> Scene:
    """Read and validate the scene file ``path`` (YAML).

    Raises:
        ValueError: One line naming ``path``, for a missing or unreadable file, invalid
            YAML, or an invalid key or value (with its key path); an empty file too (a
            scene without obstacles is ``obstacles: []``).
    """
    source = os.fspath(path)
    data = read_yaml_file(path, "scene file", "write 'obstacles: []' for a scene without obstacles")
    return Scene.from_mapping(data, source)


def write_scene(path: str | os.PathLike[str], scene: Scene) -> Path:
    """Write ``scene`` to ``path`` as a scene file, atomically (an existing file is replaced).

    Returns:
        The path written.

    Raises:
        ValueError: If the file cannot be written, naming ``path``.
    """
    text = yaml.safe_dump(scene.to_mapping(), default_flow_style=None, sort_keys=False)
    return write_text(Path(path), text, "scene")


def scene_file(name: str) -> Path:
    """The YAML file of the shipped scene ``name`` (one of :data:`SHIPPED_SCENES`).

    Raises:
        ValueError: For a name that is not shipped, listing the shipped names.
    """
    if name not in SHIPPED_SCENES:
        raise ValueError(
            f"scene must be one of {list(SHIPPED_SCENES)} or a YAML file, got {name!r}"
        )
    return _scene_dir() / f"{name}.yaml"


def is_bare_name(text: str) -> bool:
    """Whether ``text`` names a shipped scene (no path separator, no YAML suffix)."""
    seps = [os.sep, "/"] + ([os.altsep] if os.altsep else [])
    return not any(s in text for s in seps) and not text.lower().endswith(_SUFFIXES)


def as_scene(value: Scene | Mapping[str, Any] | str | os.PathLike[str] | None) -> Scene:
    """A :class:`Scene` from any of the forms a caller may hold.

    Args:
        value: A :class:`Scene` (returned as is); a mapping (:meth:`Scene.from_mapping`);
            a bare name without a path separator or ``.yaml``/``.yml`` suffix (a shipped
            scene, e.g. ``"paper"``); another string or path (a file, :func:`load_scene`);
            or None (no obstacles).

    Raises:
        ValueError: For an unknown shipped name (listing the shipped ones), an invalid
            file or mapping, or a value of another type.
    """
    if isinstance(value, Scene):
        return value
    if value is None:
        return Scene()
    if isinstance(value, Mapping):
        return Scene.from_mapping(value)
    if isinstance(value, (str, os.PathLike)):
        text = os.fspath(value)
        if isinstance(text, str) and is_bare_name(text):
            return load_scene(scene_file(text))
        return load_scene(text)
    raise ValueError(
        "scene must be a Scene, a mapping, a shipped scene's name or a YAML file's path, "
        f"got {type(value).__name__} {value!r}"
    )


def check_generator(
    spec: Any,
    counts: tuple[str, ...],
    sizes: tuple[str, ...],
    least: tuple[str, ...],
    regions: tuple[str, ...],
    gaps: tuple[str, ...] = ("start_clearance", "passage"),
) -> None:
    """Check a random-scene generator's fields and store them normalised (a frozen dataclass).

    Args:
        spec: The generator (:class:`RandomScene`,
            :class:`~vine_mujoco.config.scene3d.RandomScene3D`).
        counts: Fields ``[lo, hi]`` of integers, ``0 <= lo <= hi <= 12``.
        sizes: Fields ``[lo, hi]`` with ``0 < lo <= hi`` (m).
        least: Those of ``sizes`` whose ``lo`` is at least :data:`MIN_OBSTACLE_SIZE`.
        regions: Fields ``[lo, hi]`` with ``-10 <= lo <= hi <= 10`` (m).
        gaps: Fields that are finite numbers >= 0 (m).

    Raises:
        ValueError: One line naming the first bad field.
    """
    for name in counts:
        lo, hi = _range(name, getattr(spec, name))
        if lo != int(lo) or hi != int(hi) or not 0 <= lo <= hi <= 12:
            raise ValueError(
                f"{name} must be integers [lo, hi], 0 <= lo <= hi <= 12, got {[lo, hi]}"
            )
        object.__setattr__(spec, name, (int(lo), int(hi)))
    for name in sizes:
        lo, hi = _range(name, getattr(spec, name))
        if not 0.0 < lo <= hi:
            raise ValueError(f"{name} must be [lo, hi] with 0 < lo <= hi, got {[lo, hi]}")
        if name in least and lo < MIN_OBSTACLE_SIZE:
            raise ValueError(
                f"{name} must be [lo, hi] with lo >= {MIN_OBSTACLE_SIZE:g} m, got {[lo, hi]}"
            )
        object.__setattr__(spec, name, (lo, hi))
    for name in regions:
        lo, hi = _range(name, getattr(spec, name))
        if not -10.0 <= lo <= hi <= 10.0:
            raise ValueError(f"{name} must be [lo, hi] with -10 <= lo <= hi <= 10 m")
        object.__setattr__(spec, name, (lo, hi))
    for name in gaps:
        value = getattr(spec, name)
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float))
            or not (math.isfinite(value) and value >= 0.0)
        ):
            raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
        object.__setattr__(spec, name, float(value))


@dataclass(frozen=True)
class RandomScene:
    """A seeded generator of scenes: random circles and walls centred in a region.

    The region bounds the centres (a circle's, a wall's midpoint): circles and walls
    reach out of it by their size.

    The ranges and counts only; :func:`vine_mujoco.core.scenes.sample_scene` draws a scene
    from them (by rejection, reproducibly from a generator's state).
    """

    circles: tuple[int, int] = (1, 4)
    """Circles per scene: a count drawn uniformly in [lo, hi] (0 <= lo <= hi <= 12)."""
    walls: tuple[int, int] = (0, 2)
    """Walls per scene: a count drawn uniformly in [lo, hi] (0 <= lo <= hi <= 12)."""
    radius: tuple[float, float] = (0.2, 0.5)
    """Circle radii (m), uniform in [lo, hi], 1e-4 <= lo <= hi (:data:`MIN_OBSTACLE_SIZE`)."""
    wall_length: tuple[float, float] = (0.5, 2.0)
    """Wall lengths (m, of the centre line), uniform in [lo, hi], 0 < lo <= hi."""
    half_thickness: tuple[float, float] = (0.03, 0.1)
    """Wall half-thicknesses (m), uniform in [lo, hi], 1e-4 <= lo <= hi."""
    x_range: tuple[float, float] = (0.6, 4.0)
    """Centres (a wall's midpoint), x (m), uniform in [lo, hi]."""
    y_range: tuple[float, float] = (-3.5, 3.5)
    """Centres (a wall's midpoint), y (m), uniform in [lo, hi]."""
    start_clearance: float = 0.05
    """Least gap (m, >= 0) between a safe zone and the base or the straight start vine."""
    passage: float = 0.2
    """Least gap (m, >= 0) between the surfaces of two obstacles; above ``2 r_r`` every
    passage is wider than the vine (0: obstacles may overlap, as in ``stress``)."""
    every: int = 1
    """Episodes per scene: an env draws a new scene every ``every`` resets (>= 1)."""

    def __post_init__(self) -> None:
        check_generator(
            self,
            counts=("circles", "walls"),
            sizes=("radius", "wall_length", "half_thickness"),
            least=("radius", "half_thickness"),
            regions=("x_range", "y_range"),
        )
        if isinstance(self.every, bool) or not isinstance(self.every, int) or self.every < 1:
            raise ValueError(f"every must be an integer >= 1, got {self.every!r}")


def _range(name: str, value: Any) -> tuple[float, float]:
    """``value`` as ``(lo, hi)`` finite numbers, or a ``ValueError`` naming ``name``."""
    if isinstance(value, (str, bytes)) or not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ValueError(f"{name} must be [lo, hi], got {value!r}")
    lo, hi = (_number(v, f"{name}[{i}]") for i, v in enumerate(value))
    if lo > hi:
        raise ValueError(f"{name} must be [lo, hi] with lo <= hi, got {list(value)!r}")
    return lo, hi
