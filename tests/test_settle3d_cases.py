"""The 3D load continuation and creep extrapolation, on steps that jumped or did not converge.

The cases (tests/golden/settle3d_cases.json, recorded by
tests/golden/make_settle3d_cases.py) are states of ``stress --3d --episodes 250 --obstacles
1-6 --seed 11`` before a step that slid off a box's edge in one settle, or whose settle
crept along a soft direction without converging in its 400 substeps.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from vine_mujoco.config import obstacles3d
from vine_mujoco.config.physical import VineConfig
from vine_mujoco.config.task3d import Nav3DConfig
from vine_mujoco.core.growth3d import FOLLOW_TOL, tip_move_bound
from vine_mujoco.physics import libmujoco, settle3d, tip3d
from vine_mujoco.physics.settle3d import _extrapolate
from vine_mujoco.physics.settle3d_loop import CREEP_TERMS
from vine_mujoco.physics.sim3d import VineSim3D, VineState3D
from vine_mujoco.validation.stress import allowed_tip_move

CASES = json.loads((Path(__file__).parent / "golden" / "settle3d_cases.json").read_text())


def _step(name: str):
    """The case's step from its recorded state: the sim, its ``GrowthStep`` and the tip's move."""
    case = CASES[name]
    obs = [getattr(obstacles3d, kind)(**fields) for kind, fields in case["obstacles"]]
    sim = VineSim3D(obs, length=Nav3DConfig().s0)
    n = 2 * sim._stage_size(case["length"])  # recorded on the full pool: its stage's share
    sim.set_state(VineState3D(case["length"], tuple(case["k"]), np.array(case["qpos"][:n])))
    sim.data.qacc_warmstart[:] = case["warmstart"][:n]
    tip = sim.tip()
    step = sim.step(case["ds"], tuple(case["dk"]))
    return sim, step, float(np.linalg.norm(sim.tip() - tip))


def _single_settle(monkeypatch) -> None:
    """The rule before the continuation: one settle of ``max_substeps`` per load step."""
    monkeypatch.setattr(tip3d, "CONTINUATION_DEPTH", 0)
    monkeypatch.setattr(tip3d, "LAST_PIECE_BUDGET", 1)


def _no_extrapolation(monkeypatch) -> None:
    """The settle before the creep's sum and the share's regrowth (either one settles it).

    On the Python loop (the compiled one has its own copies of the two rules)."""
    monkeypatch.setenv(libmujoco.ENV_VAR, "0")
    monkeypatch.setattr(libmujoco, "_warned", True)
    monkeypatch.setattr(settle3d, "_extrapolate", lambda creep: 0.0)
    grown = settle3d.next_share
    monkeypatch.setattr(
        settle3d, "next_share", lambda share, *args: min(share, grown(share, *args))
    )


def test_a_steer_on_a_box_edge_follows_its_continuation_instead_of_sliding_off(monkeypatch):
    case = CASES["box_edge_slide_off"]
    sim, step, move = _step("box_edge_slide_off")
    assert step.converged
    assert np.linalg.norm(sim.tip() - case["tip_in_64"]) <= FOLLOW_TOL  # the 64 sub-steps' end
    assert sim.penetration() < 1e-3
    _single_settle(monkeypatch)
    sim, step, slid = _step("box_edge_slide_off")
    assert step.converged  # an equilibrium, on another branch: 0.6 m away
    assert np.linalg.norm(sim.tip() - case["tip_in_64"]) > 0.3
    bound = tip_move_bound(
        case["ds"], float(np.hypot(*case["dk"])), case["length"], True, VineConfig().tip_friction
    )
    assert slid > bound > move


@pytest.mark.parametrize("name", ["box_creep", "sphere_creep"])
def test_a_creep_along_a_soft_direction_converges(monkeypatch, name):
    sim, step, _ = _step(name)
    assert step.converged
    assert sim.penetration() < 1e-3
    _single_settle(monkeypatch)
    _no_extrapolation(monkeypatch)
    _, step, _ = _step(name)
    assert not step.converged  # the 400 substeps crept on


def test_a_box_creep_converges_in_one_settle_by_extrapolation(monkeypatch):
    _single_settle(monkeypatch)
    _, step, _ = _step("box_creep")
    assert step.converged and step.substeps < 50  # 400 without the extrapolation


def test_extrapolation_sums_a_geometric_creep_and_nothing_else():
    d = np.array([1.0, -2.0, 0.5])
    creep = [(1, d * 0.9**i) for i in range(3)]
    assert _extrapolate(creep) == pytest.approx(1.0 / (1.0 - 0.9))
    slow = [(1, d * 0.9999**i) for i in range(3)]
    assert _extrapolate(slow) == pytest.approx(1.0 + CREEP_TERMS)
    assert _extrapolate(creep[:2]) == 0.0  # two substeps: no ratio to trust
    assert _extrapolate([(1, d), (2, 0.9 * d), (2, 0.81 * d)]) == 0.0  # a contact came
    turned = [(1, d), (1, 0.9 * d), (1, 0.81 * d[[1, 0, 2]])]
    assert _extrapolate(turned) == 0.0
    assert _extrapolate([(1, d), (1, 0.9 * d), (1, 0.7 * d)]) == 0.0  # no steady ratio
    assert _extrapolate([(1, d), (1, 0.3 * d), (1, 0.09 * d)]) == 0.0  # fast: Newton's own


def test_the_tip_move_bound_is_the_stress_tests_bound():
    mu = VineConfig().tip_friction
    for touched in (False, True):
        got = tip_move_bound(0.1, 0.02, 3.0, touched, mu)
        assert got == allowed_tip_move(0.1, 0.02, 3.0, touched, mu)
    assert tip_move_bound(0.1, 0.02, 3.0, False, mu) == pytest.approx(0.1 + 0.09 + 0.01)


def test_a_settle_that_went_round_a_sphere_converges_and_grows():
    """The state before ``stress --3d`` episode 7's step 53, whose settles cycled for 15,636
    substeps and stalled the growth before the share followed the steps' turn."""
    case = CASES["sphere_cycle"]
    sim, step, _ = _step("sphere_cycle")
    assert step.converged and not step.blocked
    assert step.grown == pytest.approx(case["ds"])
    assert np.linalg.norm(sim.tip() - case["tip_in_64"]) < 1e-3  # the 64 sub-steps' end
    assert sim.penetration() < 1e-3


