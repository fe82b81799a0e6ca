"""Numba's cached kernels are dropped when any kernel source (or config module) changes."""

from pathlib import Path

from vine_mujoco.core.kernel_cache import MARKER, kernel_sources_hash, refresh_stale_caches


def _package(root: Path) -> Path:
    pkg = root / "pkg"
    (pkg / "core" / "__pycache__").mkdir(parents=True)
    (pkg / "config").mkdir()
    (pkg / "core" / "kernel.py").write_text("from numba import njit\n\nX = 1\n")
    (pkg / "core" / "plain.py").write_text("Y = 2\n")
    (pkg / "config" / "limits.py").write_text("Z = 3\n")
    return pkg


def _cache(pkg: Path) -> list[Path]:
    files = [pkg / "core" / "__pycache__" / f"kernel.f-10.py311.{s}" for s in ("nbi", "1.nbc")]
    for f in files:
        f.write_bytes(b"cached")
    return files


def test_caches_survive_until_a_kernel_source_changes(tmp_path: Path) -> None:
    pkg = _package(tmp_path)
    first = _cache(pkg)
    assert refresh_stale_caches(pkg)  # never recorded: dropped, then recorded
    assert not any(f.exists() for f in first)
    assert (pkg / "__pycache__" / MARKER).read_text().strip() == kernel_sources_hash(pkg)
    kept = _cache(pkg)
    assert not refresh_stale_caches(pkg)
    (pkg / "core" / "plain.py").write_text("Y = 20\n")  # no numba, not config: no effect
    assert not refresh_stale_caches(pkg) and all(f.exists() for f in kept)
    (pkg / "core" / "kernel.py").write_text("from numba import njit\n\nX = 10\n")
    assert refresh_stale_caches(pkg) and not any(f.exists() for f in kept)
    again = _cache(pkg)
    (pkg / "config" / "limits.py").write_text("Z = 30\n")  # a constant a kernel may freeze
    assert refresh_stale_caches(pkg) and not any(f.exists() for f in again)


def test_caches_under_numba_cache_dir_are_dropped_too(tmp_path: Path) -> None:
    pkg = _package(tmp_path)
    user = tmp_path / "numba-cache" / "work" / "pkg" / "core"
    user.mkdir(parents=True)
    mine, other = user / "kernel.f-10.py311.nbi", tmp_path / "numba-cache" / "x.nbi"
    mine.write_bytes(b"cached")
    other.write_bytes(b"another package's")
    assert refresh_stale_caches(pkg, str(tmp_path / "numba-cache"))
    assert not mine.exists() and other.exists()


def test_a_package_folder_that_cannot_be_written_is_left_as_it_is(tmp_path: Path) -> None:
    assert not refresh_stale_caches(tmp_path / "missing")  # its marker cannot be written
