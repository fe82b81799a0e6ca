"""Record the shipped 3D agents' actions on a few goals: tests/golden/agents3d.json.

    PYTHONPATH=$PWD .venv/bin/python tests/golden/make_agents3d.py

Run once when the shipped 3D agents change (never to make a failing test pass).
"""

from __future__ import annotations

import json
from pathlib import Path

from vine_mujoco.config.task3d import scenario3d
from vine_mujoco.envs.nav3d import VineNav3DEnv
from vine_mujoco.rl.policies3d import make_policy3d

GOALS3D = {
    "3d-varying-goal": [(2.5, 1.0, -0.8), (3.2, -1.6, 1.1), (1.2, 0.9, -1.3)],
    "3d-obstacle": [(1.6, 2.7, 0.3), (2.0, 1.0, 0.5), (0.8, -1.5, 1.5)],
}
"""Per shipped 3D agent, its goals (m, world frame)."""
MAX_STEPS = 100


def record_agents3d() -> dict:
    """Per agent, per goal: the actions it takes (to its goal or 100 steps) and the outcome."""
    out = {}
    for name, goals in GOALS3D.items():
        rows = []
        for goal in goals:
            env = VineNav3DEnv(obstacles=scenario3d(name).obstacles)
            act = make_policy3d(name, 0, env)
            obs, _ = env.reset(seed=0, options={"goal": goal})
            actions, done = [], False
            while not done and len(actions) < MAX_STEPS:
                a = act(obs, env)
                actions.append(int(a))
                obs, _, done, _, _ = env.step(a)
            rows.append({"goal": list(goal), "actions": actions, "success": bool(done)})
            env.close()
        out[name] = rows
    return out


if __name__ == "__main__":
    path = Path(__file__).with_name("agents3d.json")
    path.write_text(json.dumps(record_agents3d(), indent=1) + "\n")
    print(path)
