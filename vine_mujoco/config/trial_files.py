"""Trial files: the public DiffVine format and an npz format of ours (:class:`Trial` s).

Two file formats:

* **DiffVine** (the public CoMMALab/DiffVineSimPy trials; :func:`read_diffvine`,
  :func:`write_diffvine`): a folder holding ``points.npy`` and ``tf_walls.npy``.
  ``points.npy`` has shape (T, 1 + M, 2): for frame t, ``data[t, 0] = (n, 0)`` with n the
  number of backbone points, ``data[t, 1:1 + n]`` the points base first (image units,
  y pointing the other way from the walls': it is negated on reading), the other rows
  ``(0, 0)``. Frames have no timestamps: the trial's times are the frame indices
  (``time_unit="frame"``). ``tf_walls.npy`` has shape (W, 2, 2), wall k from
  ``data[k, 0]`` to ``data[k, 1]``; wall 0 is a marker whose second point is the base
  and whose direction is the base heading, walls 1..W-1 are the real walls (lines of no
  thickness). The format holds neither a scale (``unit`` reads as None), times nor
  circles.
* **npz** (ours, one ``.npz`` file per trial; :func:`read_trial`, :func:`write_trial`),
  read with ``allow_pickle=False``:

  ==================  ===========  ========================================================
  array               shape        content
  ==================  ===========  ========================================================
  ``points``          (sum n_t, 2) every frame's points, frame after frame, base first
                                   (float64, trial units)
  ``counts``          (T,)         n_t, the points of frame t (int64, each >= 2)
  ``times``           (T,)         the frames' times, strictly increasing (float64, in
                                   ``time_unit``)
  ``walls``           (W, 4)       wall segments ``x1, y1, x2, y2`` (float64, trial units)
  ``circles``         (C, 3)       circles ``x, y, r`` (float64, trial units, r > 0)
  ``unit``            ()           metres per trial unit (float64; NaN: no scale)
  ``base``            (3,)         base ``x, y`` (trial units) and heading (rad)
  ``time_unit``       ()           ``"s"`` or ``"frame"`` (string)
  ``format_version``  ()           1 (int64)
  ==================  ===========  ========================================================

  The trial's name is the file's stem (a DiffVine trial's is its folder's name).

Errors are one-line ``ValueError`` s that start with the file's path and say what is
wrong with it (missing, a wrong shape, a count larger than its row, a NaN, a marker wall
of length 0, a wrong ``format_version``, or a field :class:`Trial` refuses).
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.config.outputs import atomic_path, check_output_dir, check_output_file
from vine_mujoco.config.trial import Trial

FORMAT_VERSION = 1
"""The version of the npz trial format this module reads and writes."""
MARKER_LENGTH = 20.0
"""Length of the marker wall 0 :func:`write_diffvine` writes (trial units)."""
TRIAL_FORMATS = ("diffvine", "npz")
"""The formats :func:`read_trials` reads."""
FILE_Y_SIGN = {"diffvine": -1.0, "npz": 1.0}
"""The sign of y in each format's files against the trial's frame: a DiffVine file's
points are ``(x, -y)`` of the trial's (image rows grow downward), an npz file's are the
trial's own."""

_NPZ_ARRAYS = ("points", "counts", "times", "walls", "circles", "unit", "base", "time_unit")


def to_file_frame(points: NDArray[np.float64], format: str) -> NDArray[np.float64]:
    """``points`` (..., 2) of a trial's frame in the frame of its ``format``'s files.

    For ``"diffvine"`` y is negated back (so that they overlay the file's ``points.npy``);
    for ``"npz"`` they are returned as they are.

    Raises:
        ValueError: For a format not in :data:`TRIAL_FORMATS`.
    """
    if format not in TRIAL_FORMATS:
        raise ValueError(f"format must be one of {TRIAL_FORMATS}, got {format!r}")
    p = np.asarray(points, dtype=np.float64)
    if FILE_Y_SIGN[format] == 1.0:
        return p
    return np.stack([p[..., 0], -p[..., 1]], axis=-1)


# --- reading helpers ------------------------------------------------------------------------


def _magic(path: Path) -> bytes:
    """The first six bytes of ``path`` (numpy's ``.npy`` magic, or a zip's signature)."""
    with open(path, "rb") as f:
        return f.read(6)


