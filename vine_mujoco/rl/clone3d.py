"""Behaviour cloning of the 3D planner (:class:`~vine_mujoco.rl.expert3d.Expert3D`) + DAgger.

The pieces of a 3D clone's training (:mod:`vine_mujoco.rl.train3d` runs them):
:func:`new_model3d` builds an untrained SB3 DQN whose Q-network (on
:class:`~vine_mujoco.rl.features3d.Arc3DFeatures`) is the policy; :func:`collect` runs
episodes in VineNav3D (the expert's own, or the clone's: DAgger) and labels every lattice
state visited with the expert's optimal action set; :func:`fit3d` trains the network by
the set-valued likelihood ``-log sum_{a in set} p(a | obs)`` (any optimal action is
right), with the labels' mirror images (:func:`mirror3d`); :func:`score` measures a
clone on goals beside the planner's fewest steps. The saved zip is an ordinary DQN agent
(``evaluate --model``, ``render --3d --policy``). Reproducible: weights, batches and
expert mixing draw from the seeds given alone.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from numpy.typing import NDArray
from stable_baselines3 import DQN

from vine_mujoco.config.clone3d import Clone3DConfig
from vine_mujoco.config.task3d import Nav3DConfig, scenario3d
from vine_mujoco.envs.nav3d import VineNav3DEnv
from vine_mujoco.envs.spaces3d import N_COARSE3D
from vine_mujoco.rl.agents import (
    agent_path,
    legacy_module_paths,
    shipped_agent_name,
    shipped_agents,
)
from vine_mujoco.rl.cloning import classifier_dqn, fit_q_net
from vine_mujoco.rl.expert3d import N_ACTIONS3D, Expert3D
from vine_mujoco.rl.features3d import Arc3DFeatures

_AXIS_ENTRIES = {"y": (1, 4, 7, 10, 13), "z": (2, 5, 8, 11, 14)}
"""Observation entries that change sign in each mirror image (k, its rate, goal - tip,
tip, tangent); each surface's direction entry of that axis too."""


def task3d(cfg: Clone3DConfig) -> Nav3DConfig:
    """The training env's task: the scenario's obstacles and goal ranges, discrete actions."""
    sc = scenario3d(cfg.scenario)
    return Nav3DConfig(
        obstacles=sc.obstacles,
        goal_x_range=sc.goal_x_range,
        goal_y_range=sc.goal_y_range,
        goal_z_range=sc.goal_z_range,
        action_space="discrete",
    )


def new_model3d(cfg: Clone3DConfig) -> DQN:
    """A DQN of the scenario's spaces: its weights from ``cfg.seed``, or ``cfg.init``'s.

    Raises:
        ValueError: For an ``init`` that names no agent, or one whose network differs
            (not a 3D clone of ``cfg.net_arch``).
    """
    c = task3d(cfg)
    env = VineNav3DEnv(obstacles=c.obstacles, action_space="discrete")
    kwargs = {"growth_step": c.growth_rate * c.dt, "steer_step": c.curvature_rate * c.dt}
    model = classifier_dqn(env, Arc3DFeatures, kwargs, cfg.net_arch, cfg.seed)
    env.close()
    if cfg.init:
        _load_init(model, cfg.init, cfg.net_arch)
    return model


def _load_init(model: DQN, init: str, net_arch: tuple[int, ...]) -> None:
    """Copy the Q-network of the 3D agent ``init`` into ``model`` (of ``net_arch``; in place)."""
    shipped3d = ", ".join(a for a in shipped_agents() if a.startswith("3d-"))
    path = Path(init)
    if not path.is_file():
        name = shipped_agent_name(init)
        if name is None:
            raise ValueError(
                f"init: {init!r} is no file (relative paths: to the current folder) and names "
                f"no shipped 3D agent ({shipped3d})"
            )
        if not name.startswith("3d-"):
            raise ValueError(
                f"init: {init!r} is a planar shipped agent; init takes a 3D one ({shipped3d})"
            )
        path = agent_path(name)
    try:
        with legacy_module_paths():
            other = DQN.load(str(path), device="cpu")
        weights = other.q_net.state_dict()
        model.q_net.load_state_dict(weights)
    except (RuntimeError, ValueError, KeyError, AttributeError, OSError, ImportError):
        raise ValueError(
            f"init: {init!r} is no 3D clone of this preset's network (a DQN zip of VineNav3D "
            f"with net_arch {list(net_arch)})"
        ) from None
    model.q_net_target.load_state_dict(weights)


