"""Search spaces of sweeps: YAML files mapping preset key paths to Optuna distributions.

A search space is a YAML mapping from a preset key path to a distribution::

    algorithm.kwargs.learning_rate: {low: 1.0e-5, high: 1.0e-3, log: true}
    algorithm.kwargs.batch_size: {choices: [64, 128, 256]}
    algorithm.kwargs.train_freq: {low: 1, high: 8}        # integers: low and high ints

The shipped ones are ``presets/spaces/ALGORITHM.yaml`` (a ``spaces/PRESET.yaml`` takes
precedence, :func:`space_path`); :func:`load_space` checks every key, bound and choice
against the preset's schema and the algorithm's keywords before any work, and
:func:`suggest` samples one on an Optuna trial.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import optuna
import yaml

from vine_mujoco.config.training import TrainingConfig
from vine_mujoco.config.yamlload import load_yaml
from vine_mujoco.rl.presets import PRESET_DIR, preset_from_mapping, preset_to_mapping
from vine_mujoco.rl.resolve import algorithm_kwargs

SPACE_DIR = PRESET_DIR / "spaces"
"""The shipped search spaces (``ALGORITHM.yaml`` in lower case, or ``PRESET.yaml``)."""
FIXED_KEYS = {
    "timesteps": "the trials' budget is --timesteps (or the preset's)",
    "seed": "seeds are studied with --seeds",
    "name": "the preset's name",
}
"""Preset keys a search space may not sample, and why."""


def set_path(doc: dict[str, Any], path: str, value: Any) -> None:
    """Set the value at a dotted key path of ``doc``, making the mappings on the way."""
    keys = path.split(".")
    for key in keys[:-1]:
        if not isinstance(doc.get(key), dict):
            doc[key] = {}
        doc = doc[key]
    doc[keys[-1]] = value


def plain_preset(cfg: TrainingConfig) -> dict[str, Any]:
    """The preset as YAML-ready plain data (tuples as lists)."""
    return json.loads(json.dumps(preset_to_mapping(cfg)))


def with_params(cfg: TrainingConfig, params: dict[str, Any]) -> TrainingConfig:
    """``cfg`` with the sampled ``params`` (key paths) set, validated.

    Raises:
        ValueError: For a key the schema lacks, a value out of range, or a keyword the
            algorithm does not take.
    """
    doc = plain_preset(cfg)
    for path, value in params.items():
        set_path(doc, path, value)
    new = preset_from_mapping(doc, f"{cfg.name} with {params}")
    algorithm_kwargs(new)  # the algorithm takes every keyword
    return new


def space_path(cfg: TrainingConfig, space: str | Path | None = None) -> Path:
    """The search space of ``cfg``: ``space``, else ``spaces/PRESET.yaml``, ``spaces/ALGO.yaml``."""
    if space is not None:
        path = Path(space)
        if not path.is_file():
            raise ValueError(f"space: file {str(path)!r} does not exist")
        return path
    for stem in (cfg.name, cfg.algorithm.name.lower()):
        path = SPACE_DIR / f"{stem}.yaml"
        if path.is_file():
            return path
    raise ValueError(f"space: no search space for preset {cfg.name!r}; pass --space FILE")


def load_space(cfg: TrainingConfig, space: str | Path | None = None) -> dict[str, dict]:
    """Read and check a search space against ``cfg`` (see the module docstring).

    Raises:
        ValueError: ``space FILE: KEY: ...`` for an unknown parameter, an empty range, a
            malformed distribution or a bound the preset's schema refuses.
    """
    path = space_path(cfg, space)
    try:
        doc = load_yaml(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ValueError(f"space {str(path)!r}: cannot read it ({exc})") from None
    if not isinstance(doc, dict) or not doc:
        raise ValueError(f"space {str(path)!r}: expected a mapping of key paths, got {doc!r}")
    out = {}
    for key, dist in doc.items():
        where = f"space {str(path)!r}: {key}"
        if key in FIXED_KEYS:
            raise ValueError(f"{where}: {FIXED_KEYS[key]}, not a search parameter")
        if not isinstance(dist, dict):
            raise ValueError(f"{where}: expected {{low, high[, log, step]}} or {{choices}}")
        if "choices" in dist:
            if set(dist) != {"choices"}:
                raise ValueError(f"{where}: choices takes no other keys, got {sorted(dist)}")
            values = dist["choices"]
            if not isinstance(values, list) or not values:
                raise ValueError(f"{where}: choices must be a non-empty list, got {values!r}")
            for v in values:
                if v is not None and not isinstance(v, (bool, int, float, str)):
                    raise ValueError(
                        f"{where}: a choice must be a number, a string, true/false or null "
                        f"(Optuna's categorical values), got {v!r}"
                    )
        else:
            extra = set(dist) - {"low", "high", "log", "step"}
            if extra or not {"low", "high"} <= set(dist):
                raise ValueError(f"{where}: expected {{low, high[, log, step]}}, got {dist!r}")
            low, high = dist["low"], dist["high"]
            for name, v in (("low", low), ("high", high)):
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                    raise ValueError(f"{where}: {name} must be a finite number, got {v!r}")
            if not low < high:
                raise ValueError(f"{where}: empty range: low must be < high, got [{low}, {high}]")
            if dist.get("log") and low <= 0:
                raise ValueError(f"{where}: a log range needs low > 0, got {low}")
            values = [low, high]
            try:
                _distribution(dist)
            except ValueError as exc:
                raise ValueError(f"{where}: {exc}") from None
        for value in values:
            try:
                with_params(cfg, {key: value})
            except ValueError as exc:
                text = str(exc).removeprefix(f"{key}: ")  # the key path named once
                raise ValueError(f"{where}: {text}") from None
        out[str(key)] = dict(dist)
    return out


def _distribution(dist: dict[str, Any]) -> Any:
    """The Optuna distribution of a ``{low, high[, log, step]}`` entry (Optuna checks it)."""
    log, step = bool(dist.get("log", False)), dist.get("step")
    if isinstance(dist["low"], int) and isinstance(dist["high"], int):
        if step is not None and (isinstance(step, bool) or not isinstance(step, int)):
            raise ValueError(f"step of an integer range must be an integer, got {step!r}")
        return optuna.distributions.IntDistribution(
            dist["low"], dist["high"], log=log, step=1 if step is None else step
        )
    return optuna.distributions.FloatDistribution(
        float(dist["low"]), float(dist["high"]), log=log, step=step
    )


def suggest(trial: Any, space: dict[str, dict]) -> dict[str, Any]:
    """Sample ``space`` on an Optuna trial."""
    params = {}
    for key, dist in space.items():
        if "choices" in dist:
            params[key] = trial.suggest_categorical(key, dist["choices"])
        elif isinstance(dist["low"], int) and isinstance(dist["high"], int):
            params[key] = trial.suggest_int(
                key,
                dist["low"],
                dist["high"],
                step=int(dist.get("step", 1)),
                log=bool(dist.get("log", False)),
            )
        else:
            params[key] = trial.suggest_float(
                key,
                float(dist["low"]),
                float(dist["high"]),
                step=dist.get("step"),
                log=bool(dist.get("log", False)),
            )
    return params
