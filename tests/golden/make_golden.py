"""Record the golden trajectories of tests/test_golden.py from the current code.

Run once on a reference commit (``python tests/golden/make_golden.py``); the test then
checks that later code gives the same trajectories. Recorded on commit c14d6e3 (the
code the shipped agents were trained and evaluated on), except ``analytic_obstacle``,
re-recorded with the tip-growth rule of 0.3 (``vine_mujoco.core.growth``): the
analytic vine's warm start after growth keeps the laid body by arc length instead of
stretching it, which moved that trajectory's optimiser answers by up to 1.5e-6 m (18
of its 80 steps by more than 1e-9 m; the same contacts at every step), and again in 0.11:
the optimiser's sub-segments are laid as MuJoCo's segments (the ``"laid"`` layout of
``vine_mujoco.reference.interaction``), which moved 17 of its steps by up to 7.9 mm (the
same 18 steps in contact; one step's contact count changes). Against the MuJoCo
trajectory's first 80 steps (the same actions) its tips are now at most 0.64 mm away
(7.6 mm before). The MuJoCo trajectories, the ramps and the shipped agents' actions are
unchanged.
"""

import json
from pathlib import Path

import numpy as np

CASES = {
    # name: (backend, obstacles, goal, steps, action seed)
    "mujoco_obstacle": ("mujoco", [(1.0, 2.0, 0.5)], (0.5, 3.0), 300, 7),
    "mujoco_free": ("mujoco", [], (3.0, -1.0), 120, 8),
    "analytic_obstacle": ("analytic", [(1.0, 2.0, 0.5)], (0.5, 3.0), 80, 7),
    "analytic_free": ("analytic", [], (3.0, -1.0), 120, 8),
}


LEFT_BIASED = [0.35, 0.25, 0.1, 0.1, 0.1, 0.1]


def record(make_env, backend, obstacles, goal, steps, seed) -> dict:
    """Per step the observation, reward, contacts count and tip of the env."""
    env = make_env(backend=backend, obstacles=obstacles, goal=goal)
    obs, info = env.reset(seed=0)
    rng = np.random.default_rng(seed)
    rows, touched = [], False
    for _ in range(steps):
        # bend left and grow until the vine touches (the paper's obstacle), then random,
        # mostly bending left (so that most steps are in contact)
        a = int(rng.choice(6, p=LEFT_BIASED)) if touched or not obstacles else 1
        obs, r, term, trunc, info = env.step(a)
        touched = touched or bool(info["contacts"])
        rows.append(
            {
                "obs": [float(v) for v in obs],
                "reward": float(r),
                "tip": [float(v) for v in info["tip"]],
                "contacts": len(info["contacts"]),
                "terminated": bool(term),
            }
        )
        if term or obs[0] >= 5.0 - 1e-6:  # a new episode once the goal or s_max is reached
            obs, info = env.reset(seed=len(rows))
            touched = False
    env.close()
    return {"backend": backend, "obstacles": obstacles, "goal": goal, "seed": seed, "rows": rows}


AGENTS = {
    # name: (model, obstacles, goals)
    "obstacle": (
        "models/agents/obstacle.zip",
        [(1.0, 2.0, 0.5)],
        [(0.5, 3.0), (2.5, 2.5), (3.0, -2.0), (0.3, 2.9), (1.5, 3.4), (3.5, 0.5)],
    ),
    "varying-goal": (
        "models/agents/varying-goal.zip",
        [],
        [(1.0, 3.0), (3.0, -2.0), (0.5, -1.5), (2.0, 3.5), (3.8, 0.4), (0.2, 0.8)],
    ),
}


def record_agents(make_env, make_policy) -> dict:
    """Per shipped agent and goal: the action sequence of its deterministic episode."""
    out = {}
    for name, (model, obstacles, goals) in AGENTS.items():
        policy = make_policy(model)
        env = make_env(obstacles=obstacles)
        rows = []
        for g in goals:
            obs, info = env.reset(seed=0, options={"goal": g})
            acts, term = [], False
            while len(acts) < 200 and not term:
                a = int(policy(obs, env))
                obs, _, term, _, info = env.step(a)
                acts.append(a)
            rows.append({"goal": g, "actions": acts, "success": bool(info["is_success"])})
        out[name] = rows
    return out


def record_sim_ramps(make_sim) -> dict:
    """Segment ends after the paper's ramp protocol, both contact forms, in contact."""
    out = {}
    for contact in ("ends", "chords"):
        sim = make_sim(obstacles=[(1.0, 2.0, 0.5)], length=3.0, kappa=0.0, contact=contact)
        substeps = [info.substeps for info in sim.ramp_target_curvature(1.2, 20)]
        out[contact] = {"points": sim.points().tolist(), "substeps": substeps}
    return out


if __name__ == "__main__":
    from vine_mujoco.envs import VineNavEnv
    from vine_mujoco.physics.sim import VineSim
    from vine_mujoco.rl.policies import make_policy

    out = {name: record(VineNavEnv, *case) for name, case in CASES.items()}
    out["agents"] = record_agents(VineNavEnv, make_policy)
    out["sim_ramps"] = record_sim_ramps(VineSim)
    path = Path(__file__).with_name("trajectories.json")
    path.write_text(json.dumps(out))
    print(path)
