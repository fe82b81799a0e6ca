"""The cache key of a planner search, shared by the planar and 3D planners."""

from __future__ import annotations

import hashlib
import json
from importlib.metadata import PackageNotFoundError, version

import mujoco


def package_version() -> str:
    """The installed vine_mujoco's version (``"unknown"`` from a source tree)."""
    try:
        return version("vine_mujoco")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "unknown"


def search_key(config_text: str, max_steps: int, cache_version: int) -> str:
    """A 16-hex-digit hash of a search's task text, depth, cache version and versions.

    ``config_text`` is the task's dynamics as text; the package's and MuJoCo's versions
    are part of the key, so a cached search of another version is never read.
    """
    payload = json.dumps(
        {
            "config": config_text,
            "max_steps": max_steps,
            "version": cache_version,
            "vine_mujoco": package_version(),
            "mujoco": mujoco.__version__,
        },
        sort_keys=True,
    )
    return hashlib.sha256(payload.encode()).hexdigest()[:16]
