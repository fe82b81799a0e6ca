"""Training presets as typed configuration: :class:`TrainingConfig` and its sections.

A preset YAML file (``vine_mujoco/rl/presets/NAME.yaml`` or your own) is parsed once
into these frozen dataclasses (:func:`vine_mujoco.config.schema.parse`), resolved with
the command line's overrides and passed down to training. Its sections::

    description: ...          # free text
    scenario: obstacle        # fixed-goal | varying-goal | obstacle (goal and obstacles)
    scene: FILE               # optional: obstacles from a scene file (replace the scenario's),
                              # or random: a new random scene every random_scene.every episodes
    random_scene: {...}       # RandomScene: the random scenes' parameters (scene: random)
    seed: 0                   # reaches numpy, torch and the envs
    timesteps: 600000
    n_envs: 1
    max_episode_steps: 200
    env: {...}                # NavConfig fields (backend, reward weights, ...)
    curriculum: {...}         # CurriculumConfig
    algorithm: {...}          # AlgorithmConfig: SB3 algorithm, network, kwargs
    exploration: {...}        # ExplorationConfig: epsilon schedule
    eval: {...}               # EvalConfig
    checkpoints: {...}        # CheckpointConfig

Every key is checked: an unknown key, a wrong type, a non-finite number or a value out
of range is a ``ValueError`` whose message starts with its key path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

from vine_mujoco.config.checks import (
    check_in_range,
    check_int_at_least,
    check_int_in,
    check_probability,
)
from vine_mujoco.config.obstacles import BasePose, SceneObstacle, check_obstacles
from vine_mujoco.config.scene import RandomScene, as_scene
from vine_mujoco.config.task import SCENARIOS, NavConfig, check_goal_clear

ALGORITHMS = ("DQN", "SAC", "TD3", "DDPG", "TQC")
"""The algorithms a preset can name: DQN on the discrete actions; SAC, TD3, DDPG
(Stable-Baselines3) and TQC (sb3-contrib) on ``env.action_space: continuous``."""
CONTINUOUS_ALGORITHMS = ("SAC", "TD3", "DDPG", "TQC")
"""The algorithms of :data:`ALGORITHMS` that act in the continuous action space."""
FEATURES = ("raw", "arc", "loop")
"""The network inputs of :class:`vine_mujoco.rl.features.ObservationFeatures`."""
MANAGED_KWARGS = {
    "policy": "algorithm.policy",
    "env": "the scenario and env sections",
    "seed": "seed",
    "device": "(always cpu)",
    "verbose": "(always 0)",
    "policy_kwargs": "algorithm.net_arch and algorithm.features",
    "learning_starts": "exploration.learning_starts_episodes",
    "exploration_fraction": "exploration",
    "exploration_initial_eps": "exploration",
    "exploration_final_eps": "exploration",
    "replay_buffer_class": "algorithm.mirror_transitions and algorithm.her_goals",
    "replay_buffer_kwargs": "algorithm.her_goals",
    "action_noise": "algorithm.action_noise",
    "tensorboard_log": "(the run folder)",
}
"""SB3 keywords a preset sets elsewhere, and where."""


def _positive_number(path: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{path} must be a finite number, got {value!r}")
    if value <= 0:
        raise ValueError(f"{path} must be > 0, got {value!r}")
    return float(value)


def check_algorithm_kwargs(kwargs: dict[str, Any]) -> None:
    """Check the ranges of the common SB3 hyperparameters in ``kwargs`` (named ``kwargs.*``).

    ``learning_rate`` is a number > 0 or ``{initial: a, final: b}`` (linear over the
    run); ``gamma`` and ``tau`` are in (0, 1]; sizes, frequencies and step counts are
    integers >= 1 (``train_freq`` also ``[n, "step" | "episode"]``); ``max_grad_norm``
    is > 0. Keywords set elsewhere in the preset (:data:`MANAGED_KWARGS`) are refused.
    Whether the algorithm takes a keyword at all is checked by training, which knows it.
    """
    for key, where in MANAGED_KWARGS.items():
        if key in kwargs:
            raise ValueError(f"kwargs.{key}: set by the preset's {where}, not here")
    lr = kwargs.get("learning_rate")
    if isinstance(lr, dict):
        if set(lr) != {"initial", "final"}:
            raise ValueError(
                f"kwargs.learning_rate must be a number or {{initial, final}}, got {lr!r}"
            )
        for k in ("initial", "final"):
            _positive_number(f"kwargs.learning_rate.{k}", lr[k])
    elif lr is not None:
        _positive_number("kwargs.learning_rate", lr)
    for key in ("gamma", "tau"):
        if key in kwargs:
            v = kwargs[key]
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise ValueError(f"kwargs.{key} must be a number in (0, 1], got {v!r}")
            check_in_range(f"kwargs.{key}", v, 0.0, 1.0, low_open=True)
    for key in ("buffer_size", "batch_size", "gradient_steps", "target_update_interval"):
        if key in kwargs:
            check_int_at_least(f"kwargs.{key}", kwargs[key], 1)
    if "n_steps" in kwargs:
        check_int_at_least("kwargs.n_steps", kwargs["n_steps"], 1)
    if "train_freq" in kwargs:
        tf = kwargs["train_freq"]
        if isinstance(tf, (list, tuple)):
            if len(tf) != 2 or tf[1] not in ("step", "episode"):
                raise ValueError(
                    f'kwargs.train_freq must be n or [n, "step"|"episode"], got {tf!r}'
                )
            check_int_at_least("kwargs.train_freq[0]", tf[0], 1)
        else:
            check_int_at_least("kwargs.train_freq", tf, 1)
    if "max_grad_norm" in kwargs:
        _positive_number("kwargs.max_grad_norm", kwargs["max_grad_norm"])
    if "policy_delay" in kwargs:
        check_int_at_least("kwargs.policy_delay", kwargs["policy_delay"], 1)
    for key in ("target_policy_noise", "target_noise_clip"):
        if key in kwargs:
            v = kwargs[key]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"kwargs.{key} must be a finite number >= 0, got {v!r}")
            if v < 0:
                raise ValueError(f"kwargs.{key} must be >= 0, got {v!r}")
    if "ent_coef" in kwargs:  # SAC, TQC: a number > 0, "auto" or "auto_X" (X > 0 the start)
        v = kwargs["ent_coef"]
        if isinstance(v, str):
            start = v[5:] if v.startswith("auto_") else ("1" if v == "auto" else None)
            try:
                ok = start is not None and float(start) > 0
            except ValueError:
                ok = False
            if not ok:
                raise ValueError(
                    f"kwargs.ent_coef must be a number > 0, 'auto' or 'auto_X', got {v!r}"
                )
        else:
            _positive_number("kwargs.ent_coef", v)
    if "top_quantiles_to_drop_per_net" in kwargs:  # TQC: of its 25 quantiles per critic
        check_int_in(
            "kwargs.top_quantiles_to_drop_per_net", kwargs["top_quantiles_to_drop_per_net"], 0, 24
        )


@dataclass(frozen=True)
class AlgorithmConfig:
    """The learner: an SB3 algorithm, its network and its keyword arguments."""

    name: Literal["DQN", "SAC", "TD3", "DDPG", "TQC"] = "DQN"
    """The algorithm (one of :data:`ALGORITHMS`); all but DQN need
    ``env.action_space: continuous``."""
    policy: Literal["MlpPolicy", "MultiInputPolicy"] = "MlpPolicy"
    """SB3's policy name: ``MlpPolicy`` for the paper's vector observation,
    ``MultiInputPolicy`` for ``env.observation: goal`` (a mapping)."""
    net_arch: tuple[int, ...] = (64, 64)
    """Hidden layer sizes of the network (SB3's ``policy_kwargs.net_arch``)."""
    features: Literal["raw", "arc", "loop"] = "raw"
    """Network input: the scaled observation (``raw``), plus free-arc features computed
    from it (``arc``, Eq. 1-2), plus loop features (``loop``)."""
    kwargs: dict[str, Any] = field(default_factory=dict)
    """Keyword arguments passed to the SB3 algorithm as they are (see
    :func:`check_algorithm_kwargs`); ``learning_rate: {initial, final}`` is a linear
    schedule over the run."""
    mirror_transitions: bool = False
    """Also store every transition mirrored in the x axis (scenes must be symmetric
    under y -> -y, or told apart by the observation)."""
    init_model: str | None = None
    """Start from the weights of this saved agent (fine-tuning), or None."""
    her_goals: int = 0
    """Hindsight experience replay: goals relabelled per stored transition (SB3's
    ``HerReplayBuffer``, ``n_sampled_goal``, strategy ``future``); 0: off. Needs
    ``env.observation: goal`` (``GoalVineNavEnv``)."""
    action_noise: float | None = None
    """Standard deviation of Gaussian noise added to the continuous actions while
    training (SB3's ``NormalActionNoise``, in units of the box's half-width, > 0): the
    exploration of TD3 and DDPG (SB3 takes it for SAC and TQC too, on top of their own);
    None: none (SB3's default). Not for DQN."""
    actor_average: float | None = None
    """Evaluate, and keep as ``best_model.zip``, an exponential moving average of the
    actor's weights instead of the live actor: after every gradient step the average
    moves toward the actor by this rate, in (0, 1) (0.001: an average over about the
    last 1,000 steps). Training itself is unchanged; ``final_model.zip`` is the live
    model (the best model's critic and target networks are the live ones of its
    evaluation: only its actor is averaged). None: the live actor. Not for DQN."""

    def __post_init__(self) -> None:
        if self.name not in ALGORITHMS:
            raise ValueError(f"name must be one of {ALGORITHMS}, got {self.name!r}")
        if self.actor_average is not None:
            if self.name not in CONTINUOUS_ALGORITHMS:
                raise ValueError(
                    f"actor_average: {self.name} has no actor to average (SAC, TD3, DDPG "
                    "and TQC have)"
                )
            check_in_range(
                "actor_average", self.actor_average, 0.0, 1.0, low_open=True, high_open=True
            )
        if self.action_noise is not None:
            if self.name not in CONTINUOUS_ALGORITHMS:
                raise ValueError(
                    f"action_noise: {self.name} explores by epsilon-greedy (the exploration "
                    "section), not by action noise"
                )
            _positive_number("action_noise", self.action_noise)
        if self.policy not in ("MlpPolicy", "MultiInputPolicy"):
            raise ValueError(
                f"policy must be 'MlpPolicy' or 'MultiInputPolicy', got {self.policy!r}"
            )
        check_int_in("her_goals", self.her_goals, 0, 64)
        if self.her_goals and self.mirror_transitions:
            raise ValueError("her_goals does not combine with mirror_transitions")
        if self.features not in FEATURES:
            raise ValueError(f"features must be one of {FEATURES}, got {self.features!r}")
        if not self.net_arch:
            raise ValueError("net_arch must list at least one layer size")
        for i, width in enumerate(self.net_arch):
            check_int_in(f"net_arch[{i}]", width, 1, 65536)
        check_algorithm_kwargs(self.kwargs)
        if self.mirror_transitions and int(self.kwargs.get("n_steps", 1)) > 1:
            raise ValueError("mirror_transitions does not combine with kwargs.n_steps > 1")


@dataclass(frozen=True)
class ExplorationConfig:
    """Epsilon-greedy exploration and when learning starts (the paper's is per episode)."""

    initial: float = 1.0
    """Epsilon at the start, in [0, 1]."""
    final: float = 0.0
    """Epsilon at the end, in [0, 1]."""
    per_episode: float | None = None
    """Epsilon decrement per finished episode (the paper: 0.05); or ``fraction``. DQN
    takes one of the two (neither: the paper's 0.05 per episode); the continuous
    algorithms explore through their own policies and take neither."""
    fraction: float | None = None
    """Linear decay over this fraction of the run's steps instead, in (0, 1]."""
    learning_starts_episodes: int = 20
    """Gradient updates begin after this many episodes (the paper: 20)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "initial", check_probability("initial", self.initial))
        object.__setattr__(self, "final", check_probability("final", self.final))
        if self.final > self.initial:
            raise ValueError(f"final must be <= initial ({self.initial}), got {self.final}")
        if self.per_episode is not None and self.fraction is not None:
            raise ValueError("per_episode or fraction: give at most one")
        if self.per_episode is not None:
            check_in_range("per_episode", self.per_episode, 0.0, 1.0, low_open=True)
        if self.fraction is not None:
            check_in_range("fraction", self.fraction, 0.0, 1.0, low_open=True)
        check_int_at_least("learning_starts_episodes", self.learning_starts_episodes, 0)


@dataclass(frozen=True)
class CurriculumConfig:
    """Training goal sources besides the task's own sampling (see ``GoalCurriculum``)."""

    near_base_goals: float = 0.0
    """Probability per episode of a goal near the base (x in [0, 1], |y| <= 1)."""
    failed_goal_replay: float = 0.0
    """Probability per episode of replaying a goal the agent failed on."""
    hard_goals: float = 0.0
    """Probability per episode of a goal the optimal planner needs at least
    ``hard_goal_steps`` steps for (drawn once from 20,000 candidates)."""
    hard_goal_steps: int = 45
    """Fewest planner steps of a hard goal, in [1, 200]."""

    def __post_init__(self) -> None:
        for name in ("near_base_goals", "failed_goal_replay", "hard_goals"):
            object.__setattr__(self, name, check_probability(name, getattr(self, name)))
        check_int_in("hard_goal_steps", self.hard_goal_steps, 1, 200)


@dataclass(frozen=True)
class EvalConfig:
    """The periodic evaluation on a fixed goal set that chooses ``best_model.zip``."""

    frequency: int = 10_000
    """Environment steps between evaluations (>= 1)."""
    episodes: int = 50
    """Goals in the set (one episode each; the fixed goal once)."""
    max_steps: int = 200
    """Episode limit of the evaluation."""
    reachable_goals: bool = False
    """Draw the goal set from reachable goals only."""
    seed: int = 12345
    """Seed of the goal set and of the episodes' resets."""
    at_start: bool = False
    """Also evaluate the model before its first step (timesteps 0 in ``eval.csv``): a
    fine-tuned run (``algorithm.init_model``) then keeps its starting model as
    ``best_model.zip`` unless a later evaluation beats it."""

    def __post_init__(self) -> None:
        if not isinstance(self.at_start, bool):
            raise ValueError(f"at_start must be true or false, got {self.at_start!r}")
        check_int_at_least("frequency", self.frequency, 1)
        check_int_at_least("episodes", self.episodes, 1)
        check_int_in("max_steps", self.max_steps, 1, 10_000)
        check_int_at_least("seed", self.seed, 0)


@dataclass(frozen=True)
class CheckpointConfig:
    """Checkpoints (model, replay buffer, training state) that ``--resume`` continues from."""

    frequency: int | None = None
    """Environment steps between checkpoints; None: ``eval.frequency``."""

    def __post_init__(self) -> None:
        if self.frequency is not None:
            check_int_at_least("frequency", self.frequency, 1)


@dataclass(frozen=True)
class TrainingConfig:
    """A training preset, resolved: everything ``vine-mujoco train`` needs."""

    scenario: Literal["fixed-goal", "varying-goal", "obstacle"]
    """The paper's experiment: its goal and obstacles."""
    scene: str | None = None
    """Obstacles from a scene: a scene file's path (YAML, relative to the working
    directory) or a shipped scene's name (``paper``); they replace the scenario's
    obstacles (its goal stays). ``random``: a random scene of ``random_scene`` every
    ``random_scene.every`` episodes, in training and in the periodic evaluation. None:
    the scenario's."""
    random_scene: RandomScene = field(default_factory=RandomScene)
    """The random scenes' parameters (used with ``scene: random`` only)."""
    name: str = "run"
    """The preset's name (the YAML file's stem); the default output is ``runs/NAME``."""
    description: str = ""
    """Free text."""
    seed: int = 0
    """Seeds numpy, torch, the envs (env k: ``seed + 1000 k``) and the curriculum."""
    timesteps: int = 100_000
    """Environment steps of the whole run."""
    n_envs: int = 1
    """Parallel training environments (subprocesses above 1)."""
    max_episode_steps: int = 100
    """Episode limit of training (the registered env's is 100)."""
    env: NavConfig = field(default_factory=NavConfig)
    """The training task's parameters (the scenario sets its goal and obstacles)."""
    curriculum: CurriculumConfig = field(default_factory=CurriculumConfig)
    """Training goal sources."""
    algorithm: AlgorithmConfig = field(default_factory=AlgorithmConfig)
    """The learner."""
    exploration: ExplorationConfig = field(default_factory=ExplorationConfig)
    """Epsilon schedule (DQN) and when learning starts (every algorithm)."""
    eval: EvalConfig = field(default_factory=EvalConfig)
    """Periodic evaluation."""
    checkpoints: CheckpointConfig = field(default_factory=CheckpointConfig)
    """Checkpoints."""

    def __post_init__(self) -> None:
        if self.scenario not in SCENARIOS:
            raise ValueError(f"scenario must be one of {sorted(SCENARIOS)}, got {self.scenario!r}")
        check_int_at_least("seed", self.seed, 0)
        check_int_at_least("timesteps", self.timesteps, 1)
        check_int_in("n_envs", self.n_envs, 1, 64)
        check_int_at_least("max_episode_steps", self.max_episode_steps, 1)
        if self.env.goal is not None or self.env.obstacles or self.env.random_scene:
            raise ValueError("env: goal and obstacles come from the scenario and scene, not env")
        if self.random_scene != RandomScene() and self.scene != "random":
            raise ValueError("random_scene: set scene: random to use it")
        if self.scene is not None and self.scene != "random":
            try:
                sc = as_scene(self.scene)
            except ValueError as exc:
                raise ValueError(f"scene: {exc}") from None
            if not sc.base.identity and not self.env.base.identity and sc.base != self.env.base:
                raise ValueError(
                    f"env.base: the scene {self.scene!r} sets the base {sc.base}; give the "
                    "base in the scene or in env, not both"
                )
            try:
                obstacles = check_obstacles(sc.obstacles, self.env.vine.robot_radius, self.base)
                goal = SCENARIOS[self.scenario].goal
                if goal is not None:
                    check_goal_clear(goal, obstacles, self.env.vine.robot_radius)
            except ValueError as exc:
                raise ValueError(f"scene: {exc}") from None
        if self.env.curriculum.active:
            raise ValueError("env.curriculum: set the preset's curriculum section instead")
        goal_obs = self.env.observation == "goal"
        if goal_obs != (self.algorithm.policy == "MultiInputPolicy"):
            want = "MultiInputPolicy" if goal_obs else "MlpPolicy"
            raise ValueError(
                f"algorithm.policy: env.observation {self.env.observation!r} needs {want}, "
                f"got {self.algorithm.policy!r}"
            )
        if self.algorithm.her_goals and not goal_obs:
            raise ValueError("algorithm.her_goals: needs env.observation: goal")
        name, ex = self.algorithm.name, self.exploration
        continuous = name in CONTINUOUS_ALGORITHMS
        if continuous != (self.env.action_space == "continuous"):
            want = "continuous" if continuous else "discrete"
            raise ValueError(
                f"env.action_space: {name} acts in the {want} action space; set "
                f"env.action_space: {want}, got {self.env.action_space!r}"
            )
        if continuous:
            for key, default in (
                ("per_episode", None),
                ("fraction", None),
                ("initial", 1.0),
                ("final", 0.0),
            ):
                if getattr(ex, key) != default:
                    raise ValueError(
                        f"exploration.{key}: epsilon-greedy exploration is DQN's; {name} "
                        "explores through its policy (Gaussian noise: algorithm.action_noise)"
                    )
        elif ex.per_episode is None and ex.fraction is None:  # the paper's schedule
            object.__setattr__(
                self,
                "exploration",
                ExplorationConfig(
                    initial=ex.initial,
                    final=ex.final,
                    per_episode=0.05,
                    learning_starts_episodes=ex.learning_starts_episodes,
                ),
            )

    @property
    def obstacles(self) -> tuple[SceneObstacle, ...]:
        """The training task's obstacles: the scene's, else the scenario's (none: random)."""
        if self.scene == "random":
            return ()
        if self.scene is not None:
            return as_scene(self.scene).obstacles
        return SCENARIOS[self.scenario].obstacles

    @property
    def base(self) -> BasePose:
        """The training task's base pose: the scene file's, else ``env.base``."""
        if self.scene is not None and self.scene != "random":
            try:
                sc = as_scene(self.scene)
            except ValueError as exc:
                raise ValueError(f"scene: {exc}") from None
            if not sc.base.identity:
                return sc.base
        return self.env.base

    @property
    def checkpoint_frequency(self) -> int:
        """Steps between checkpoints."""
        return self.checkpoints.frequency or self.eval.frequency
