"""Train SB3 DQN agents on :class:`~vine_mujoco.envs.VineNavEnv` from YAML presets.

A preset (``vine_mujoco/presets/NAME.yaml``) names the scenario, the environment
options, the DQN hyperparameters, the exploration schedule and the budget. The
``paper-*`` presets are the paper's settings (Section 3.3: replay 20,000 FIFO, batch
64, learning after 20 episodes, epsilon from 1.0 down by 0.05 per episode to 0,
gamma 0.5, Adam, learning rate 0.1, or 0.01 / 0.001 with the obstacle); the others are
ours, tuned to reach the README's targets.

Episode-based schedules (epsilon per episode, learning after N episodes) run in
:class:`EpisodeSchedule`, a callback. Outputs go to ``--out`` (default ``runs/NAME``):
``monitor.csv`` (one line per training episode: return ``r``, steps ``l``), SB3's
``progress.csv`` and TensorBoard events, ``eval.csv`` (periodic evaluation on a fixed
goal set), ``best_model.zip``, ``final_model.zip``, ``checkpoints/`` (model and replay
buffer, for ``--resume``) and ``config.json`` (the resolved preset and command).
"""

from __future__ import annotations

import csv
import json
import time
from dataclasses import fields, replace
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
import yaml
from gymnasium.wrappers import TimeLimit
from numpy.typing import NDArray
from stable_baselines3 import DQN
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.logger import configure
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.common.utils import LinearSchedule, set_random_seed
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

from vine_mujoco.envs.nav import NavConfig, VineNavEnv, goal_reachable
from vine_mujoco.envs.scenarios import SCENARIOS, run_episode, sample_goals
from vine_mujoco.planning import cached_search

PRESET_DIR = Path(__file__).parent / "presets"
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


