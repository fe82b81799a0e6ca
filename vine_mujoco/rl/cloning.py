"""Behaviour cloning of the planner's labels into an SB3 DQN zip.

A :class:`CloneSpec` names the observation the policy sees and how it is trained.
:func:`observe_labels` computes the observations of a :class:`~vine_mujoco.rl.labels.LabelSet`
(each state loaded once, observed toward each of its labels' goals, bit for bit what the
env returns there); :func:`new_model` builds an untrained DQN whose Q-network is the
policy; :func:`fit` trains that network by cross-entropy on the planner's action (its
Q-values are the logits, so ``predict(deterministic=True)``, the argmax, is the
classifier's answer), with the mirror image of every label (y -> -y,
:func:`~vine_mujoco.rl.buffers.mirror_observations`) when ``spec.mirror``. The saved zip
is an ordinary DQN agent: ``evaluate --model``, ``render`` and ``--model`` rebuild its
env from its observation space (:func:`~vine_mujoco.rl.agents.agent_env_options`).

Reproducible: :func:`new_model` and :func:`fit` draw from ``spec.seed`` alone (torch's
generator, the batches' order), so one spec, one set of labels and one torch build give
the same network.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
from numpy.typing import NDArray
from stable_baselines3 import DQN
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

from vine_mujoco.config.checks import check_int_at_least
from vine_mujoco.config.clone import CLONE_FEATURES, CLONE_OBSERVATIONS
from vine_mujoco.config.outputs import atomic_path, check_output_file
from vine_mujoco.config.task import NavConfig
from vine_mujoco.envs.make import make_env
from vine_mujoco.rl.buffers import MIRROR_ACTION, mirror_observations
from vine_mujoco.rl.features import ObservationFeatures
from vine_mujoco.rl.labels import LabelSet
from vine_mujoco.rl.set_features import ObstacleSetFeatures


@dataclass(frozen=True)
class CloneSpec:
    """What a clone sees and how it is trained.

    Attributes:
        observation: One of :data:`CLONE_OBSERVATIONS`.
        slots: ``NavConfig.surfaces`` of ``surfaces``/``obstacles`` (1..16; None: the
            default 4 for ``surfaces``, 8 for ``obstacles``, the most zones of the test
            distribution); refused with ``scene``.
        net_arch: Hidden layers of the Q-network's MLP (each >= 1).
        width: Units of the obstacle encoder (``obstacles`` only, >= 1).
        features: The paper's entries' derived inputs
            (:class:`~vine_mujoco.rl.features.ObservationFeatures`): ``arc``, ``steps``
            (``arc`` and the goal arc counted in steps of the task's ``dt``) or ``lattice``
            (``steps`` and each action's free-space lattice moves to the goal).
        epochs: Passes over the labels (>= 1).
        batch_size: Labels per gradient step (>= 1).
        learning_rate: Adam's step size (> 0), decayed by a cosine to 0 over the run.
        mirror: Train on each label's mirror image too.
        seed: Seed of the initial weights and the batches' order (>= 0).
    """

    observation: str = "scene"
    slots: int | None = None
    net_arch: tuple[int, ...] = (256, 256)
    width: int = 64
    features: str = "arc"
    epochs: int = 10
    batch_size: int = 1024
    learning_rate: float = 1e-3
    mirror: bool = True
    seed: int = 0

    def __post_init__(self) -> None:
        if self.observation not in CLONE_OBSERVATIONS:
            raise ValueError(
                f"observation must be one of {CLONE_OBSERVATIONS}, got {self.observation!r}"
            )
        if self.slots is not None:
            if self.observation == "scene":
                raise ValueError("slots is a parameter of observation surfaces or obstacles")
            if int(self.slots) != self.slots or not 1 <= self.slots <= 16:
                raise ValueError(f"slots must be an integer in 1..16, got {self.slots!r}")
        if self.features not in CLONE_FEATURES:
            raise ValueError(f"features must be one of {CLONE_FEATURES}, got {self.features!r}")
        if not self.net_arch or any(int(u) != u or u < 1 for u in self.net_arch):
            raise ValueError(f"net_arch must be integers >= 1, got {self.net_arch!r}")
        for name in ("width", "epochs", "batch_size"):
            check_int_at_least(name, getattr(self, name), 1)
        lr = float(self.learning_rate)
        if not math.isfinite(lr) or lr <= 0:
            raise ValueError(f"learning_rate must be > 0, got {self.learning_rate!r}")
        check_int_at_least("seed", self.seed, 0)

    @property
    def task(self) -> NavConfig:
        """The observation's task (the default one otherwise)."""
        if self.observation == "scene":
            return NavConfig(observation="scene")
        slots = self.slots or (4 if self.observation == "surfaces" else 8)
        return NavConfig(observation=self.observation, surfaces=slots)


def observe_labels(
    labels: LabelSet,
    tasks: Sequence[NavConfig],
    indices: NDArray[np.int64] | None = None,
) -> list[NDArray[np.float32]]:
    """The observation of each label in each of ``tasks``: one (len(indices), D) array each.

    Each state is loaded once in an env of its scene and observed toward each of its
    labels' goals (:meth:`~vine_mujoco.envs.hooks.PlannerHooks.observe_toward`): bit for
    bit :func:`~vine_mujoco.rl.labels.label_observations` of each task.

    Raises:
        ValueError: For no task, a goal-conditioned task, or an index out of range.
    """
    if not tasks or any(t.observation == "goal" for t in tasks):
        raise ValueError("tasks: give at least one task with a vector observation")
    idx = np.arange(labels.n_labels) if indices is None else np.asarray(indices, dtype=np.int64)
    if idx.size and (idx.min() < 0 or idx.max() >= labels.n_labels):
        raise ValueError(f"indices must lie in [0, {labels.n_labels}), the set's labels")
    out = [None] * len(tasks)
    state_of = labels.label_state[idx]
    scene_of = labels.state_scene[state_of]
    for scene in np.unique(scene_of):
        env = make_env(NavConfig(obstacles=labels.obstacles(int(scene))))
        mine = np.flatnonzero(scene_of == scene)
        g0 = tuple(labels.goal[idx[mine[0]]].tolist())
        env.reset(seed=0, options={"goal": g0})
        order = mine[np.argsort(state_of[mine], kind="stable")]
        last = -1
        for j in order:
            if state_of[j] != last:
                last = int(state_of[j])
                env.load_state(labels.state(last))
            goal = labels.goal[idx[j]]
            for k, task in enumerate(tasks):
                obs = env.observe_toward(goal, task)
                if out[k] is None:
                    out[k] = np.zeros((len(idx), obs.shape[0]), dtype=np.float32)
                out[k][j] = obs
        env.close()
    return [o if o is not None else np.zeros((0, 0), np.float32) for o in out]


def switch_labels(labels: LabelSet) -> NDArray[np.bool_]:
    """Per label, whether its action differs from the action that led to its state.

    The reset's labels are not switches. These few labels (about 2.5% of a distill
    set) decide a clone's closed-loop success: weight them up in :func:`fit`.
    """
    prev = labels.state_action[labels.label_state]
    return (labels.action != prev) & (prev >= 0)


def new_model(spec: CloneSpec) -> DQN:
    """An untrained DQN of ``spec``'s observation and network, its weights from ``spec.seed``.

    Scene-free observations' entries are scaled by
    :class:`~vine_mujoco.rl.features.ObservationFeatures` (``spec.features``); ``obstacles``
    is read by :class:`~vine_mujoco.rl.set_features.ObstacleSetFeatures`.
    """
    env = make_env(spec.task)
    kwargs: dict = {"features": spec.features}
    if spec.features in ("steps", "lattice"):
        kwargs["dt"] = spec.task.dt
    if spec.features == "lattice":
        kwargs["d_max"] = spec.task.d_max
    if spec.observation == "obstacles":
        extractor, kwargs = ObstacleSetFeatures, {**kwargs, "width": spec.width}
    else:
        extractor = ObservationFeatures
    model = classifier_dqn(env, extractor, kwargs, spec.net_arch, spec.seed)
    env.close()
    return model


def classifier_dqn(
    env: gym.Env,
    extractor: type[BaseFeaturesExtractor],
    extractor_kwargs: dict,
    net_arch: Sequence[int],
    seed: int,
) -> DQN:
    """An untrained DQN of ``env``'s spaces whose Q-network is a classifier to be fitted.

    No replay buffer to speak of and no exploration: :func:`fit_q_net` trains its
    Q-network, whose argmax is the action; the weights draw from ``seed``.
    """
    return DQN(
        "MlpPolicy",
        env,
        policy_kwargs={
            "features_extractor_class": extractor,
            "features_extractor_kwargs": extractor_kwargs,
            "net_arch": list(net_arch),
        },
        buffer_size=1,
        learning_starts=0,
        exploration_initial_eps=0.0,
        exploration_final_eps=0.0,
        seed=seed,
        device="cpu",
    )


def mirrored(
    obs: NDArray[np.float32], actions: NDArray[np.int64], kind: str
) -> tuple[NDArray[np.float32], NDArray[np.int64]]:
    """``obs`` and ``actions`` followed by their mirror images (y -> -y)."""
    obs_m = mirror_observations(obs, kind)
    return np.concatenate([obs, obs_m]), np.concatenate([actions, MIRROR_ACTION[actions]])


def check_weights(weights: NDArray[np.floating] | None, n: int) -> NDArray[np.float64]:
    """``n`` label weights as floats (all 1 for None).

    Raises:
        ValueError: Unless ``n`` finite non-negative numbers, not all 0.
    """
    w = np.ones(n) if weights is None else np.asarray(weights, dtype=float)
    if w.shape != (n,) or not np.all(np.isfinite(w)) or w.min() < 0 or w.sum() <= 0:
        raise ValueError("weights: give N finite non-negative weights, not all 0")
    return w


def fit(
    model: DQN,
    obs: NDArray[np.float32],
    actions: NDArray[np.int64],
    spec: CloneSpec,
    weights: NDArray[np.float64] | None = None,
    progress: bool = False,
    sets: NDArray[np.bool_] | None = None,
) -> list[dict[str, float]]:
    """Train ``model``'s Q-network by (weighted) cross-entropy on ``actions``; in place.

    With ``sets`` the loss is the set-valued likelihood ``-log sum_{a in set} p(a | obs)``
    (:mod:`~vine_mujoco.rl.ties`: any optimal action is right) instead.

    Args:
        model: From :func:`new_model` (or a saved clone, to continue).
        obs: (N, D) observations of ``spec``'s task.
        actions: (N,) the planner's actions (0..5).
        spec: Epochs, batch size, learning rate, mirror and seed.
        weights: (N,) non-negative weight of each label (default 1); a mirror image
            takes its label's weight.
        progress: Print a line per epoch (stderr).
        sets: (N, 6) the optimal actions of each label, each holding its ``actions``
            entry (a mirror image takes the mirrored set).

    Returns:
        Per epoch: ``loss`` (weighted mean cross-entropy, or set likelihood) and
        ``accuracy`` (share of labels whose argmax is the planner's action, or lies in the
        set; mirrors included).

    Raises:
        ValueError: For mismatched shapes, an action out of 0..5, a bad weight, or a set
            without its label's action.
    """
    obs = np.asarray(obs, dtype=np.float32)
    actions = np.asarray(actions, dtype=np.int64)
    if obs.ndim != 2 or actions.shape != (obs.shape[0],) or obs.shape[0] == 0:
        raise ValueError(f"obs and actions: give (N, D) and (N,), got {obs.shape}, {actions.shape}")
    if obs.shape[1] != model.observation_space.shape[0]:
        raise ValueError(
            f"obs: the model observes {model.observation_space.shape[0]} entries, "
            f"got {obs.shape[1]}"
        )
    if actions.min() < 0 or actions.max() > 5:
        raise ValueError("actions must lie in 0..5")
    w = check_weights(weights, len(actions))
    if sets is not None:
        sets = np.asarray(sets, dtype=bool)
        if sets.shape != (len(actions), 6) or not sets[np.arange(len(actions)), actions].all():
            raise ValueError("sets: give (N, 6) masks, each holding its label's action")
    if spec.mirror:
        obs, actions = mirrored(obs, actions, spec.observation)
        w = np.concatenate([w, w])
        if sets is not None:
            sets = np.concatenate([sets, sets[:, MIRROR_ACTION]])
    return fit_q_net(
        model,
        torch.as_tensor(obs),
        torch.as_tensor(actions),
        None if sets is None else torch.as_tensor(sets),
        torch.as_tensor(w / w.mean(), dtype=torch.float32),
        spec.epochs,
        spec.batch_size,
        spec.learning_rate,
        spec.seed,
        progress,
    )


def fit_q_net(
    model: DQN,
    x: torch.Tensor,
    y: torch.Tensor | None,
    m: torch.Tensor | None,
    wt: torch.Tensor | None,
    epochs: int,
    batch_size: int,
    learning_rate: float,
    seed: int,
    progress: bool = False,
) -> list[dict[str, float]]:
    """Train ``model``'s Q-network as a classifier of its logits; in place.

    The loss is the cross-entropy on the actions ``y`` (N,), or with masks ``m`` (N, A)
    the set-valued likelihood ``-log sum_{a in set} p(a | obs)``; each label weighted by
    ``wt`` (N,; None: 1). Adam at ``learning_rate``, cosine-decayed to 0 over the fit, the
    batches' order from ``seed``; the target network gets the weights at the end.

    Returns:
        Per epoch ``loss`` (weighted mean) and ``accuracy`` (share of labels whose argmax
        is the action, or lies in the set).
    """
    net = model.q_net
    net.train()
    opt = torch.optim.Adam(net.parameters(), lr=learning_rate)
    n = len(x)
    steps = epochs * math.ceil(n / batch_size)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=steps)
    gen = torch.Generator().manual_seed(seed)
    history = []
    for epoch in range(epochs):
        perm = torch.randperm(n, generator=gen)
        total, hits = 0.0, 0
        for start in range(0, n, batch_size):
            b = perm[start : start + batch_size]
            logits = net(x[b])
            if m is None:
                loss_each = torch.nn.functional.cross_entropy(logits, y[b], reduction="none")
            else:
                logp = torch.log_softmax(logits, dim=1)
                inside = logp.masked_fill(~m[b], -torch.inf)
                loss_each = -(torch.logsumexp(inside, dim=1))
            weighted = loss_each if wt is None else loss_each * wt[b]
            loss = weighted.mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            total += float(weighted.detach().sum())
            best = logits.detach().argmax(dim=1)
            if m is None:
                hits += int((best == y[b]).sum())
            else:
                hits += int(m[b].gather(1, best[:, None]).sum())
        history.append({"epoch": epoch + 1, "loss": total / n, "accuracy": hits / n})
        if progress:
            line = f"epoch {epoch + 1}: loss {total / n:.4f}, accuracy {hits / n:.4f}"
            print(line, file=sys.stderr, flush=True)
    net.eval()
    model.q_net_target.load_state_dict(net.state_dict())
    return history


def save_model(model: DQN, path: str | Path, overwrite: bool = False) -> Path:
    """Save ``model`` as a zip at ``path``, written atomically; an existing file is refused.

    Raises:
        ValueError: For a path that is not a ``.zip``, a folder, or an existing file
            (unless ``overwrite``).
    """
    path = check_output_file(path, "model", (".zip",))
    if path.exists() and not overwrite:
        raise ValueError(f"model: {str(path)!r} exists (give overwrite to replace it)")
    with atomic_path(path, "model") as tmp:
        model.save(str(tmp))
    return path


__all__ = [
    "CLONE_FEATURES",
    "CLONE_OBSERVATIONS",
    "CloneSpec",
    "check_weights",
    "classifier_dqn",
    "fit",
    "fit_q_net",
    "mirrored",
    "new_model",
    "observe_labels",
    "save_model",
    "switch_labels",
]