def mirror_action3d(axis: str) -> NDArray[np.int64]:
    """The action (26,) each action becomes in the mirror image of ``axis`` (``y``, ``z``).

    The mirror in ``y`` turns k1's steering around (unit: ``i -> 2 - i``; fine: +0.5 k1
    <-> -0.5 k1), in ``z`` k2's; growth is kept.
    """
    a = np.arange(N_COARSE3D)
    i, j, g = a // 6, (a // 2) % 3, a % 2
    f = np.arange(N_ACTIONS3D - N_COARSE3D) // 2  # fine: +k1, -k1, +k2, -k2
    if axis == "y":
        i, f = 2 - i, np.where(f < 2, 1 - f, f)
    else:
        j, f = 2 - j, np.where(f >= 2, 5 - f, f)
    fine = N_COARSE3D + 2 * f + np.arange(N_ACTIONS3D - N_COARSE3D) % 2
    return np.concatenate([6 * i + 2 * j + g, fine])


def mirror3d(
    obs: NDArray[np.float32], sets: NDArray[np.bool_], axes: tuple[str, ...]
) -> tuple[NDArray[np.float32], NDArray[np.bool_]]:
    """``obs`` (N, D) and ``sets`` (N, 26) followed by their images in every product of ``axes``.

    Raises:
        ValueError: For an axis other than ``y``, ``z``.
    """
    out_o, out_s = [obs], [sets]
    for axis in axes:
        if axis not in _AXIS_ENTRIES:
            raise ValueError(f"mirror: axis must be 'y' or 'z', got {axis!r}")
        entries = list(_AXIS_ENTRIES[axis])
        offset = 1 if axis == "y" else 2
        entries += list(range(16 + 1 + offset, obs.shape[1], 4))
        perm = mirror_action3d(axis)
        new_o, new_s = [], []
        for o, s in zip(out_o, out_s, strict=True):
            m = o.copy()
            m[:, entries] *= -1
            ms = np.zeros_like(s)
            ms[:, perm] = s
            new_o.append(m)
            new_s.append(ms)
        out_o += new_o
        out_s += new_s
    return np.concatenate(out_o), np.concatenate(out_s)


def q_actor(model: DQN):
    """The clone as a function ``obs -> action`` (the argmax of its Q-network)."""
    net = model.q_net

    def act(obs: NDArray[np.float32]) -> int:
        with torch.no_grad():
            return int(net(torch.as_tensor(obs[None], dtype=torch.float32)).argmax())

    return act


@dataclass
class Episodes:
    """What :func:`collect` gathered: labels and the episodes' outcomes."""

    obs: NDArray[np.float32]
    """Observations (N, D) of the labelled states."""
    sets: NDArray[np.bool_]
    """The expert's optimal actions (N, 26) at each."""
    success: NDArray[np.bool_]
    """Per episode, whether it reached its goal."""
    steps: NDArray[np.int64]
    """Per episode, its steps."""
    planner_steps: NDArray[np.int64]
    """Per episode, the planner's fewest steps to its goal."""
    env_steps: int
    """Environment steps taken in all."""


def collect(
    env: VineNav3DEnv,
    expert: Expert3D,
    goals: NDArray,
    policy=None,
    beta: float = 0.0,
    seed: int = 0,
    max_steps: int = 100,
    label: bool = True,
    desc: str | None = None,
    stop: Callable[[], bool] | None = None,
) -> Episodes:
    """Run one episode per goal the planner reaches; label the lattice states visited.

    Each step takes the expert's (lowest-numbered optimal) action when ``policy`` is None
    or, with probability ``beta``, anyway; else ``policy(obs)``. An episode ends at its
    goal, at ``max_steps``, or where no optimal action is left (a state off the lattice
    is not labelled and, for the expert, ends its episode). Goals the planner does not
    reach are skipped.

    Args:
        env: The env (its backend and obstacles those of ``expert``'s table).
        expert: The labelling expert.
        goals: Goals (G, 3) or one (3,), metres.
        policy: The learner's ``obs -> action``; None: the expert drives.
        beta: Probability that the expert takes a learner's step, in [0, 1].
        seed: Seeds the ``beta`` draws.
        max_steps: Steps per episode at most.
        label: Whether to keep the labelled states.
        desc: A progress bar of that name over the goals (on stderr); None: no bar.
        stop: Asked before every goal; when it returns True, :class:`Stopped` is raised
            and the episodes so far are dropped.
    """
    rng = np.random.default_rng(seed)
    obs_l, set_l, success, steps, plan = [], [], [], [], []
    total = 0
    goals = np.atleast_2d(goals)
    bar = None
    if desc is not None:
        from tqdm import tqdm

        bar = tqdm(total=len(goals), desc=desc, unit="goal", leave=False)
    try:
        for g in goals:
            if stop is not None and stop():
                raise Stopped
            if bar is not None:
                bar.update()
            if not expert.set_goal(g):
                continue
            n, done = _episode(env, expert, g, policy, beta, rng, max_steps, label, obs_l, set_l)
            total += n
            success.append(bool(done))
            steps.append(n)
            plan.append(expert.table.fewest_steps(tuple(float(v) for v in g), max_steps))
    finally:
        if bar is not None:
            bar.close()
    d = env.observation_space.shape[0]
    return Episodes(
        obs=np.array(obs_l, dtype=np.float32).reshape(-1, d),
        sets=np.array(set_l, dtype=bool).reshape(-1, N_ACTIONS3D),
        success=np.array(success, dtype=bool),
        steps=np.array(steps, dtype=np.int64),
        planner_steps=np.array(plan, dtype=np.int64),
        env_steps=total,
    )