# --- the network's input ---------------------------------------------------------------
def _arc_tip(s: torch.Tensor, k: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Tip of the free constant-curvature arc of length ``s``, curvature ``k`` (Eq. 1-2)."""
    a = k * s
    small = a.abs() < 1e-4
    safe = torch.where(small, torch.ones_like(a), a)
    sinc = torch.where(small, 1 - a * a / 6, torch.sin(safe) / safe)
    cosc = torch.where(small, a / 2, (1 - torch.cos(safe)) / safe)
    return s * sinc, s * cosc


class ObservationFeatures(BaseFeaturesExtractor):
    """Scale the paper's 9-D observation by its bounds; optionally add arc features.

    ``features="arc"`` appends, computed from the observation by the constant-curvature
    model (Eq. 1-2, planar): the free tip of (s, kappa), the goal relative to it, and
    the arc that passes through the goal (its length and curvature) relative to (s,
    kappa). ``features="loop"`` adds, for each extreme curvature +-kappa_max, the
    distance from the goal to that free circle and the length at which the tip next
    passes its point nearest the goal, relative to s: goals near the base are reached
    by such loops. The observation itself stays the paper's.

    Args:
        observation_space: The env's observation space (bounds scale the inputs).
        features: One of :data:`FEATURES`.
    """

    def __init__(self, observation_space: gym.spaces.Box, features: str = "raw") -> None:
        if features not in FEATURES:
            raise ValueError(f"features must be one of {FEATURES}, got {features!r}")
        n = {"raw": 9, "arc": 15, "loop": 19}[features]
        super().__init__(observation_space, features_dim=n)
        self.kappa_max = float(observation_space.high[1])
        scale = np.maximum(np.abs(observation_space.low), np.abs(observation_space.high))
        self.register_buffer("scale", torch.as_tensor(scale, dtype=torch.float32))
        self.features = features

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """Features of a batch of observations."""
        x = obs / self.scale
        if self.features == "raw":
            return x
        s, k, xg, yg = obs[:, 0], obs[:, 1], obs[:, 4], obs[:, 5]
        tx, ty = _arc_tip(s, k)  # Eq. 1-2, planar: tip of the free arc
        r = torch.sqrt(xg * xg + yg * yg).clamp_min(1e-6)
        phi = torch.atan2(yg, xg)  # the arc through the goal turns by 2 phi
        sin_phi = torch.sin(phi)
        ratio = torch.where(
            phi.abs() < 1e-4,
            torch.ones_like(phi),
            phi / torch.where(phi.abs() < 1e-4, torch.ones_like(phi), sin_phi),
        )
        s_goal = (r * ratio).clamp(0, 10)
        k_goal = 2 * sin_phi / r
        extra = torch.stack(
            [
                tx / 5,
                ty / 5,
                (xg - tx) / 5,
                (yg - ty) / 5,
                (s_goal - s) / 5,
                (k_goal - k).clamp(-4, 4) / 2,
            ],
            dim=1,
        )
        if self.features == "arc":
            return torch.cat([x, extra], dim=1)
        loops = []
        radius = 1.0 / self.kappa_max
        for sign in (1.0, -1.0):  # circle of curvature sign * kappa_max, centre (0, sign R)
            cy = sign * radius
            dist = torch.sqrt(xg * xg + (yg - cy) ** 2)
            alpha = torch.atan2(yg - cy, xg)
            # arc length from the base, moving counter-clockwise (sign +) or clockwise
            arc = radius * torch.remainder(sign * alpha + torch.pi / 2, 2 * torch.pi)
            arc = torch.where(arc < s, arc + 2 * torch.pi * radius, arc)  # the tip's next pass
            loops += [(dist - radius) / 5, (arc - s) / 5]
        return torch.cat([x, extra, torch.stack(loops, dim=1)], dim=1)


class NearBaseGoals(gym.Wrapper):
    """Training only: sometimes a goal near the base.

    With probability ``p`` per episode the goal is uniform in x in [0, 1], y in [-1, 1]
    (such goals need long loops and are rare under the uniform sampling; when the
    environment samples only reachable goals, so does this wrapper); otherwise it is the
    environment's own.
    """

    def __init__(self, env: gym.Env, p: float, seed: int) -> None:
        super().__init__(env)
        self.p = float(p)
        self.rng = np.random.default_rng(seed)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Reset, sometimes with a near-base goal."""
        options = dict(options or {})
        if "goal" not in options and self.rng.random() < self.p:
            config = self.env.unwrapped.config
            while True:
                goal = (float(self.rng.uniform(0, 1)), float(self.rng.uniform(-1, 1)))
                if not config.reachable_goals_only or goal_reachable(*goal, config):
                    break
            options["goal"] = goal
        return self.env.reset(seed=seed, options=options)


def hard_goal_pool(
    config: NavConfig,
    min_steps: int,
    max_steps: int = 200,
    n_candidates: int = 20_000,
    seed: int = 0,
    cache_dir: str | Path = "runs/cache",
) -> NDArray[np.float64]:
    """Goals of the config's distribution that the optimal planner needs >= ``min_steps`` for.

    ``n_candidates`` goals are drawn as the environment draws them (reachable only when it
    samples reachable goals) and kept when the planner (:mod:`vine_mujoco.planning`,
    searched once and cached) reaches them within ``max_steps`` but in no fewer than
    ``min_steps``: the long loops near the base and the goals behind an obstacle.

    Raises:
        ValueError: If no candidate is that hard.
    """
    table = cached_search(replace(config, goal=None), max_steps, cache_dir, progress=True)
    goals = sample_goals(config, n_candidates, seed, reachable_only=config.reachable_goals_only)
    nodes = table.goal_nodes(goals, max_steps)
    steps = np.where(nodes >= 0, table.depth[np.maximum(nodes, 0)], -1)
    pool = goals[steps >= min_steps]
    if not len(pool):
        raise ValueError(f"hard_goal_steps: no goal needs {min_steps} or more planner steps")
    return pool


class HardGoals(gym.Wrapper):
    """Training only: sometimes a goal from a pool of hard goals (:func:`hard_goal_pool`).

    With probability ``p`` per episode the goal is drawn uniformly from ``pool``;
    otherwise it is the environment's own. Uniform sampling rarely gives the goals that
    need long manoeuvres, which the agents miss most.
    """

    def __init__(self, env: gym.Env, p: float, pool: NDArray, seed: int) -> None:
        super().__init__(env)
        self.p = float(p)
        self.pool = np.asarray(pool, dtype=float)
        self.rng = np.random.default_rng(seed)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Reset, sometimes with a hard goal."""
        options = dict(options or {})
        if "goal" not in options and self.rng.random() < self.p:
            x, y = self.pool[self.rng.integers(len(self.pool))]
            options["goal"] = (float(x), float(y))
        return self.env.reset(seed=seed, options=options)


class FailedGoalReplay(gym.Wrapper):
    """Training only: sometimes replay a goal the agent failed on (wraps the time limit).

    A goal whose episode ends without success (truncated) joins a list of at most
    ``capacity`` goals (oldest dropped); it leaves the list once an episode on it
    succeeds. With probability ``p`` per episode (and a non-empty list) the goal is
    drawn from the list. Training then dwells on the goals the agent misses (near-base
    loops, goals behind the obstacle) without a hand-made curriculum.
    """

    def __init__(self, env: gym.Env, p: float, seed: int, capacity: int = 500) -> None:
        super().__init__(env)
        self.p = float(p)
        self.capacity = int(capacity)
        self.rng = np.random.default_rng(seed)
        self.failed: list[tuple[float, float]] = []

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Reset, sometimes with a goal failed before."""
        options = dict(options or {})
        if "goal" not in options and self.failed and self.rng.random() < self.p:
            options["goal"] = self.failed[int(self.rng.integers(len(self.failed)))]
        return self.env.reset(seed=seed, options=options)

    def step(self, action):
        """Step; at an episode's end, update the list of failed goals."""
        obs, reward, terminated, truncated, info = self.env.step(action)
        if terminated or truncated:
            goal = (float(info["goal"][0]), float(info["goal"][1]))
            if info["is_success"]:
                if goal in self.failed:
                    self.failed.remove(goal)
            elif goal not in self.failed:
                self.failed.append(goal)
                if len(self.failed) > self.capacity:
                    self.failed.pop(0)
        return obs, reward, terminated, truncated, info


class MirroredReplayBuffer(ReplayBuffer):
    """Replay buffer that also stores every transition mirrored in the x axis.

    The physics is symmetric under y -> -y: curvatures, curvature rates and the goal's
    and obstacle's y change sign, left and right turns swap (actions 0 <-> 4, 1 <-> 5),
    and distances, rewards and episode ends stay. Without obstacles a mirrored
    transition is one of the same task, so each transition teaches both sides and the
    rare goals (loops near the base) are seen twice as often. With obstacles it is a
    true transition of the mirrored scene, which the agent tells apart by the obstacle
    centre in its observation (x_o, y_o). ``buffer_size`` counts both copies.
    """

    OBS_SIGN = np.array([1, -1, 1, -1, 1, -1, 1, -1, 1], dtype=np.float32)
    """[s, kappa, ds, dkappa, x_g, y_g, x_o, y_o, d] under y -> -y."""
    ACTION = np.array([4, 5, 2, 3, 0, 1])
    """The mirror of each action of the paper's table."""

    def add(self, obs, next_obs, action, reward, done, infos) -> None:  # noqa: D102
        super().add(obs, next_obs, action, reward, done, infos)
        super().add(
            obs * self.OBS_SIGN,
            next_obs * self.OBS_SIGN,
            self.ACTION[np.asarray(action)],
            reward,
            done,
            infos,
        )


class ScaleReward(gym.Wrapper):
    """Training only: the reward as ``scale * r_goal + distance_scale * r_distance``.

    The terms are the env's ``info["reward_goal"]`` and ``info["reward_distance"]``
    (they sum to the paper's reward); with equal scales this is the paper's reward times
    ``scale``. With ``potential=True`` the distance term is replaced by potential-based
    shaping on the tip-goal distance d (Ng, Harada and Russell 1999): ``distance_scale *
    (d - gamma * d')`` per step, with ``d' = 0`` once the goal is reached. It sums along
    any path to the difference of the potentials, so it does not change which policy is
    optimal for the success reward, which is then the fewest steps (the planner's); the
    paper's term instead charges every step by its distance, so a loop that swings away
    from the goal before it comes back costs more than stalling near it. Evaluation
    always uses the paper's reward.
    """

    def __init__(
        self,
        env: gym.Env,
        scale: float,
        distance_scale: float | None = None,
        potential: bool = False,
        gamma: float = 0.99,
    ) -> None:
        super().__init__(env)
        self.scale = float(scale)
        self.distance_scale = self.scale if distance_scale is None else float(distance_scale)
        self.potential = bool(potential)
        self.gamma = float(gamma)
        self._d = 0.0

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Reset; remember the starting distance for the potential."""
        obs, info = self.env.reset(seed=seed, options=options)
        self._d = float(info["distance"])
        return obs, info

    def step(self, action):
        """Step, rescaling the reward terms."""
        obs, _, terminated, truncated, info = self.env.step(action)
        if self.potential:
            d = 0.0 if terminated else float(info["distance"])
            shaping = self._d - self.gamma * d
            self._d = float(info["distance"])
        else:
            shaping = info["reward_distance"]
        reward = self.scale * info["reward_goal"] + self.distance_scale * shaping
        return obs, reward, terminated, truncated, info


# --- schedules -------------------------------------------------------------------------
class EpisodeEpsilon:
    """A picklable exploration schedule whose value the callback sets."""

    def __init__(self, value: float) -> None:
        self.value = value

    def __call__(self, progress_remaining: float) -> float:
        """The current epsilon (SB3 schedule signature)."""
        return self.value


class EpisodeSchedule(BaseCallback):
    """Episode-based schedules: epsilon per episode, learning after N episodes.

    Args:
        learning_starts_episodes: Gradient updates begin after this many episodes.
        initial, final: Epsilon bounds.
        per_episode: Epsilon decrement per finished episode (the paper: 0.05), or None.
        fraction: Linear decay over this fraction of ``total`` steps instead, or None.
        total: Total timesteps (for ``fraction``).
    """

    def __init__(
        self,
        learning_starts_episodes: int,
        initial: float,
        final: float,
        per_episode: float | None = None,
        fraction: float | None = None,
        total: int = 1,
    ) -> None:
        super().__init__()
        self.n_start = learning_starts_episodes
        self.initial, self.final = initial, final
        self.per_episode, self.fraction, self.total = per_episode, fraction, total
        self.episodes = 0
        self._start_steps = 0

    def _on_training_start(self) -> None:
        self.schedule = EpisodeEpsilon(self.initial)
        self.model.exploration_schedule = self.schedule
        self._start_steps = self.model.num_timesteps
        if self.episodes < self.n_start:
            self.model.learning_starts = 2**62  # set when enough episodes are in
        self._update()

    def _update(self) -> None:
        if self.per_episode is not None:
            eps = self.initial - self.per_episode * self.episodes
        else:
            done = self.model.num_timesteps / max(1.0, self.fraction * self.total)
            eps = self.initial + (self.final - self.initial) * min(1.0, done)
        self.schedule.value = max(self.final, eps)
        self.model.exploration_rate = self.schedule.value

    def _on_step(self) -> bool:
        finished = int(np.sum(self.locals["dones"]))
        if finished:
            self.episodes += finished
            if self.episodes >= self.n_start and self.model.learning_starts > 2**61:
                self.model.learning_starts = self.model.num_timesteps
        self._update()
        self.logger.record("rollout/episodes", self.episodes)
        return True


class GoalSetEval(BaseCallback):
    """Every ``freq`` steps, run the greedy policy on a fixed goal set; keep the best model.

    Best = highest success rate, then fewest mean steps. Rows go to ``eval.csv``.
    """

    def __init__(
        self, config: NavConfig, goals: np.ndarray, freq: int, max_steps: int, out: Path, seed: int
    ) -> None:
        super().__init__()
        self.config, self.goals, self.freq, self.max_steps = config, goals, freq, max_steps
        self.out, self.seed = out, seed
        self.best: tuple[float, float] = (-1.0, 0.0)
        self._next = freq

    def _on_training_start(self) -> None:
        self.env = VineNavEnv.from_config(self.config)
        self._next = (self.model.num_timesteps // self.freq + 1) * self.freq

    def _on_step(self) -> bool:
        if self.model.num_timesteps < self._next:
            return True
        self._next += self.freq
        self.evaluate()
        return True

    def evaluate(self) -> dict[str, float]:
        """Evaluate the current model; save it if it is the best so far."""
        model = self.model

        def act(obs: np.ndarray, env: VineNavEnv) -> int:
            return int(model.predict(obs, deterministic=True)[0])

        eps = [
            run_episode(self.env, act, g, self.seed + i, self.max_steps)
            for i, g in enumerate(self.goals)
        ]
        rate = float(np.mean([e["success"] for e in eps]))
        steps = float(np.mean([e["steps"] for e in eps]))
        row = {
            "timesteps": model.num_timesteps,
            "success_rate": rate,
            "mean_steps": steps,
            "mean_return": float(np.mean([e["return"] for e in eps])),
        }
        self.logger.record("eval/success_rate", rate)
        self.logger.record("eval/mean_steps", steps)
        path = self.out / "eval.csv"
        new = not path.exists()
        with path.open("a", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(row))
            if new:
                w.writeheader()
            w.writerow(row)
        if (rate, -steps) > self.best:
            self.best = (rate, -steps)
            model.save(self.out / "best_model.zip")
        return row


class Checkpoints(BaseCallback):
    """Save the model and its replay buffer every ``freq`` steps (``--resume`` reads them)."""

    def __init__(self, out: Path, freq: int) -> None:
        super().__init__()
        self.dir, self.freq = out / "checkpoints", freq
        self._next = freq

    def _on_training_start(self) -> None:
        self._next = (self.model.num_timesteps // self.freq + 1) * self.freq

    def _on_step(self) -> bool:
        if self.model.num_timesteps >= self._next:
            self._next += self.freq
            self.save()
        return True

    def save(self) -> None:
        """Write ``latest.zip`` and ``latest_replay.pkl``."""
        self.dir.mkdir(parents=True, exist_ok=True)
        self.model.save(self.dir / "latest.zip")
        self.model.save_replay_buffer(self.dir / "latest_replay.pkl")


# --- training --------------------------------------------------------------------------
def env_config(preset: dict[str, Any], backend: str | None = None) -> NavConfig:
    """The training task of a preset."""
    spec = SCENARIOS[preset["scenario"]]
    env = dict(preset["env"])
    if backend is not None:
        env["backend"] = backend
    return NavConfig(goal=spec["goal"], obstacles=spec["obstacles"], **env)


def _make_env(
    config: NavConfig,
    max_steps: int,
    reward_scale: float,
    seed: int,
    monitor: str | None,
    near_base: float,
    distance_reward_scale: float,
    failed_goals: float = 0.0,
    potential: bool = False,
    gamma: float = 0.99,
    hard_goals: tuple[float, NDArray] | None = None,
):
    def thunk() -> gym.Env:
        env = VineNavEnv.from_config(config)
        if near_base > 0.0 and config.goal is None:
            env = NearBaseGoals(env, near_base, seed)
        if hard_goals is not None:  # only passed for sampled goals
            env = HardGoals(env, hard_goals[0], hard_goals[1], seed + 2)
        env = TimeLimit(env, max_episode_steps=max_steps)
        if failed_goals > 0.0 and config.goal is None:
            env = FailedGoalReplay(env, failed_goals, seed + 1)
        env = Monitor(env, monitor, info_keywords=("is_success",))
        if reward_scale != 1.0 or distance_reward_scale != reward_scale or potential:
            env = ScaleReward(env, reward_scale, distance_reward_scale, potential, gamma)
        env.reset(seed=seed)
        env.action_space.seed(seed)
        return env

    return thunk


def train(
    preset: str | dict[str, Any],
    out: str | Path | None = None,
    timesteps: int | None = None,
    n_envs: int | None = None,
    seed: int | None = None,
    backend: str | None = None,
    learning_rate: float | None = None,
    resume: bool = False,
    progress: bool = True,
) -> dict[str, Any]:
    """Train a DQN agent from a preset; returns a summary (paths, steps, seconds).

    Args:
        preset: Preset name, YAML path, or a preset mapping.
        out: Output directory (default ``runs/<preset name>``).
        timesteps: Override the preset's budget (environment steps).
        n_envs: Override the number of parallel environments.
        seed: Override the preset's seed (reaches numpy, torch and the envs).
        backend: Override the training backend (``mujoco`` or ``analytic``).
        learning_rate: Override the learning rate.
        resume: Continue from ``out/checkpoints/latest.zip`` and its replay buffer.
        progress: Show SB3's progress bar.
    """
    p = load_preset(preset) if isinstance(preset, str) else check_preset(dict(preset))
    p = json.loads(json.dumps(p))  # a private copy
    for key, value in (("timesteps", timesteps), ("n_envs", n_envs), ("seed", seed)):
        if value is not None:
            if isinstance(value, bool) or not isinstance(value, int) or value < (key != "seed"):
                raise ValueError(f"{key} must be an integer >= {int(key != 'seed')}, got {value!r}")
            p[key] = value
    if learning_rate is not None:
        if not (isinstance(learning_rate, (int, float)) and 0 < learning_rate < 10):
            raise ValueError(f"learning_rate must be in (0, 10), got {learning_rate!r}")
        p["dqn"]["learning_rate"] = float(learning_rate)
    config = env_config(p, backend)
    p["env"]["backend"] = config.backend
    out = Path(out) if out is not None else Path("runs") / p.get("name", "run")
    out.mkdir(parents=True, exist_ok=True)
    ckpt = out / "checkpoints" / "latest.zip"
    if resume and not ckpt.is_file():
        raise ValueError(f"resume: no checkpoint at {str(ckpt)!r}")
    if not resume:
        for stale in [out / "eval.csv", out / "progress.csv", *out.glob("*monitor.csv")]:
            stale.unlink(missing_ok=True)
    s = int(p["seed"])
    set_random_seed(s)
    torch.manual_seed(s)
    n = int(p["n_envs"])
    hard = None
    if p["hard_goals"] > 0.0 and config.goal is None:
        pool = hard_goal_pool(config, int(p["hard_goal_steps"]), seed=s)
        hard = (float(p["hard_goals"]), pool)
    thunks = [
        _make_env(
            config,
            p["max_episode_steps"],
            p["reward_scale"],
            s + 1000 * k,
            str(out / (f"env{k}.monitor.csv" if n > 1 else "monitor.csv")),
            float(p["near_base_goals"]),
            float(p["distance_reward_scale"]),
            float(p["failed_goal_replay"]),
            p["distance_reward"] == "potential",
            float(p["dqn"].get("gamma", 0.99)),
            hard,
        )
        for k in range(n)
    ]
    venv = DummyVecEnv(thunks) if n == 1 else SubprocVecEnv(thunks)
    kwargs = dict(p["dqn"])
    lr = kwargs.get("learning_rate", 1e-4)
    if isinstance(lr, list):  # [initial, final]: linear over the run
        kwargs["learning_rate"] = LinearSchedule(float(lr[0]), float(lr[1]), 1.0)
    kwargs["learning_starts"] = 0
    if p["mirror_transitions"]:
        kwargs["replay_buffer_class"] = MirroredReplayBuffer
    kwargs.setdefault("train_freq", 4)
    if resume:
        model = DQN.load(ckpt, env=venv, device="cpu")
        model.load_replay_buffer(out / "checkpoints" / "latest_replay.pkl")
    else:
        model = DQN(
            "MlpPolicy",
            venv,
            seed=s,
            device="cpu",
            policy_kwargs={
                "net_arch": list(p["net_arch"]),
                "features_extractor_class": ObservationFeatures,
                "features_extractor_kwargs": {"features": p["features"]},
            },
            verbose=0,
            **kwargs,
        )
        if p["init_model"] is not None:  # fine-tuning: start from a trained agent's weights
            source = DQN.load(p["init_model"], device="cpu")
            model.policy.load_state_dict(source.policy.state_dict())
    model.set_logger(configure(str(out), ["csv", "tensorboard"]))
    ex = p["exploration"]
    sched = EpisodeSchedule(
        p["learning_starts_episodes"],
        float(ex["initial"]),
        float(ex["final"]),
        per_episode=ex.get("per_episode"),
        fraction=ex.get("fraction"),
        total=int(p["timesteps"]),
    )
    eval_cfg = replace(config, goal_change_prob=0.0)
    if eval_cfg.goal is not None:
        goals = np.array([eval_cfg.goal])
    else:
        goals = sample_goals(
            eval_cfg, int(p["eval"]["episodes"]), 12345, p["eval"]["reachable_goals"]
        )
    evalcb = GoalSetEval(
        eval_cfg, goals, int(p["eval"]["freq"]), int(p["eval"]["max_steps"]), out, 12345
    )
    ckcb = Checkpoints(out, int(p["eval"]["freq"]))
    callbacks = [sched, evalcb, ckcb]
    p["command"] = {"resume": resume, "out": str(out)}
    (out / "config.json").write_text(json.dumps(p, indent=2))
    start = time.perf_counter()
    remaining = int(p["timesteps"]) - (model.num_timesteps if resume else 0)
    model.learn(
        total_timesteps=max(0, remaining),
        callback=CallbackList(callbacks),
        progress_bar=progress,
        reset_num_timesteps=not resume,
    )
    seconds = time.perf_counter() - start
    evalcb.evaluate()
    model.save(out / "final_model.zip")
    ckcb.save()
    venv.close()
    summary = {
        "out": str(out),
        "preset": p.get("name"),
        "backend": config.backend,
        "timesteps": int(model.num_timesteps),
        "episodes": sched.episodes,
        "train_seconds": seconds,
        "steps_per_s": (model.num_timesteps if not resume else remaining) / max(seconds, 1e-9),
        "best_eval": {"success_rate": evalcb.best[0], "mean_steps": -evalcb.best[1]},
        "best_model": str(out / "best_model.zip"),
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary
