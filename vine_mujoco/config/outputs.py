"""Output paths: checked before the work, written atomically.

Every command checks where it will write before it starts (:func:`check_output_file`,
:func:`check_output_dir`): a path under a regular file, an existing directory where a
file goes, or a folder that cannot be written is a ``ValueError`` at once, not a
traceback after the work. Files are written to a temporary file in the same folder and
renamed over the target (:func:`atomic_path`), so a crash, a full disk or an interrupt
never leaves a truncated file where a complete one was; an ``OSError`` then is a
``ValueError`` naming the path.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_UMASK = _umask()
"""The process's umask when the package was imported (new files get 0o666 & ~umask)."""


def _first_existing(path: Path) -> Path:
    p = path
    while not p.exists():
        if p.parent == p:
            break
        p = p.parent
    return p


def check_output_dir(path: str | Path, name: str = "out") -> Path:
    """Check that ``path`` is, or can be created as, a writable directory.

    Raises:
        ValueError: If ``path`` is empty, ``path`` or an ancestor is a regular file, or
            nothing can be created in the nearest existing ancestor (tried: a
            temporary folder is made and removed there, which also catches file
            systems that refuse what the permission bits allow, such as ``/proc``).
    """
    if not str(path).strip():
        raise ValueError(f"{name} must name a folder, got {str(path)!r}")
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ValueError(f"{name}: {str(path)!r} is a file, not a folder")
    base = _first_existing(path)
    if not base.is_dir():
        raise ValueError(f"{name}: cannot create {str(path)!r}: {str(base)!r} is a file")
    if not os.access(base, os.W_OK | os.X_OK):
        raise ValueError(f"{name}: {str(base)!r} is not writable")
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".vine-check-", dir=base))
    except OSError as exc:
        raise ValueError(f"{name}: cannot create {str(path)!r} ({exc.strerror or exc})") from None
    return path


def check_output_file(
    path: str | Path, name: str = "output", suffixes: Sequence[str] | None = None
) -> Path:
    """Check that a file can be written at ``path`` (its folder may not exist yet).

    Args:
        path: The file to write.
        name: The parameter's name in error messages (``--json``).
        suffixes: Allowed file suffixes, or None for any.

    Raises:
        ValueError: For a wrong suffix, a directory at ``path``, or a folder that
            cannot be created or written.
    """
    if not str(path).strip():
        raise ValueError(f"{name} must name a file, got {str(path)!r}")
    path = Path(path)
    if suffixes is not None and path.suffix.lower() not in suffixes:
        raise ValueError(f"{name} must end in one of {tuple(suffixes)}, got {str(path)!r}")
    if path.is_dir():
        raise ValueError(f"{name}: {str(path)!r} is a directory")
    check_output_dir(path.parent, name)
    if path.exists() and not os.access(path, os.W_OK):
        raise ValueError(f"{name}: {str(path)!r} is not writable")
    return path


@contextlib.contextmanager
def atomic_path(path: str | Path, name: str = "output") -> Iterator[Path]:
    """A temporary path beside ``path`` (same suffix) that replaces it on success.

    Write the file at the yielded path; when the block ends without an exception the
    file is renamed over ``path`` (atomic on POSIX) with the target's permissions (a new
    file: 0666 less the umask), else it is removed.

    Raises:
        ValueError: If the folder cannot be created or the file cannot be written or
            renamed (a full disk, permissions), naming ``path``.
    """
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(
            prefix=f".{path.stem}.", suffix=f".tmp{path.suffix}", dir=path.parent
        )
        os.close(fd)
    except OSError as exc:
        raise ValueError(f"{name}: cannot write {str(path)!r} ({exc.strerror or exc})") from None
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        # mkstemp makes the file private (0600); give it the target's mode, or a new
        # file's (0666 less the umask), as a plain open() would
        mode = path.stat().st_mode & 0o777 if path.exists() else 0o666 & ~_UMASK
        os.chmod(tmp_path, mode)
        os.replace(tmp_path, path)
    except OSError as exc:
        tmp_path.unlink(missing_ok=True)
        raise ValueError(f"{name}: cannot write {str(path)!r} ({exc.strerror or exc})") from None
    except BaseException:
        tmp_path.unlink(missing_ok=True)
        raise


def write_text(path: str | Path, text: str, name: str = "output") -> Path:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_path`)."""
    path = Path(path)
    with atomic_path(path, name) as tmp:
        with open(tmp, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
    return path


def write_json(path: str | Path, doc: Any, name: str = "output") -> Path:
    """Write ``doc`` as indented JSON to ``path`` atomically."""
    return write_text(path, json.dumps(doc, indent=2) + "\n", name)


CACHE_ENV = "VINE_MUJOCO_CACHE"
"""The environment variable that names the cache folder (:func:`user_cache_dir`)."""


def user_cache_dir() -> Path:
    """The folder where vine_mujoco keeps what it can recompute (planner searches).

    ``$VINE_MUJOCO_CACHE`` if set, else ``$XDG_CACHE_HOME/vine_mujoco``, else
    ``~/.cache/vine_mujoco``. Not created here: the writer creates it.
    """
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV]).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base).expanduser() / "vine_mujoco"
