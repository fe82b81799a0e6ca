"""3D scenes: spheres, cylinders and boxes, read from and written to YAML.

A 3D scene file says ``dimension: 3`` (required: it tells a 3D file from a planar one,
which :func:`~vine_mujoco.config.scene.load_scene` reads) and lists its obstacles as
one-key mappings (SI units, metres, radians), with an optional base pose::

    dimension: 3
    obstacles:
      - sphere: [1.0, 1.5, 0.5, 0.4]                 # centre x, y, z and radius
      - cylinder: [2.0, -1.0, -1.0, 2.0, -1.0, 1.0, 0.3]  # axis ends, radius (round ends)
      - box: [3.0, 0.0, 0.0, 0.5, 0.2, 1.0]          # centre, half-sizes
      - box: [3.0, 2.0, 0.0, 0.5, 0.2, 1.0, 0.3]     # ... and a yaw about +z
    base: [0.0, 0.0, 0.0, 1.0, 0.0, 0.0]             # position, heading; the default

:func:`load_scene3d` is the loader (a separate one: a planar scene and a 3D one hold
different types). Errors are one ``ValueError`` starting with the source and naming the
key path, as the planar reader's; a planar ``circle`` or ``wall`` is refused with its 3D
form (a vertical cylinder, a box). The world bound and the base check need the robot's
radius and are :func:`~vine_mujoco.config.obstacles3d.check_obstacles3d`'s (run by
:func:`load_scene3d` given ``robot_radius``, the errors then starting with the file too).
A bare name of :data:`SHIPPED_SCENES3D` (``vine3d``) is the package's own file.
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

from vine_mujoco.config.obstacles3d import (
    BasePose3D,
    Box,
    Cylinder,
    SceneObstacle3D,
    Sphere,
    as_obstacles3d,
    check_obstacles3d,
    obstacle3d_values,
)
from vine_mujoco.config.outputs import write_text
from vine_mujoco.config.scene import check_generator, is_bare_name
from vine_mujoco.config.yamlload import read_yaml_file

FIELDS3D = {
    "sphere": ("x", "y", "z", "r"),
    "cylinder": ("x1", "y1", "z1", "x2", "y2", "z2", "r"),
    "box": ("cx", "cy", "cz", "hx", "hy", "hz", "yaw"),
}
"""The entry kinds of a 3D scene file and the names of their numbers (a box's yaw is
optional)."""
_MAKERS = {"sphere": Sphere, "cylinder": Cylinder, "box": Box}
_PLANAR = {
    "circle": "a planar entry; in a 3D scene write a vertical cylinder, "
    "cylinder: [x, y, z1, x, y, z2, r]",
    "wall": "a planar entry; in a 3D scene write a box, box: [cx, cy, cz, hx, hy, hz, yaw]",
}
_KEYS = ("dimension", "obstacles", "base")


def _number(value: Any, path: str) -> float:
    """``value`` as a finite float (a bool or a string is not a number), or a ``ValueError``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{path} must be a finite number, got {value!r}")
    return float(value)


def _entry(entry: Any, path: str) -> SceneObstacle3D:
    """One ``{sphere: [...]}``, ``{cylinder: [...]}`` or ``{box: [...]}`` entry."""
    if isinstance(entry, Mapping) and len(entry) == 1 and next(iter(entry)) in _PLANAR:
        kind = next(iter(entry))
        raise ValueError(f"{path}: {kind} is {_PLANAR[kind]}")
    if not isinstance(entry, Mapping) or len(entry) != 1 or next(iter(entry)) not in FIELDS3D:
        raise ValueError(
            f"{path} must be a mapping with one key, 'sphere', 'cylinder' or 'box', got {entry!r}"
        )
    kind, values = next(iter(entry.items()))
    names = FIELDS3D[kind]
    counts = (6, 7) if kind == "box" else (len(names),)
    if not isinstance(values, (list, tuple)) or len(values) not in counts:
        shown = "cx, cy, cz, hx, hy, hz[, yaw]" if kind == "box" else ", ".join(names)
        raise ValueError(f"{path}: {kind} must be [{shown}], got {values!r}")
    nums = [_number(v, f"{path}.{kind}[{i}]") for i, v in enumerate(values)]
    sizes = [len(names) - 1] if kind != "box" else [3, 4, 5]
    for i in sizes:
        if nums[i] <= 0.0:
            raise ValueError(f"{path}.{kind}[{i}]: {names[i]} must be > 0, got {values[i]!r}")
    try:
        return _MAKERS[kind](*nums)
    except ValueError as exc:
        raise ValueError(f"{path}.{kind}: {exc}") from None


