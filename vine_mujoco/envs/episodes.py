"""The one episode loop: evaluation, rendering and training's evaluation all use it."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vine_mujoco.envs.nav import VineNavEnv

Policy = Callable[[NDArray, VineNavEnv], "int | NDArray"]
"""A policy maps (observation, env) to an action: an index (discrete) or an array
(``action_space="continuous"``)."""

StepHook = Callable[[VineNavEnv, dict], None]
"""Called after the reset and after every step with the env and that step's ``info``."""

Stepper = Callable[[VineNavEnv, "int | NDArray"], tuple]
"""Steps the env with an action (``env.step`` unless a caller times or logs it)."""


def run_episode(
    env: VineNavEnv,
    policy: Policy,
    goal: NDArray | tuple[float, float] | None,
    seed: int | None,
    max_steps: int,
    on_step: StepHook | None = None,
    step: Stepper | None = None,
    stop: Callable[[VineNavEnv, dict], bool] | None = None,
) -> dict[str, Any]:
    """One episode of ``policy`` to ``goal``, at most ``max_steps`` steps.

    Args:
        env: The env (reset here).
        policy: Maps (observation, env) to an action.
        goal: The episode's goal, or None for the env's own (fixed or sampled).
        seed: The reset's seed (None: not reseeded).
        max_steps: Step limit (the episode also ends when the goal is reached).
        on_step: Called after the reset and after every step (e.g. to render a frame).
        step: Called instead of ``env.step(action)`` (e.g. to time it), returning the same.
        stop: Ends the episode early after a step when it returns True.

    Returns:
        ``goal``, ``success``, ``steps``, ``return``, ``final_distance_m``, ``actions``
        (indices, or ``[steer, grow]`` pairs of a continuous env) and ``distances``
        (the tip-goal distance after the reset and each step).
    """
    options = None if goal is None else {"goal": tuple(float(v) for v in goal)}
    obs, info = env.reset(seed=seed, options=options)
    if on_step is not None:
        on_step(env, info)
    start_goal = info["goal"]
    ret, steps, actions, distances = 0.0, 0, [], [info["distance"]]
    terminated = False
    while steps < max_steps and not terminated:
        a = policy(obs, env)
        if np.ndim(a) == 0:
            a = int(a)
        obs, r, terminated, _, info = env.step(a) if step is None else step(env, a)
        ret += float(r)
        steps += 1
        actions.append(a if type(a) is int else [float(v) for v in np.ravel(a)])
        distances.append(info["distance"])
        if on_step is not None:
            on_step(env, info)
        if stop is not None and stop(env, info):
            break
    return {
        "goal": [float(v) for v in start_goal],
        "success": bool(info["is_success"]),
        "steps": steps,
        "return": ret,
        "final_distance_m": float(info["distance"]),
        "actions": actions,
        "distances": [float(d) for d in distances],
    }