def _load_npy(path: Path) -> NDArray[Any]:
    """The array in the ``.npy`` file ``path`` (numbers only), or a one-line ``ValueError``."""
    if not path.is_file():
        raise ValueError(f"{path}: no such file")
    if _magic(path) != b"\x93NUMPY":  # numpy would try it as a pickle, and refuse
        raise ValueError(f"{path}: not a .npy file (numpy.save's format)")
    try:
        arr = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError) as exc:
        raise ValueError(f"{path}: cannot read as a .npy array ({_one_line(exc)})") from None
    if not isinstance(arr, np.ndarray):
        raise ValueError(f"{path}: holds several arrays, expected one .npy array")
    _check_real(path, arr, "the array")
    return arr


def _one_line(exc: BaseException) -> str:
    text = (exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)) or type(
        exc
    ).__name__
    return " ".join(text.split())


def _check_real(source: Path, arr: NDArray[Any], what: str) -> None:
    if arr.dtype.kind not in "iuf":
        raise ValueError(f"{source}: {what} must hold real numbers, got dtype {arr.dtype}")


def _prefixed(source: Path, exc: ValueError) -> ValueError:
    return ValueError(f"{source}: {exc}")


def read_diffvine(folder: str | os.PathLike[str]) -> Trial:
    """Read the DiffVine trial in ``folder`` (``points.npy`` and ``tf_walls.npy``).

    The points' y is negated (to the walls' frame), the times are the frame indices
    (``time_unit="frame"``), ``unit`` is None, the walls are ``tf_walls[1:]`` and the
    base is the marker wall 0's second point, heading along it.

    Raises:
        ValueError: One line naming the file: a missing or unreadable file, a wrong shape
            (points not (T, 1 + M, 2) with M >= 2, walls not (W, 2, 2) with W >= 1), a
            frame's header row not ``(n, 0)`` with n a whole number, a count n larger
            than the row's M points, a NaN or infinity, a marker wall of length 0, or a
            trial :class:`Trial` refuses (fewer than 2 frames, a frame of fewer than 2
            points, a wall of length 0).
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise ValueError(f"{folder}: no such folder (a DiffVine trial is a folder)")
    points_path, walls_path = folder / "points.npy", folder / "tf_walls.npy"
    data = _load_npy(points_path)
    if data.ndim != 3 or data.shape[2] != 2 or data.shape[1] < 3:
        raise ValueError(
            f"{points_path}: must have shape (T, 1 + M, 2) with M >= 2, got {data.shape}"
        )
    data = data.astype(np.float64)
    rows = data.shape[1] - 1
    frames = []
    for t in range(data.shape[0]):
        n, zero = data[t, 0]
        if not (math.isfinite(n) and n == round(n) and n >= 0 and zero == 0.0):
            raise ValueError(
                f"{points_path}: frame {t}: header row must be (n, 0) with n a whole "
                f"number >= 0, got ({n}, {zero})"
            )
        n = int(n)
        if n > rows:
            raise ValueError(
                f"{points_path}: frame {t}: count {n} is larger than the row's {rows} points"
            )
        pts = data[t, 1 : 1 + n]
        if not np.all(np.isfinite(pts)):
            bad = int(np.flatnonzero(~np.all(np.isfinite(pts), axis=1))[0])
            raise ValueError(f"{points_path}: frame {t}: point {bad} is not finite")
        frames.append(np.column_stack([pts[:, 0], -pts[:, 1]]))
    walls = _load_npy(walls_path)
    if walls.ndim != 3 or walls.shape[1:] != (2, 2) or walls.shape[0] < 1:
        raise ValueError(
            f"{walls_path}: must have shape (W, 2, 2) with W >= 1 (wall 0 the base marker), "
            f"got {walls.shape}"
        )
    walls = walls.astype(np.float64)
    if not np.all(np.isfinite(walls)):
        k = int(np.flatnonzero(~np.all(np.isfinite(walls), axis=(1, 2)))[0])
        raise ValueError(f"{walls_path}: wall {k} is not finite: {walls[k].tolist()}")
    (mx1, my1), (mx2, my2) = walls[0]
    if mx1 == mx2 and my1 == my2:
        raise ValueError(
            f"{walls_path}: the marker wall 0 has length 0 (its direction is the base "
            f"heading), got ({mx1}, {my1}) twice"
        )
    for k in range(1, len(walls)):
        if np.array_equal(walls[k, 0], walls[k, 1]):
            raise ValueError(
                f"{walls_path}: wall {k} has length 0, got {walls[k, 0].tolist()} twice"
            )
    try:
        return Trial(
            name=folder.resolve().name,
            frames=tuple(frames),
            times=np.arange(len(frames), dtype=np.float64),
            walls=tuple(tuple(w.ravel()) for w in walls[1:]),
            unit=None,
            base=(mx2, my2, math.atan2(my2 - my1, mx2 - mx1)),
            time_unit="frame",
        )
    except ValueError as exc:  # what is left to refuse is in the frames
        raise _prefixed(points_path, exc) from None


def write_diffvine(folder: str | os.PathLike[str], trial: Trial) -> Path:
    """Write ``trial`` in the DiffVine format in ``folder`` (created if needed), atomically.

    ``points.npy`` gets the points with y negated back, the counts and zero padding;
    ``tf_walls.npy`` (float64) gets a marker wall 0 of :data:`MARKER_LENGTH` units ending
    at the base along the base heading, then the walls. The format keeps neither the
    times (read back as the frame indices), the ``unit`` (read back as None) nor the
    trial's name (read back as the folder's).

    Returns:
        The folder written.

    Raises:
        ValueError: If the trial has circles (the format has none) or the folder or a
            file cannot be written.
    """
    if trial.circles:
        raise ValueError(
            f"{folder}: the DiffVine format holds no circles, the trial has {len(trial.circles)}"
        )
    folder = check_output_dir(folder, "trial folder")
    rows = max(len(f) for f in trial.frames)
    data = np.zeros((trial.n_frames, 1 + rows, 2))
    for t, frame in enumerate(trial.frames):
        data[t, 0, 0] = len(frame)
        data[t, 1 : 1 + len(frame), 0] = frame[:, 0]
        data[t, 1 : 1 + len(frame), 1] = -frame[:, 1]
    bx, by, heading = trial.base
    marker = [
        [bx - MARKER_LENGTH * math.cos(heading), by - MARKER_LENGTH * math.sin(heading)],
        [bx, by],
    ]
    walls = np.array([marker] + [[w[:2], w[2:]] for w in trial.walls], dtype=np.float64)
    for name, arr in (("points.npy", data), ("tf_walls.npy", walls)):
        with atomic_path(folder / name, "trial folder") as tmp:
            with open(tmp, "wb") as f:
                np.save(f, arr, allow_pickle=False)
                f.flush()
                os.fsync(f.fileno())
    return folder


def write_trial(path: str | os.PathLike[str], trial: Trial) -> Path:
    """Write ``trial`` to ``path`` (``.npz``, the format of the module docstring), atomically.

    The trial's name is not stored: it reads back as the file's stem.

    Returns:
        The path written.

    Raises:
        ValueError: If ``path`` does not end in ``.npz`` or cannot be written.
    """
    path = check_output_file(path, "trial", (".npz",))
    arrays = {
        "points": np.concatenate(trial.frames),
        "counts": np.array([len(f) for f in trial.frames], dtype=np.int64),
        "times": np.asarray(trial.times, dtype=np.float64),
        "walls": np.array(trial.walls, dtype=np.float64).reshape(-1, 4),
        "circles": np.array(trial.circles, dtype=np.float64).reshape(-1, 3),
        "unit": np.array(np.nan if trial.unit is None else trial.unit, dtype=np.float64),
        "base": np.array(trial.base, dtype=np.float64),
        "time_unit": np.array(trial.time_unit),
        "format_version": np.array(FORMAT_VERSION, dtype=np.int64),
    }
    with atomic_path(path, "trial") as tmp:
        with open(tmp, "wb") as f:
            np.savez(f, **arrays)
            f.flush()
            os.fsync(f.fileno())
    return path


def _npz_array(path: Path, z: Any, key: str, shape: tuple[int | None, ...]) -> NDArray[Any]:
    """``z[key]`` checked for real numbers and ``shape`` (None: any size on that axis)."""
    if key not in z.files:
        raise ValueError(f"{path}: missing array {key!r}")
    arr = z[key]
    _check_real(path, arr, repr(key))
    if arr.ndim != len(shape) or any(
        s is not None and s != a for s, a in zip(shape, arr.shape, strict=True)
    ):
        want = "(" + ", ".join("N" if s is None else str(s) for s in shape)
        want += ",)" if len(shape) == 1 else ")"
        raise ValueError(f"{path}: {key!r} must have shape {want}, got {arr.shape}")
    return arr


def read_trial(path: str | os.PathLike[str]) -> Trial:
    """Read the npz trial file ``path`` (the format of the module docstring).

    Raises:
        ValueError: One line naming ``path``: a missing or unreadable file, not an npz
            archive, a missing array or one of a wrong shape or type, a
            ``format_version`` other than :data:`FORMAT_VERSION`, counts that do not add
            up to the points, a NaN, or a trial :class:`Trial` refuses.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such file")
    magic = _magic(path)
    if magic[:4] != b"PK\x03\x04" and magic != b"\x93NUMPY":
        raise ValueError(f"{path}: not an .npz file (a zip of .npy arrays, numpy.savez's format)")
    try:
        z = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError) as exc:
        raise ValueError(f"{path}: cannot read as an .npz trial ({_one_line(exc)})") from None
    if not isinstance(z, np.lib.npyio.NpzFile):
        raise ValueError(f"{path}: a single .npy array, not an .npz trial")
    try:
        with z:
            return _trial_from_npz(path, z)
    except (OSError, EOFError) as exc:  # a damaged member of the archive
        raise ValueError(f"{path}: cannot read as an .npz trial ({_one_line(exc)})") from None
    except ValueError as exc:
        text = " ".join(str(exc).split())
        raise ValueError(text if text.startswith(f"{path}: ") else f"{path}: {text}") from None