@dataclass(frozen=True)
class Scene3D:
    """The obstacles of a 3D run, in order (an entry's index is its identity), and the base."""

    obstacles: tuple[SceneObstacle3D, ...] = ()
    """Spheres, cylinders and boxes (:func:`~vine_mujoco.config.obstacles3d.as_obstacles3d`)."""
    base: BasePose3D = BasePose3D()
    """Where the vine's base stands and heads (default the origin, heading +x)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "obstacles", as_obstacles3d(self.obstacles))
        if not isinstance(self.base, BasePose3D):
            raise ValueError(f"base must be a BasePose3D, got {self.base!r}")

    @classmethod
    def from_mapping(cls, data: Any, source: str = "scene") -> Scene3D:
        """Parse a 3D scene mapping (as read from YAML, see the module docstring).

        Raises:
            ValueError: ``"{source}: {key path} ..."`` for a non-mapping, a missing or
                wrong ``dimension``, an unknown key, a missing or non-list ``obstacles``, a
                malformed entry (a planar one told its 3D form) or a malformed ``base``.
        """
        if not isinstance(data, Mapping):
            raise ValueError(
                f"{source}: must be a mapping with the keys 'dimension: 3' and 'obstacles', "
                f"got {data!r}"
            )
        unknown = [k for k in data if k not in _KEYS]
        if unknown:
            raise ValueError(f"{source}: {unknown[0]}: unknown key; known keys: {list(_KEYS)}")
        if "dimension" not in data:
            raise ValueError(
                f"{source}: no 'dimension: 3' (a 3D scene file says so; a planar one is read "
                "by load_scene)"
            )
        dim = data["dimension"]
        if isinstance(dim, bool) or dim != 3:
            raise ValueError(f"{source}: dimension must be 3 in a 3D scene file, got {dim!r}")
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
            pose = BasePose3D()
            if base is not None:
                if not isinstance(base, (list, tuple)) or len(base) != 6:
                    raise ValueError(
                        f"base must be [x, y, z, dx, dy, dz] (position, heading), got {base!r}"
                    )
                nums = [_number(v, f"base[{i}]") for i, v in enumerate(base)]
                pose = BasePose3D(*nums[:3], heading=tuple(nums[3:]))
            return cls(obstacles, pose)
        except ValueError as exc:
            raise ValueError(f"{source}: {exc}") from None

    def to_mapping(self) -> dict[str, Any]:
        """The scene file's form: ``Scene3D.from_mapping(s.to_mapping()) == s``."""
        out = []
        for o in self.obstacles:
            kind, values = obstacle3d_values(o)
            out.append({kind: [float(v) for v in values]})
        data: dict[str, Any] = {"dimension": 3, "obstacles": out}
        if not self.base.identity:
            b = self.base
            data["base"] = [b.x, b.y, b.z, *b.heading]
        return data


@dataclass(frozen=True)
class RandomScene3D:
    """A seeded generator of 3D scenes: spheres, vertical posts and turned boxes.

    The ranges and counts only; :func:`vine_mujoco.core.scenes3d.sample_scene3d` draws a
    scene from them (by rejection, reproducibly from a generator's state). The region
    bounds the centres (a post's axis middle); obstacles reach out of it by their size.
    Metres and radians; a bad field raises a one-line ``ValueError`` naming it.
    """

    spheres: tuple[int, int] = (1, 3)
    """Spheres per scene: a count drawn uniformly in [lo, hi] (0 <= lo <= hi <= 12)."""
    posts: tuple[int, int] = (0, 2)
    """Vertical cylinders (round-ended, :class:`Cylinder`) per scene, as ``spheres``."""
    boxes: tuple[int, int] = (0, 2)
    """Boxes per scene, turned by a yaw uniform in [0, pi), as ``spheres``."""
    radius: tuple[float, float] = (0.2, 0.5)
    """Sphere and post radii (m), uniform in [lo, hi], lo >= 1e-4 (``MIN_OBSTACLE_SIZE``)."""
    post_height: tuple[float, float] = (1.0, 3.0)
    """Post axis lengths (m), uniform in [lo, hi], 0 < lo <= hi."""
    half_size: tuple[float, float] = (0.1, 0.5)
    """Box half-sizes (m), each of the three uniform in [lo, hi], lo >= 1e-4."""
    x_range: tuple[float, float] = (0.6, 4.0)
    """Centres, x (m), uniform in [lo, hi], within [-10, 10]."""
    y_range: tuple[float, float] = (-3.0, 3.0)
    """Centres, y (m), as ``x_range``."""
    z_range: tuple[float, float] = (-2.0, 2.0)
    """Centres, z (m), as ``x_range``."""
    start_clearance: float = 0.05
    """Least gap (m, >= 0) between a safe zone and the base or the straight start vine."""
    passage: float = 0.2
    """Least gap (m, >= 0) between the surfaces of two obstacles (a box counts as its
    circumscribed sphere here, so boxes keep at least this; 0: obstacles may overlap)."""

    def __post_init__(self) -> None:
        check_generator(
            self,
            counts=("spheres", "posts", "boxes"),
            sizes=("radius", "post_height", "half_size"),
            least=("radius", "half_size"),
            regions=("x_range", "y_range", "z_range"),
        )


