"""The lattice planner distilled into a continuous agent's actor (TD3, DDPG, SAC's mean).

The continuous env's box corners and edge midpoints give the six discrete actions' rates
exactly (:data:`CORNERS`, the ``VineNavEnv`` docstring's table), so an optimal action set
of the planner is a set of points of the box. :func:`fit_actor` trains a loaded
continuous agent's deterministic actor toward the nearest of them: the loss of a label is
``min_{a in set} |mu(obs) - corner(a)|^2`` (any optimal action is right), over the labels
and their mirror images (y -> -y). The critic is left as it was; the target actor gets
the new weights. :func:`corner_policy` reads the actor as the discrete action nearest its
output, as DAgger drives the lattice with it.

Reproducible: the batches' order draws from the seed alone; the weights start from the
agent given.
"""

from __future__ import annotations

import sys

import numpy as np
import torch
from numpy.typing import NDArray
from stable_baselines3.common.base_class import BaseAlgorithm

from vine_mujoco.config.checks import check_int_at_least
from vine_mujoco.envs.actions import ACTIONS
from vine_mujoco.rl.buffers import MIRROR_ACTION, mirror_observations
from vine_mujoco.rl.cloning import check_weights

CORNERS = np.array([(steer, 2.0 * grow - 1.0) for steer, grow in ACTIONS], dtype=np.float32)
"""The continuous action (steer, grow) in ``[-1, 1]^2`` of each discrete action: (6, 2)."""


def nearest_corner(actions: NDArray[np.floating]) -> NDArray[np.int64]:
    """The discrete action whose :data:`CORNERS` point lies nearest each action: (N,)."""
    a = np.asarray(actions, dtype=np.float32).reshape(-1, 2)
    return ((a[:, None, :] - CORNERS[None]) ** 2).sum(-1).argmin(1)


def actor_of(model: BaseAlgorithm) -> torch.nn.Module:
    """The deterministic actor of a continuous SB3 agent (TD3/DDPG ``actor``, SAC's mean).

    Raises:
        ValueError: For an agent without one (a DQN).
    """
    actor = getattr(model.policy, "actor", None)
    if actor is None:
        raise ValueError(f"init: a {type(model).__name__} agent has no actor to fit")
    return actor


def corner_policy(model: BaseAlgorithm):
    """``obs -> int``: the discrete action nearest the agent's deterministic action."""

    def act(obs: NDArray[np.float32]) -> int:
        return int(nearest_corner(model.predict(obs, deterministic=True)[0])[0])

    return act


def fit_actor(
    model: BaseAlgorithm,
    obs: NDArray[np.float32],
    sets: NDArray[np.bool_],
    epochs: int,
    learning_rate: float,
    seed: int,
    batch_size: int = 512,
    progress: bool = False,
    weights: NDArray[np.floating] | None = None,
) -> list[dict[str, float]]:
    """Train ``model``'s actor toward the planner's optimal sets (module doc); in place.

    Args:
        model: A continuous agent on the paper's observation (9 entries).
        obs: (N, 9) observations.
        sets: (N, 6) the optimal actions of each label (each set non-empty).
        epochs: Passes over the labels and their mirrors (>= 1).
        learning_rate: Adam's constant step size (> 0).
        seed: The batches' order (>= 0).
        batch_size: Labels per step (>= 1).
        progress: A line per epoch (stderr).
        weights: (N,) non-negative weight of each label (default 1; a mirror image takes
            its label's), normalised to mean 1.

    Returns:
        Per epoch ``loss`` (weighted mean squared distance to the nearest set point) and
        ``accuracy`` (share of labels whose nearest corner lies in the set).

    Raises:
        ValueError: For mismatched shapes, an empty set or a bad number.
    """
    obs = np.asarray(obs, dtype=np.float32)
    sets = np.asarray(sets, dtype=bool)
    if obs.ndim != 2 or obs.shape[0] == 0 or sets.shape != (obs.shape[0], 6):
        raise ValueError(f"obs and sets: give (N, D) and (N, 6), got {obs.shape}, {sets.shape}")
    if not sets.any(axis=1).all():
        raise ValueError("sets: every label needs at least one optimal action")
    for name, value in (("epochs", epochs), ("batch_size", batch_size)):
        check_int_at_least(name, value, 1)
    check_int_at_least("seed", seed, 0)
    if not np.isfinite(learning_rate) or learning_rate <= 0:
        raise ValueError(f"learning_rate must be > 0, got {learning_rate!r}")
    w = check_weights(weights, len(obs))
    actor = actor_of(model)
    wt = torch.as_tensor(np.concatenate([w, w]) / w.mean(), dtype=torch.float32)
    x = torch.as_tensor(np.concatenate([obs, mirror_observations(obs, "paper")]))
    m = torch.as_tensor(np.concatenate([sets, sets[:, MIRROR_ACTION]]))
    corners = torch.as_tensor(CORNERS)
    opt = torch.optim.Adam(actor.parameters(), lr=learning_rate)
    gen = torch.Generator().manual_seed(seed)
    n, history = len(x), []
    actor.train()
    for epoch in range(epochs):
        perm = torch.randperm(n, generator=gen)
        total, hits = 0.0, 0
        for start in range(0, n, batch_size):
            b = perm[start : start + batch_size]
            d = ((actor(x[b])[:, None, :] - corners[None]) ** 2).sum(-1)
            loss = (d.masked_fill(~m[b], torch.inf).min(1).values * wt[b]).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += float(loss.detach()) * len(b)
            hits += int(m[b].gather(1, d.detach().argmin(1, keepdim=True)).sum())
        history.append({"epoch": epoch + 1, "loss": total / n, "accuracy": hits / n})
        if progress:
            print(
                f"epoch {epoch + 1}: loss {total / n:.4f}, accuracy {hits / n:.4f}",
                file=sys.stderr,
                flush=True,
            )
    actor.eval()
    target = getattr(model.policy, "actor_target", None)
    if target is not None:
        target.load_state_dict(actor.state_dict())
    return history


__all__ = ["CORNERS", "actor_of", "corner_policy", "fit_actor", "nearest_corner"]