class Stopped(Exception):
    """:func:`collect` was asked to stop (its ``stop`` returned True)."""


def _episode(
    env: VineNav3DEnv,
    expert: Expert3D,
    g: NDArray,
    policy: Callable[[NDArray[np.float32]], int] | None,
    beta: float,
    rng: np.random.Generator,
    max_steps: int,
    label: bool,
    obs_l: list,
    set_l: list,
) -> tuple[int, bool]:
    """One episode of :func:`collect` toward ``g``; its steps and whether it reached ``g``.

    Labelled states and their optimal sets are appended to ``obs_l`` and ``set_l``.
    """
    obs, _ = env.reset(seed=0, options={"goal": tuple(float(v) for v in g)})
    done, n = False, 0
    while n < max_steps:
        cell = expert.cell_of(env.length, env.target_curvature)
        mask = None if cell is None else expert.optimal(cell)
        if mask is None and (policy is None or cell is not None):
            break
        if mask is not None and label:
            obs_l.append(obs)
            set_l.append(mask)
        expert_turn = mask is not None and (policy is None or (beta > 0 and rng.random() < beta))
        a = int(np.flatnonzero(mask)[0]) if expert_turn else policy(obs)
        obs, _, done, _, _ = env.step(a)
        n += 1
        if done:
            break
    return n, bool(done)


def score(episodes: Episodes) -> dict[str, float | int | None]:
    """Goals reached among the planner's, and the median step ratio on those reached."""
    n = int(episodes.success.size)
    ok = episodes.success
    ratio = episodes.steps[ok] / np.maximum(episodes.planner_steps[ok], 1)
    return {
        "reachable": n,
        "reached": int(ok.sum()),
        "success_rate_reachable": float(ok.mean()) if n else None,
        "step_ratio_to_planner": float(np.median(ratio)) if ok.any() else None,
    }


def fit3d(
    model: DQN,
    obs: NDArray[np.float32],
    sets: NDArray[np.bool_],
    epochs: int,
    batch_size: int,
    learning_rate: float,
    seed: int,
) -> list[dict[str, float]]:
    """Train ``model``'s Q-network on the labels by the set-valued likelihood; in place.

    Adam at ``learning_rate``, cosine-decayed to 0 over the fit; the batches' order from
    ``seed``. Returns per epoch ``loss`` and ``accuracy`` (share whose argmax is in the set).

    Raises:
        ValueError: For mismatched shapes, no labels, or an empty set.
    """
    if obs.ndim != 2 or sets.shape != (len(obs), N_ACTIONS3D) or not len(obs):
        raise ValueError(
            f"obs and sets: give (N, D) and (N, {N_ACTIONS3D}), got {obs.shape}, {sets.shape}"
        )
    if not sets.any(axis=1).all():
        raise ValueError("sets: every label needs at least one optimal action")
    x, m = torch.as_tensor(obs), torch.as_tensor(sets)
    return fit_q_net(model, x, None, m, None, epochs, batch_size, learning_rate, seed)


__all__ = [
    "Episodes",
    "Stopped",
    "collect",
    "fit3d",
    "mirror3d",
    "mirror_action3d",
    "new_model3d",
    "q_actor",
    "score",
    "task3d",
]
