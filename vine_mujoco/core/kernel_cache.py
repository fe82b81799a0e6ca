"""Numba's on-disk caches of the package's kernels, dropped when any kernel source changes.

Numba keys a cached kernel on its own source file only: a kernel whose callee in another
module changed would load its stale machine code (the old callee inlined) and compute
the old physics, and a kernel freezes the module constants it reads when it compiles.
:func:`refresh_stale_caches` runs when :mod:`vine_mujoco.core` is first imported, before
any kernel is called. It hashes every module of the package that imports numba and
every module of :mod:`vine_mujoco.config` (where constants live); when the hash differs
from the one recorded beside the caches, it removes every cached kernel of the package
(``*.nbi``, ``*.nbc`` in its ``__pycache__`` folders, or under ``NUMBA_CACHE_DIR``), so
that each compiles afresh once. Caches numba keeps in a user-wide folder (a read-only
install) are not looked at; such an install's sources do not change in place.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

MARKER = "numba-sources.sha1"
"""The file, in the package's top ``__pycache__``, that records the sources' hash."""
_SUFFIXES = (".nbi", ".nbc")


def kernel_sources_hash(root: Path) -> str:
    """The sha1 of the kernel sources under ``root``: names and bytes.

    Every ``.py`` file that imports numba, and every one in ``root / "config"``.
    """
    h = hashlib.sha1()
    for path in sorted(root.rglob("*.py")):
        data = path.read_bytes()
        uses = b"from numba" in data or b"import numba" in data
        if uses or path.parent == root / "config":
            h.update(path.relative_to(root).as_posix().encode())
            h.update(data)
    return h.hexdigest()


def _cache_files(root: Path, cache_dir: str | None) -> list[Path]:
    files = [p for p in root.rglob("*") if p.suffix in _SUFFIXES and p.parent.name == "__pycache__"]
    if cache_dir:
        base = Path(cache_dir)
        if base.is_dir():
            files += [p for p in base.rglob("*") if p.suffix in _SUFFIXES and root.name in p.parts]
    return files


def refresh_stale_caches(root: Path, cache_dir: str | None = None) -> bool:
    """Remove the cached kernels under ``root`` if its numba sources changed since the last call.

    Args:
        root: The package folder.
        cache_dir: Numba's ``NUMBA_CACHE_DIR``, if set (its subfolders named like
            ``root`` are searched too).

    Returns:
        Whether the sources had changed (or were never recorded), so caches were removed.
        Nothing is raised: a folder that cannot be read or written leaves the caches as
        they are.
    """
    try:
        digest = kernel_sources_hash(root)
        marker = root / "__pycache__" / MARKER
        if marker.is_file() and marker.read_text().strip() == digest:
            return False
        for path in _cache_files(root, cache_dir):
            path.unlink(missing_ok=True)
        marker.parent.mkdir(exist_ok=True)
        tmp = marker.with_name(f"{MARKER}.{os.getpid()}.tmp")
        tmp.write_text(digest + "\n")
        tmp.replace(marker)
        return True
    except OSError:
        return False
