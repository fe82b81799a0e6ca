"""Record the 3D cases of tests/test_flow3d_cases.py from ``stress --3d``.

Each case is the state before one step of ``vine-mujoco stress --3d --episodes 40
--obstacles 1-6 --seed 11`` (episode and step named; the scenes are the package's own
random ones) after which the two backends parted: its obstacles, the step's ``(ds, dk)``,
each backend's state (the analytic ``AnalyticState3D``; MuJoCo's ``qpos`` and solver
warm start) and each one's tip after the step (MuJoCo's also after the step in 64 equal
sub-steps, the stress test's judge). Run ``PYTHONPATH=. python
tests/golden/make_flow3d_cases.py`` (about a minute).
"""

import dataclasses
from pathlib import Path

from make_settle3d_cases import dump, scene  # the same stress draws

from vine_mujoco.config.physical import SimConfig, VineConfig
from vine_mujoco.envs.spaces3d import action_deltas3d, check_action3d
from vine_mujoco.validation import stress3d

CASES = {
    # name: (episode, step) of the stress run above
    "sphere_fold": (29, 42),  # the analytic settle did not converge
    "sphere_branch": (36, 98),  # MuJoCo's one settle crossed to another branch
}


def record(ep: int, t: int, seed: int = 11) -> dict:
    """The case of step ``t`` of episode ``ep``."""
    obs, actions = scene(ep, seed)
    case: dict = {"episode": ep, "step": t}
    case["obstacles"] = [[type(o).__name__, dataclasses.asdict(o)] for o in obs]
    for backend in ("analytic", "mujoco"):
        env = stress3d._make_env(obs, VineConfig(), SimConfig(), backend, False)
        env.reset(seed=seed + ep)
        for a in actions[:t]:
            env.step(a)
        sim = env.sim
        ds, dk = action_deltas3d(env.config, check_action3d(actions[t], False), env._s,
                                 sim.target_curvature)  # fmt: skip
        state = sim.get_state()
        case.update(ds=ds, dk=list(dk))  # the same on both backends
        case[f"{backend}_length"], case[f"{backend}_k"] = state.length, list(state.k_target)
        if backend == "analytic":
            case["kvecs"] = state.kvecs.tolist()
            case["contacts"] = list(state.contacts)
            sim.step(ds, dk)
            case["analytic_tip"] = sim.tip().tolist()
            continue
        case["qpos"], warm = state.qpos.tolist(), sim.data.qacc_warmstart.copy()
        case["warmstart"] = warm.tolist()
        sim.step(ds, dk)
        case["mujoco_tip"] = sim.tip().tolist()
        sim.set_state(state)
        sim.data.qacc_warmstart[:] = warm
        for _ in range(64):
            sim.step(ds / 64, (dk[0] / 64, dk[1] / 64))
        case["mujoco_tip_in_64"] = sim.tip().tolist()
    return case


if __name__ == "__main__":
    out = {name: record(*where) for name, where in CASES.items()}
    path = Path(__file__).with_name("flow3d_cases.json")
    path.write_text(dump(out))
    print(path)
