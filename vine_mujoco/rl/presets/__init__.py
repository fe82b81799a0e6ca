"""Training presets: the YAML files in ``presets/``, read and validated."""

from __future__ import annotations

from dataclasses import fields
from pathlib import Path
from typing import Any

import yaml

from vine_mujoco.envs.nav import NavConfig
from vine_mujoco.envs.scenarios import SCENARIOS

PRESET_DIR = Path(__file__).parent
_TOP_KEYS = {
    "description",
    "scenario",
    "env",
    "max_episode_steps",
    "timesteps",
    "n_envs",
    "seed",
    "reward_scale",
    "distance_reward_scale",
    "distance_reward",
    "features",
    "net_arch",
    "dqn",
    "exploration",
    "learning_starts_episodes",
    "eval",
    "near_base_goals",
    "failed_goal_replay",
    "init_model",
    "mirror_transitions",
    "hard_goals",
    "hard_goal_steps",
}
_DQN_KEYS = {
    "learning_rate",
    "buffer_size",
    "batch_size",
    "gamma",
    "tau",
    "train_freq",
    "gradient_steps",
    "target_update_interval",
    "max_grad_norm",
    "n_steps",
}
FEATURES = ("raw", "arc", "loop")


def list_presets() -> list[str]:
    """Names of the shipped presets."""
    return sorted(p.stem for p in PRESET_DIR.glob("*.yaml"))


def load_preset(name: str) -> dict[str, Any]:
    """Read and validate preset ``name`` (a shipped name or a path to a YAML file).

    Raises:
        ValueError: For an unknown preset or an invalid field.
    """
    path = Path(name)
    if not (path.suffix in (".yaml", ".yml") and path.is_file()):
        path = PRESET_DIR / f"{name}.yaml"
    if not path.is_file():
        raise ValueError(f"preset must be one of {list_presets()} or a YAML file, got {name!r}")
    with path.open() as f:
        preset = yaml.safe_load(f)
    if not isinstance(preset, dict):
        raise ValueError(f"preset {name!r}: expected a mapping")
    preset["name"] = path.stem
    return check_preset(preset)


def check_preset(p: dict[str, Any]) -> dict[str, Any]:
    """Validate a preset mapping; returns it with defaults filled in."""
    unknown = set(p) - _TOP_KEYS - {"name"}
    if unknown:
        raise ValueError(f"preset: unknown keys {sorted(unknown)}; known: {sorted(_TOP_KEYS)}")
    if p.get("scenario") not in SCENARIOS:
        raise ValueError(f"preset scenario must be one of {sorted(SCENARIOS)}")
    p.setdefault("env", {})
    known_env = {f.name for f in fields(NavConfig)} - {"goal", "obstacles", "vine"}
    bad = set(p["env"]) - known_env
    if bad:
        raise ValueError(f"preset env: unknown keys {sorted(bad)}; known: {sorted(known_env)}")
    for key, default in (("max_episode_steps", 100), ("timesteps", 100_000), ("n_envs", 1)):
        v = p.setdefault(key, default)
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            raise ValueError(f"preset {key} must be an integer >= 1, got {v!r}")
    p.setdefault("seed", 0)
    p.setdefault("reward_scale", 1.0)
    if not (isinstance(p["reward_scale"], (int, float)) and p["reward_scale"] > 0):
        raise ValueError(f"preset reward_scale must be > 0, got {p['reward_scale']!r}")
    p.setdefault("distance_reward_scale", p["reward_scale"])
    drs = p["distance_reward_scale"]
    if not (isinstance(drs, (int, float)) and drs > 0):
        raise ValueError(f"preset distance_reward_scale must be > 0, got {drs!r}")
    if p.setdefault("distance_reward", "paper") not in ("paper", "potential"):
        raise ValueError(
            f"preset distance_reward must be 'paper' or 'potential', got {p['distance_reward']!r}"
        )
    p.setdefault("features", "raw")
    if p["features"] not in FEATURES:
        raise ValueError(f"preset features must be one of {FEATURES}, got {p['features']!r}")
    p.setdefault("net_arch", [64, 64])
    p.setdefault("dqn", {})
    bad = set(p["dqn"]) - _DQN_KEYS
    if bad:
        raise ValueError(f"preset dqn: unknown keys {sorted(bad)}; known: {sorted(_DQN_KEYS)}")
    lr = p["dqn"].get("learning_rate", 1e-4)
    rates = lr if isinstance(lr, list) else [lr]
    if not (1 <= len(rates) <= 2 and all(isinstance(r, (int, float)) and r > 0 for r in rates)):
        raise ValueError(f"preset dqn.learning_rate must be > 0 or [initial, final], got {lr!r}")
    ex = p.setdefault("exploration", {"per_episode": 0.05, "initial": 1.0, "final": 0.0})
    if ("per_episode" in ex) == ("fraction" in ex):
        raise ValueError("preset exploration needs exactly one of per_episode, fraction")
    for k in ("initial", "final"):
        if not 0.0 <= float(ex.get(k, -1)) <= 1.0:
            raise ValueError(f"preset exploration.{k} must be in [0, 1]")
    n = p.setdefault("learning_starts_episodes", 20)
    if isinstance(n, bool) or not isinstance(n, int) or n < 0:
        raise ValueError(f"preset learning_starts_episodes must be an integer >= 0, got {n!r}")
    nb = p.setdefault("near_base_goals", 0.0)
    if not (isinstance(nb, (int, float)) and 0.0 <= nb <= 1.0):
        raise ValueError(f"preset near_base_goals must be in [0, 1], got {nb!r}")
    fg = p.setdefault("failed_goal_replay", 0.0)
    if isinstance(fg, bool) or not (isinstance(fg, (int, float)) and 0.0 <= fg <= 1.0):
        raise ValueError(f"preset failed_goal_replay must be in [0, 1], got {fg!r}")
    hg = p.setdefault("hard_goals", 0.0)
    if isinstance(hg, bool) or not (isinstance(hg, (int, float)) and 0.0 <= hg <= 1.0):
        raise ValueError(f"preset hard_goals must be in [0, 1], got {hg!r}")
    hs = p.setdefault("hard_goal_steps", 45)
    if isinstance(hs, bool) or not isinstance(hs, int) or not 1 <= hs <= 200:
        raise ValueError(f"preset hard_goal_steps must be an integer in [1, 200], got {hs!r}")
    mirror = p.setdefault("mirror_transitions", False)
    if not isinstance(mirror, bool):
        raise ValueError(f"preset mirror_transitions must be true or false, got {mirror!r}")
    if mirror and int(p["dqn"].get("n_steps", 1)) > 1:
        raise ValueError("preset mirror_transitions does not combine with dqn.n_steps > 1")
    init = p.setdefault("init_model", None)
    if init is not None and not (isinstance(init, str) and Path(init).is_file()):
        raise ValueError(f"preset init_model must be the path of a saved agent, got {init!r}")
    ev = p.setdefault("eval", {})
    ev.setdefault("freq", 10_000)
    ev.setdefault("episodes", 50)
    ev.setdefault("max_steps", 200)
    ev.setdefault("reachable_goals", False)
    if not isinstance(ev["reachable_goals"], bool):
        raise ValueError(
            f"preset eval.reachable_goals must be true or false, got {ev['reachable_goals']!r}"
        )
    return p
