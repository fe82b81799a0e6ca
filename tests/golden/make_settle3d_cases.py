"""Record the 3D settle cases of tests/test_settle3d_cases.py from ``stress --3d``.

Each case is the state before one step of ``vine-mujoco stress --3d --episodes 250
--obstacles 1-6 --seed 11`` (episode and step named; the scenes are the package's own
random ones) that jumped or did not converge before the load continuation and the creep
extrapolation of 0.15 (``physics.tip3d.TipRule3D.advance``, ``physics.settle3d``): its
obstacles, the sim's state and solver warm start, the step's ``(ds, dk)``, and the tip
after the same step in 64 equal sub-steps (the stress test's judge). Replayed with the
code of the commit that added this file; run ``PYTHONPATH=. python
tests/golden/make_settle3d_cases.py`` (about two minutes).
"""

import dataclasses
import json
from pathlib import Path

import numpy as np

from vine_mujoco.config.physical import SimConfig, VineConfig
from vine_mujoco.config.task3d import Nav3DConfig
from vine_mujoco.envs.spaces3d import N_COARSE3D, action_deltas3d, check_action3d
from vine_mujoco.validation import stress3d
from vine_mujoco.validation.stress import EPISODE_STEPS

CASES = {
    # name: (episode, step) of the stress run above
    "box_edge_slide_off": (138, 68),
    "box_creep": (36, 64),
    "sphere_creep": (29, 44),
    "sphere_cycle": (7, 53),  # added at 0.15.0.dev0 (the settle's turn rule), recorded then
    # added at 0.15.0.dev0 (the settle's cycle rule and the last pieces' budget), recorded then
    "post_cycle": (231, 96),
    "post_slide": (216, 89),
}


def scene(ep: int, seed: int = 11, lo: int = 1, hi: int = 6) -> tuple[list, list[int]]:
    """Episode ``ep``'s obstacles and actions (the stress run's draws, in order)."""
    rng = np.random.default_rng(seed)
    s0, rr = Nav3DConfig().s0, VineConfig().robot_radius
    for _ in range(ep + 1):
        k = int(rng.integers(lo, hi + 1))
        obs = stress3d.random_obstacles3d(rng, k, s0, rr)
        actions = [int(a) for a in rng.integers(N_COARSE3D, size=EPISODE_STEPS)]
    return obs, actions


def record(ep: int, t: int, seed: int = 11) -> dict:
    """The case of step ``t`` of episode ``ep``."""
    obs, actions = scene(ep, seed)
    env = stress3d._make_env(obs, VineConfig(), SimConfig(), "mujoco", False)
    env.reset(seed=seed + ep)
    for a in actions[:t]:
        env.step(a)
    sim = env.sim
    ds, dk = action_deltas3d(env.config, check_action3d(actions[t], False), env._s,
                             sim.target_curvature)  # fmt: skip
    state, warm = sim.get_state(), sim.data.qacc_warmstart.copy()
    case = {
        "episode": ep,
        "step": t,
        "obstacles": [[type(o).__name__, dataclasses.asdict(o)] for o in obs],
        "length": state.length,
        "k": list(state.k_target),
        "qpos": state.qpos.tolist(),
        "warmstart": warm.tolist(),
        "ds": ds,
        "dk": list(dk),
    }
    for _ in range(64):
        sim.step(ds / 64, (dk[0] / 64, dk[1] / 64))
    case["tip_in_64"] = sim.tip().tolist()
    return case


def dump(cases: dict) -> str:
    """The cases as JSON, one key a line."""
    lines = []
    for name, case in cases.items():
        keys = [f"  {json.dumps(k)}: {json.dumps(v)}" for k, v in case.items()]
        lines.append(f"{json.dumps(name)}: {{\n" + ",\n".join(keys) + "\n }")
    return "{\n" + ",\n".join(lines) + "\n}\n"


if __name__ == "__main__":
    out = {name: record(*where) for name, where in CASES.items()}
    path = Path(__file__).with_name("settle3d_cases.json")
    path.write_text(dump(out))
    print(path)
