"""Record the shipped generalist's actions in two test scenes: tests/golden/generalist.json.

    PYTHONPATH=$PWD .venv/bin/python tests/golden/make_generalist.py

Run once when the shipped generalist changes (never to make a failing test pass).
"""

from __future__ import annotations

import json
from pathlib import Path

from vine_mujoco.config.task import NavConfig
from vine_mujoco.envs.goals import clear_goals
from vine_mujoco.envs.make import make_env
from vine_mujoco.rl.distill import DISTILL_SCENES, draw_scene
from vine_mujoco.rl.policies import make_policy, policy_env_options

SCENES = (300000, 300001)
"""Test scenes of the generalist's distribution (``DISTILL_SCENES``; never trained on)."""
GOALS = 2
MAX_STEPS = 200


def record_generalist(name: str = "generalist") -> list[dict]:
    """Per scene and goal (``clear_goals(.., GOALS, seed)``): the actions and the outcome."""
    rows = []
    for seed in SCENES:
        scene = draw_scene(DISTILL_SCENES, seed)
        env = make_env(NavConfig(obstacles=scene.obstacles, **policy_env_options(name)))
        act = make_policy(name, 0, env)
        for goal in clear_goals(scene.obstacles, GOALS, seed).tolist():
            obs, info = env.reset(seed=0, options={"goal": goal})
            actions, done = [], False
            while not done and len(actions) < MAX_STEPS:
                a = int(act(obs, env))
                actions.append(a)
                obs, _, done, _, info = env.step(a)
            rows.append(
                {
                    "scene": seed,
                    "goal": goal,
                    "actions": actions,
                    "success": bool(info["is_success"]),
                }
            )
        env.close()
    return rows


if __name__ == "__main__":
    path = Path(__file__).with_name("generalist.json")
    path.write_text(json.dumps(record_generalist()))
    print(path)
