"""Record the analytic 3D settle cases of tests/test_flow3d_cases.py from ``stress --3d``.

Each case is the analytic vine's state (``AnalyticState3D``) before one step of
``vine-mujoco stress --3d --episodes 40 --obstacles 1-6 --seed 11`` (episode and step
named; the scenes are the package's own random ones) whose settle did not converge
before the settle flow (``AnalyticVine3D._flow``): its obstacles, the state, the step's
``(ds, dk)``, and the MuJoCo vine's tip after the same step from the same episode (its
own state). Run ``PYTHONPATH=. python tests/golden/make_flow3d_cases.py`` (about a
minute).
"""

import dataclasses
from pathlib import Path

from make_settle3d_cases import dump, scene  # the same stress draws

from vine_mujoco.config.physical import SimConfig, VineConfig
from vine_mujoco.envs.spaces3d import action_deltas3d, check_action3d
from vine_mujoco.validation import stress3d

CASES = {
    # name: (episode, step) of the stress run above
    "sphere_fold": (29, 42),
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
        if backend == "analytic":
            state = sim.get_state()
            case.update(length=state.length, k=list(state.k_target), ds=ds, dk=list(dk))
            case["kvecs"] = state.kvecs.tolist()
            case["contacts"] = list(state.contacts)
        else:
            sim.step(ds, dk)
            case["mujoco_tip"] = sim.tip().tolist()
    return case


if __name__ == "__main__":
    out = {name: record(*where) for name, where in CASES.items()}
    path = Path(__file__).with_name("flow3d_cases.json")
    path.write_text(dump(out))
    print(path)