def test_a_settle_that_cycles_on_a_post_ends_converged_at_the_cycle(monkeypatch):
    """``stress --3d`` episode 231's step 96: a steer at full length whose settle repeats a
    six-substep cycle of contacts on a post; the cycle ends it, where the 64 sub-steps end."""
    case = CASES["post_cycle"]
    sim, step, _ = _step("post_cycle")
    assert step.converged and sim.penetration() < 1e-3
    assert np.linalg.norm(sim.tip() - case["tip_in_64"]) <= FOLLOW_TOL
    monkeypatch.setenv(libmujoco.ENV_VAR, "0")  # the Python loop, with the two-cycle rule only
    monkeypatch.setattr(libmujoco, "_warned", True)
    monkeypatch.setattr(settle3d, "CYCLE_SUBSTEPS", 1)
    sim, step, _ = _step("post_cycle")
    assert not step.converged  # every budget ran out in the cycle
    assert np.linalg.norm(sim.tip() - case["tip_in_64"]) <= FOLLOW_TOL


def test_a_slow_slide_round_a_post_converges_in_the_last_pieces_budget(monkeypatch):
    """``stress --3d`` episode 216's step 89: the body slides round a post with its contact
    switching on and off each substep; a last piece needs 455 substeps."""
    case = CASES["post_slide"]
    sim, step, _ = _step("post_slide")
    assert step.converged and sim.penetration() < 1e-3
    assert np.linalg.norm(sim.tip() - case["tip_in_64"]) <= FOLLOW_TOL
    monkeypatch.setattr(tip3d, "LAST_PIECE_BUDGET", 1)
    _, step, _ = _step("post_slide")
    assert not step.converged