def _trial_from_npz(path: Path, z: Any) -> Trial:
    if "format_version" not in z.files:
        raise ValueError(f"{path}: missing array 'format_version' (not a trial file?)")
    version = z["format_version"]
    if version.shape != () or version.dtype.kind not in "iu" or int(version) != FORMAT_VERSION:
        raise ValueError(
            f"{path}: format_version must be {FORMAT_VERSION}, got {version.tolist()!r}"
        )
    if "time_unit" not in z.files:
        raise ValueError(f"{path}: missing array 'time_unit'")
    time_unit = z["time_unit"]
    if time_unit.shape != () or time_unit.dtype.kind != "U":
        raise ValueError(f"{path}: 'time_unit' must be a string, got {time_unit.tolist()!r}")
    points = _npz_array(path, z, "points", (None, 2)).astype(np.float64)
    counts = _npz_array(path, z, "counts", (None,))
    if counts.dtype.kind not in "iu":
        raise ValueError(f"{path}: 'counts' must be integers, got dtype {counts.dtype}")
    if np.any(counts < 0) or int(counts.sum()) != len(points):
        raise ValueError(
            f"{path}: 'counts' must be >= 0 and add up to the {len(points)} points, "
            f"got a sum of {int(counts.sum())}"
        )
    times = _npz_array(path, z, "times", (len(counts),))
    walls = _npz_array(path, z, "walls", (None, 4))
    circles = _npz_array(path, z, "circles", (None, 3))
    unit = float(_npz_array(path, z, "unit", ()))
    base = _npz_array(path, z, "base", (3,))
    unknown = sorted(set(z.files) - {*_NPZ_ARRAYS, "format_version"})
    if unknown:
        raise ValueError(f"{path}: unknown arrays {unknown} (format_version {FORMAT_VERSION})")
    ends = np.cumsum(counts)
    return Trial(
        name=path.stem,
        frames=tuple(points[e - c : e] for c, e in zip(counts, ends, strict=True)),
        times=times,
        walls=tuple(tuple(w) for w in walls),
        circles=tuple(tuple(c) for c in circles),
        unit=None if math.isnan(unit) else unit,
        base=tuple(base),
        time_unit=str(time_unit[()]),
    )