def _scene3d_dir() -> Path:
    return Path(str(resources.files("vine_mujoco").joinpath("scenes3d")))


SHIPPED_SCENES3D: tuple[str, ...] = tuple(sorted(p.stem for p in _scene3d_dir().glob("*.yaml")))
"""Names of the 3D scenes shipped with the package (``vine_mujoco/scenes3d/NAME.yaml``):
``vine3d``, the docs' example (a post, two balls and a turned box)."""


def shipped_scene3d(name: str) -> Path | None:
    """The file of the shipped 3D scene ``name`` (a bare name, no suffix), or None."""
    if isinstance(name, str) and is_bare_name(name) and name in SHIPPED_SCENES3D:
        return _scene3d_dir() / f"{name}.yaml"
    return None


def load_scene3d(path: str | os.PathLike[str], robot_radius: float | None = None) -> Scene3D:
    """Read and validate the 3D scene file ``path`` (YAML), or a shipped 3D scene by name.

    ``path`` may be one of :data:`SHIPPED_SCENES3D` (e.g. ``"vine3d"``): the package's own
    file, found wherever it is installed. With ``robot_radius`` (m), the obstacles are also
    checked against the world bound and the base
    (:func:`~vine_mujoco.config.obstacles3d.check_obstacles3d`), in the file's name.

    Raises:
        ValueError: One line naming ``path``, for a missing or unreadable file, invalid
            YAML, an empty file, an invalid key or value (with its key path), or (with
            ``robot_radius``) an obstacle beyond the world bound or over the base.
    """
    path = shipped_scene3d(os.fspath(path)) or path
    source = os.fspath(path)
    empty = "write 'dimension: 3' and 'obstacles: []' for a 3D scene without obstacles"
    data = read_yaml_file(path, "scene file", empty)
    scene = Scene3D.from_mapping(data, source)
    if robot_radius is not None:
        try:
            check_obstacles3d(scene.obstacles, robot_radius, scene.base)
        except ValueError as exc:
            raise ValueError(f"{source}: {exc}") from None
    return scene


def scene_dimension(value: str | os.PathLike[str]) -> int | None:
    """3 for a 3D scene file (it says ``dimension: 3``), 2 for a planar one, None if unknown.

    ``value`` is a scene's file or a shipped (planar) scene's bare name, as
    :func:`~vine_mujoco.config.scene.as_scene` takes it. A file that cannot be read, or
    whose YAML is not a mapping, gives None: its loader reports it.
    """
    text = os.fspath(value)
    if shipped_scene3d(text) is not None:
        return 3
    if isinstance(text, str) and is_bare_name(text):
        return 2
    try:
        data = read_yaml_file(text, "scene file", "")
    except ValueError:
        return None
    if not isinstance(data, Mapping):
        return None
    return 3 if "dimension" in data else 2


def write_scene3d(path: str | os.PathLike[str], scene: Scene3D) -> Path:
    """Write ``scene`` to ``path`` as a 3D scene file, atomically (an existing file is replaced).

    Raises:
        ValueError: If the file cannot be written, naming ``path``.
    """
    text = yaml.safe_dump(scene.to_mapping(), default_flow_style=None, sort_keys=False)
    return write_text(Path(path), text, "scene")


__all__ = [
    "SHIPPED_SCENES3D",
    "shipped_scene3d",
    "FIELDS3D",
    "Box",
    "Cylinder",
    "RandomScene3D",
    "Scene3D",
    "Sphere",
    "load_scene3d",
    "scene_dimension",
    "write_scene3d",
]
