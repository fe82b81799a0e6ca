"""The two 3D backends take the same equilibrium where ``stress --3d`` saw them part.

The cases (tests/golden/flow3d_cases.json, recorded by tests/golden/make_flow3d_cases.py)
are states of ``stress --3d --episodes 40 --obstacles 1-6 --seed 11`` before a step after
which the backends parted. ``sphere_fold``: a steer-and-grow step past a fold on a
sphere; the landing lies across the sphere from the start by a straight path, so every
halving of the analytic settle failed the swept check, the step did not converge and
its growth was blocked (0.1 m apart after). ``sphere_branch``: a steer of a vine on a
sphere whose one MuJoCo settle, 3 mm beyond the free arc's bound (within the
continuation's slack), crossed to another branch 0.1 m from where the same steer in two
or 64 pieces, and the analytic vine, end.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from vine_mujoco.config import obstacles3d
from vine_mujoco.config.obstacles3d import Sphere
from vine_mujoco.core.growth3d import FOLLOW_TOL
from vine_mujoco.physics.sim3d import VineSim3D, VineState3D
from vine_mujoco.physics.tip3d import TipRule3D
from vine_mujoco.reference.interaction3d import InteractionModel3D
from vine_mujoco.reference.vine3d import AnalyticState3D, AnalyticVine3D

CASES = json.loads((Path(__file__).parent / "golden" / "flow3d_cases.json").read_text())


def _vine(name: str) -> tuple[AnalyticVine3D, dict]:
    case = CASES[name]
    obs = [getattr(obstacles3d, kind)(**fields) for kind, fields in case["obstacles"]]
    vine = AnalyticVine3D(obs, length=1.0)
    kvecs = np.array(case["kvecs"])
    state = AnalyticState3D(
        case["analytic_length"], tuple(case["analytic_k"]), kvecs, case["contacts"]
    )
    vine.set_state(state)
    return vine, case


def test_a_step_past_a_fold_settles_where_the_mujoco_vine_lands():
    vine, case = _vine("sphere_fold")
    start = vine.tip()
    step = vine.step(case["ds"], tuple(case["dk"]))
    assert step.converged and not step.blocked
    assert step.grown == pytest.approx(case["ds"])
    assert np.linalg.norm(vine.tip() - start) > 0.5  # it snapped round the sphere
    assert np.linalg.norm(vine.tip() - case["mujoco_tip"]) < 1e-3  # 0.02 mm measured
    assert vine.penetration() < 1e-6


def test_without_the_flow_the_halvings_leave_the_steer_unsettled(monkeypatch):
    monkeypatch.setattr(AnalyticVine3D, "_flow", lambda self, s, kt, x0, before: False)
    vine, case = _vine("sphere_fold")
    vine.steer(case["dk"])
    assert not vine.settle().converged
    assert np.linalg.norm(vine.tip() - case["mujoco_tip"]) > 0.05


def test_the_flow_reaches_the_free_arc_when_nothing_is_in_the_way():
    vine = AnalyticVine3D([Sphere(x=0.0, y=3.0, z=0.0, r=0.3)], length=2.0, k=(0.5, 0.0))
    start = vine._uniform(np.array([0.5, 0.0]), vine.n_segments)
    before = vine.points()[1:]
    kt = np.array([-1.0, 1.5])
    assert vine._flow(2.0, kt, start, before)
    free = InteractionModel3D(2.0, vine.n_segments, vine.obstacles, layout="laid")
    assert np.max(np.abs(vine.curvatures() - kt)) < 1e-6
    assert np.linalg.norm(vine.points()[-1] - free.points(np.tile(kt, vine.n_segments))[-1]) < 1e-6


def test_a_uniform_field_is_the_plain_target_and_a_bad_field_is_refused():
    model = InteractionModel3D(2.0, 25, [Sphere(x=1.0, y=0.5, z=0.0, r=0.3)], layout="laid")
    kt = np.array([1.0, 0.2])
    plain = model.solve(kt, free_shortcut=False)
    same = model.solve(kt, field=np.tile(kt, (25, 1)))
    assert plain.success and same.success and plain.contacts
    assert np.max(np.abs(plain.kvecs - same.kvecs)) < 1e-9
    with pytest.raises(ValueError, match=r"^field must be \(25, 2\) finite numbers"):
        model.solve(kt, field=np.zeros((24, 2)))


def _mujoco(name: str) -> tuple[VineSim3D, dict]:
    case = CASES[name]
    obs = [getattr(obstacles3d, kind)(**fields) for kind, fields in case["obstacles"]]
    sim = VineSim3D(obs, length=1.0)
    n = 2 * sim._stage_size(case["mujoco_length"])  # recorded on the full pool: its stage's
    k = tuple(case["mujoco_k"])
    sim.set_state(VineState3D(case["mujoco_length"], k, np.array(case["qpos"][:n])))
    sim.data.qacc_warmstart[:] = case["warmstart"][:n]
    return sim, case


def test_a_settle_just_beyond_the_bound_that_crossed_branches_is_continued():
    sim, case = _mujoco("sphere_branch")
    step = sim.step(case["ds"], tuple(case["dk"]))
    assert step.converged
    assert np.linalg.norm(sim.tip() - case["mujoco_tip_in_64"]) <= FOLLOW_TOL
    assert np.linalg.norm(sim.tip() - case["analytic_tip"]) < 1e-3  # 0.45 mm measured
    assert sim.penetration() < 1e-3


def test_without_the_halves_check_the_one_settle_lands_on_another_branch(monkeypatch):
    monkeypatch.setattr(TipRule3D, "_halves_agree", lambda self, u, dk, start, whole: whole)
    sim, case = _mujoco("sphere_branch")
    assert sim.step(case["ds"], tuple(case["dk"])).converged
    assert np.linalg.norm(sim.tip() - case["mujoco_tip_in_64"]) > 0.05
    assert np.linalg.norm(sim.tip() - case["analytic_tip"]) > 0.05