def _natural_key(name: str) -> list[Any]:
    """Sort key comparing runs of digits as numbers (``vid2`` before ``vid10``)."""
    return [(0, int(p), p) if p.isdigit() else (1, 0, p) for p in re.split(r"(\d+)", name) if p]


def read_trials(folder: str | os.PathLike[str], format: str = "diffvine") -> list[Trial]:
    """Read every trial in ``folder``, sorted by name with numbers compared as numbers.

    Args:
        folder: The folder holding the trials.
        format: ``"diffvine"``: every subfolder holding a ``points.npy``
            (:func:`read_diffvine`), or ``folder`` itself if it holds one (one trial);
            ``"npz"``: every ``*.npz`` file (:func:`read_trial`).

    Raises:
        ValueError: For an unknown format, a missing folder, a folder with no trial of the
            format, or a trial its reader refuses (naming the file).
    """
    if format not in TRIAL_FORMATS:
        raise ValueError(f"format must be one of {TRIAL_FORMATS}, got {format!r}")
    folder = Path(folder)
    if not folder.is_dir():
        raise ValueError(f"{folder}: no such folder")
    if format == "diffvine" and (folder / "points.npy").is_file():
        return [read_diffvine(folder)]
    if format == "diffvine":
        found: Sequence[Path] = [p for p in folder.iterdir() if (p / "points.npy").is_file()]
        reader = read_diffvine
    else:
        found = [p for p in folder.glob("*.npz") if p.is_file()]
        reader = read_trial
    if not found:
        what = "subfolder holding points.npy" if format == "diffvine" else "*.npz file"
        raise ValueError(f"{folder}: no {format} trial (no {what})")
    return [reader(p) for p in sorted(found, key=lambda p: _natural_key(p.name))]
