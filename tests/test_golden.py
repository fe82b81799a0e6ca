"""The paper's envs, the simulator and the shipped agents behave exactly as recorded.

``tests/golden/trajectories.json`` was recorded by ``tests/golden/make_golden.py`` on
the code the shipped agents were trained and evaluated on (commit c14d6e3); any change
that alters a trajectory fails here and must say why.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from vine_mujoco.envs import VineNavEnv
from vine_mujoco.physics.sim import VineSim
from vine_mujoco.rl.policies import make_policy

GOLDEN_DIR = Path(__file__).parent / "golden"
GOLDEN = json.loads((GOLDEN_DIR / "trajectories.json").read_text())


def _make_golden():
    import importlib.util

    spec = importlib.util.spec_from_file_location("make_golden", GOLDEN_DIR / "make_golden.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


MAKE = _make_golden()


@pytest.mark.parametrize("name", sorted(MAKE.CASES))
def test_env_trajectories_match_the_recorded_ones(name):
    golden = GOLDEN[name]
    now = MAKE.record(VineNavEnv, *MAKE.CASES[name])
    assert len(now["rows"]) == len(golden["rows"])
    # MuJoCo and the closed form: the same to rounding; the optimiser (analytic backend in
    # contact): to 1e-9 m, within its tolerance (its BLAS now runs on one thread, which
    # moved its answers by up to 4e-12 m)
    atol = 1e-9 if name == "analytic_obstacle" else 1e-12
    for k, (a, b) in enumerate(zip(now["rows"], golden["rows"], strict=True)):
        assert a["contacts"] == b["contacts"], f"step {k}"
        assert a["terminated"] == b["terminated"], f"step {k}"
        np.testing.assert_allclose(a["tip"], b["tip"], rtol=0, atol=atol, err_msg=f"step {k}")
        np.testing.assert_allclose(a["obs"], b["obs"], rtol=0, atol=1e-6, err_msg=f"step {k}")
        assert a["reward"] == pytest.approx(b["reward"], abs=1e-9), f"step {k}"
    # the new run itself touches obstacles wherever the case has any
    assert ("free" in name) == (not any(r["contacts"] > 0 for r in now["rows"]))


def test_ramp_protocol_matches_the_recorded_equilibria_in_both_contact_forms():
    now = MAKE.record_sim_ramps(VineSim)
    for contact, golden in GOLDEN["sim_ramps"].items():
        assert now[contact]["substeps"] == golden["substeps"], contact
        np.testing.assert_allclose(now[contact]["points"], golden["points"], rtol=0, atol=1e-12)


def test_shipped_agents_take_the_recorded_actions():
    now = MAKE.record_agents(VineNavEnv, make_policy)
    for name, rows in GOLDEN["agents"].items():
        for a, b in zip(now[name], rows, strict=True):
            assert a["actions"] == b["actions"], (name, b["goal"])
            assert a["success"] == b["success"]


def test_the_shipped_generalist_takes_the_recorded_actions():
    import importlib.util

    path = GOLDEN_DIR / "make_generalist.py"
    spec = importlib.util.spec_from_file_location("make_generalist", path)
    maker = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(maker)
    recorded = json.loads((GOLDEN_DIR / "generalist.json").read_text())
    now = maker.record_generalist()
    # the second goal is one the planner does not reach either
    assert [r["success"] for r in recorded] == [True, False, True, True]
    for a, b in zip(now, recorded, strict=True):
        assert a["actions"] == b["actions"], (b["scene"], b["goal"])
        assert a["success"] == b["success"]
