"""3D training presets: :class:`Clone3DConfig`, behaviour cloning of the 3D planner + DAgger.

A preset whose ``scenario`` is a 3D one (``3d-varying-goal``, ``3d-obstacle``) is parsed
into this frozen dataclass (:func:`vine_mujoco.config.schema.parse`; an unknown key, a
wrong type or a value out of range is a one-line ``ValueError`` starting with its key)::

    description: ...
    scenario: 3d-varying-goal   # the task: goal ranges and obstacles (SCENARIOS3D)
    seed: 0                     # weights, batches, expert mixing
    goal_seed: 1000             # training goals: round r draws from goal_seed + r
    expert_goals: 2000          # round 0: the expert's own episodes
    rounds: 4                   # DAgger rounds after it: the clone's episodes, labelled
    round_goals: 1000
    near_goals: 0               # per round, more goals within near_distance of an obstacle
    near_distance: 0.4          # (m; where the vine bends round it: rl.evaluate3d)
    beta: 0.0                   # share of DAgger steps that take the expert's action
    epochs: 10                  # passes over the labels in round 0
    round_epochs: 4             # passes over all labels after each DAgger round
    batch_size: 1024
    learning_rate: 0.001        # Adam, cosine-decayed to 0 within each fit
    net_arch: [256, 256]
    mirror: [y, z]              # symmetries of the scenario each label is mirrored by
    choose_goals: 300           # the rounds' models are compared on these goals ...
    choose_seed: 500            # ... drawn from this seed; the best one is kept
    max_steps: 100              # episode limit (VineNav3D-v0's), the planner's depth
    labels: scenario            # the labelling expert: the scenario's planner, or "free":
                                # the planner without the obstacles (the env keeps them)
    init: ""                    # a 3D agent (shipped name or .zip) whose Q-network starts
                                # the clone; round 0 then runs the clone (DAgger), not the
                                # expert ("": fresh weights from seed, the expert's round 0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from vine_mujoco.config.checks import check_int_at_least, check_probability
from vine_mujoco.config.task3d import SCENARIOS3D

SYMMETRIES3D = {"3d-varying-goal": ("y", "z"), "3d-obstacle": ("z",)}
"""The mirror images (y -> -y, z -> -z in the base's frame) that map each 3D scenario
onto itself (the sphere of ``3d-obstacle`` lies at z = 0)."""


@dataclass(frozen=True)
class Clone3DConfig:
    """A 3D training preset (module docstring); every field is checked on construction."""

    name: str = "clone3d"
    description: str = ""
    scenario: str = "3d-varying-goal"
    seed: int = 0
    goal_seed: int = 1000
    expert_goals: int = 2000
    rounds: int = 4
    round_goals: int = 1000
    near_goals: int = 0
    near_distance: float = 0.4
    beta: float = 0.0
    epochs: int = 10
    round_epochs: int = 4
    batch_size: int = 1024
    learning_rate: float = 1e-3
    net_arch: tuple[int, ...] = (256, 256)
    mirror: tuple[str, ...] = ("y", "z")
    choose_goals: int = 300
    choose_seed: int = 500
    max_steps: int = 100
    labels: str = "scenario"
    init: str = ""

    def __post_init__(self) -> None:
        if self.scenario not in SYMMETRIES3D:
            raise ValueError(
                f"scenario must be one of {sorted(SCENARIOS3D)} for a 3D preset, "
                f"got {self.scenario!r}"
            )
        for name in ("seed", "goal_seed", "choose_seed", "rounds"):
            check_int_at_least(name, getattr(self, name), 0)
        for name in ("expert_goals", "round_goals", "epochs", "round_epochs", "batch_size"):
            check_int_at_least(name, getattr(self, name), 1)
        check_int_at_least("choose_goals", self.choose_goals, 1)
        check_int_at_least("near_goals", self.near_goals, 0)
        near = float(self.near_distance)
        if not math.isfinite(near) or near <= 0.05:
            raise ValueError(f"near_distance must be > 0.05 m (r_r), got {self.near_distance!r}")
        if self.near_goals and not SCENARIOS3D[self.scenario].obstacles:
            raise ValueError(f"near_goals: {self.scenario} has no obstacles to be near")
        check_int_at_least("max_steps", self.max_steps, 1)
        if self.labels not in ("scenario", "free"):
            raise ValueError(f"labels must be 'scenario' or 'free', got {self.labels!r}")
        if not isinstance(self.init, str):
            raise ValueError(f"init must be a 3D agent's name or .zip path, got {self.init!r}")
        check_probability("beta", self.beta)
        lr = float(self.learning_rate)
        if not math.isfinite(lr) or lr <= 0:
            raise ValueError(f"learning_rate must be > 0, got {self.learning_rate!r}")
        if not self.net_arch or any(int(u) != u or u < 1 for u in self.net_arch):
            raise ValueError(f"net_arch must be integers >= 1, got {list(self.net_arch)!r}")
        allowed = SYMMETRIES3D[self.scenario]
        for axis in self.mirror:
            if axis not in allowed:
                raise ValueError(
                    f"mirror: {axis!r} is no symmetry of {self.scenario} (allowed: {list(allowed)})"
                )
        if len(set(self.mirror)) != len(self.mirror):
            raise ValueError(f"mirror: each axis once, got {list(self.mirror)!r}")
        if self.choose_seed == self.goal_seed or (
            self.goal_seed <= self.choose_seed <= self.goal_seed + self.rounds
        ):
            raise ValueError(
                f"choose_seed must differ from the training goals' seeds goal_seed.."
                f"goal_seed + rounds ({self.goal_seed}..{self.goal_seed + self.rounds}), "
                f"got {self.choose_seed}"
            )


def is_3d_preset(data: object) -> bool:
    """Whether a preset mapping is a 3D one (its ``scenario`` starts with ``3d-``)."""
    return isinstance(data, dict) and str(data.get("scenario", "")).startswith("3d-")


__all__ = ["SYMMETRIES3D", "Clone3DConfig", "is_3d_preset"]
