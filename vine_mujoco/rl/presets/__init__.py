"""Training presets: the YAML files beside this module, parsed into :class:`TrainingConfig`.

``paper-*`` are the paper's settings (Section 3.3: replay 20,000 FIFO, batch 64,
learning after 20 episodes, epsilon from 1.0 down by 0.05 per episode to 0, gamma 0.5,
Adam, learning rate 0.1, or 0.01 / 0.001 with the obstacle); the others are ours. The
schema is :mod:`vine_mujoco.config.training`.
"""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path
from typing import Any

import yaml

from vine_mujoco.config.clone import CloneChainConfig, is_clone_preset
from vine_mujoco.config.clone3d import Clone3DConfig, is_3d_preset
from vine_mujoco.config.physical import MAX_SEGMENTS
from vine_mujoco.config.replay_params import load_params
from vine_mujoco.config.schema import parse
from vine_mujoco.config.task import NavConfig
from vine_mujoco.config.training import TrainingConfig
from vine_mujoco.config.yamlload import load_yaml, yaml_problem

PRESET_DIR = Path(__file__).parent


def list_presets() -> list[str]:
    """Names of the shipped presets."""
    return sorted(p.stem for p in PRESET_DIR.glob("*.yaml"))


def preset_path(name: str | Path) -> Path:
    """The YAML file of preset ``name`` (a shipped name or a path to a YAML file)."""
    path = Path(name)
    if path.suffix in (".yaml", ".yml"):
        if not path.is_file():
            raise ValueError(f"preset: file {str(path)!r} does not exist")
        return path
    path = PRESET_DIR / f"{name}.yaml"
    if not path.is_file():
        raise ValueError(f"preset must be one of {list_presets()} or a YAML file, got {name!r}")
    return path


def _read_preset(name: str | Path) -> tuple[Path, dict[str, Any]]:
    """The preset's file and its mapping (``name`` defaulting to the file's stem)."""
    path = preset_path(name)
    try:
        data = load_yaml(path.read_text())
    except yaml.YAMLError as exc:
        raise ValueError(f"preset {str(path)!r}: malformed YAML{yaml_problem(exc)}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"preset {str(path)!r}: cannot read it ({exc})") from None
    if not isinstance(data, dict):
        raise ValueError(f"preset {str(path)!r}: expected a mapping of keys, got {data!r}")
    if "kind" in data and data["kind"] != "clone":
        raise ValueError(
            f"preset {str(path)!r}: kind must be 'clone' (a clone chain; an RL or 3D preset "
            f"has no kind), got {data['kind']!r}"
        )
    data.setdefault("name", path.stem)
    return path, data


def load_preset(name: str | Path) -> TrainingConfig:
    """Read and validate the planar preset ``name`` (a shipped name or a YAML file's path).

    Raises:
        ValueError: For an unknown preset, malformed YAML, an invalid key or value (the
            message names its key path), or a 3D preset (:func:`load_preset3d` reads it).
    """
    path, data = _read_preset(name)
    if is_3d_preset(data):
        raise ValueError(
            f"preset {str(path)!r} is a 3D preset (scenario {data['scenario']}): "
            "train runs it, load_preset3d reads it"
        )
    if is_clone_preset(data):
        raise ValueError(
            f"preset {str(path)!r} is a clone chain (kind: clone): train runs it, "
            "load_clone_preset reads it"
        )
    return preset_from_mapping(data, str(path))


def load_preset3d(name: str | Path) -> Clone3DConfig | None:
    """The 3D preset ``name`` (scenario ``3d-...``) validated, or None for a planar one.

    Raises:
        ValueError: For an unknown preset, malformed YAML, or an invalid key or value of
            a 3D preset (``preset FILE: KEY ...``).
    """
    path, data = _read_preset(name)
    if not is_3d_preset(data):
        return None
    try:
        return parse(Clone3DConfig, data)
    except ValueError as exc:
        raise ValueError(f"preset {str(path)}: {exc}") from None


def load_clone_preset(name: str | Path) -> CloneChainConfig | None:
    """The clone-chain preset ``name`` (``kind: clone``) validated, or None for another kind.

    Raises:
        ValueError: For an unknown preset, malformed YAML, or an invalid key or value of
            a clone preset (``preset FILE: KEY ...``).
    """
    path, data = _read_preset(name)
    if not is_clone_preset(data):
        return None
    try:
        return parse(CloneChainConfig, data)
    except ValueError as exc:
        raise ValueError(f"preset {str(path)}: {exc}") from None


def _with_params(data: dict[str, Any]) -> dict[str, Any]:
    """``data`` with ``env.params`` (a parameter file) expanded into ``env.vine`` and ``env.sim``.

    Raises:
        ValueError: ``env.params: ...`` for a file :func:`load_params` refuses, one with
            ``contact: chords`` (the env collides at segment ends), or ``env.vine`` or
            ``env.sim`` given beside it.
    """
    env = data.get("env")
    if not isinstance(env, dict) or "params" not in env:
        return data
    env = dict(env)
    name = env.pop("params")
    for key in ("vine", "sim"):
        if key in env:
            raise ValueError(f"env.params: env.{key} is not allowed with it (the file sets it)")
    if not isinstance(name, str):
        raise ValueError(f"env.params must name a parameter file, got {name!r}")
    try:
        params = load_params(name)
    except ValueError as exc:
        raise ValueError(f"env.params: {exc}") from None
    if params.contact != "ends":
        raise ValueError(
            f"env.params: the env collides at segment ends; {name!r} has contact {params.contact!r}"
        )
    mapping = params.env_mapping()
    s_max = env.get("s_max", NavConfig.s_max)
    if isinstance(s_max, (int, float)):  # a bad s_max is NavConfig's to refuse
        reach = MAX_SEGMENTS * params.vine.segment_length
        if s_max > reach:
            raise ValueError(
                f"env.params: {name!r} has vine.segment_length {params.vine.segment_length:g} "
                f"m, at most {MAX_SEGMENTS} segments = {reach:g} m, shorter than the env's "
                f"s_max {s_max:g} m; give env.s_max <= {reach:g} or a file with longer segments"
            )
        mapping["vine"]["max_length"] = s_max  # the env's length, before NavConfig sets it
    return {**data, "env": {**env, **mapping}}


def preset_from_mapping(data: dict[str, Any], source: str = "preset") -> TrainingConfig:
    """Parse a preset mapping (as read from YAML) into a :class:`TrainingConfig`.

    ``env.params: FILE`` (a parameter file of ``vine-mujoco replay --params``, or a
    shipped one's name, e.g. ``diffvine``) sets ``env.vine`` and ``env.sim`` from it
    (:meth:`~vine_mujoco.config.replay_params.ReplayParams.env_mapping`).

    Raises:
        ValueError: ``"{source}: {key path} ..."`` for an invalid key or value.
    """
    try:
        return parse(TrainingConfig, _with_params(data))
    except ValueError as exc:
        raise ValueError(f"preset {source}: {exc}") from None


def preset_to_mapping(config: TrainingConfig) -> dict[str, Any]:
    """The preset as plain data (for ``config.json``), hard-goal pools left out."""
    out = asdict(config)
    out["env"]["curriculum"].pop("hard_goal_pool", None)
    return out
