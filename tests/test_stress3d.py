"""``stress --3d``: the spatial vine's invariants under random actions, and its verdicts."""

import json

import numpy as np
import pytest
from helpers import run_cli

from vine_mujoco.config import SimConfig
from vine_mujoco.config.obstacles3d import Box, Sphere
from vine_mujoco.core.geometry3d import swept_depth3d
from vine_mujoco.envs.nav3d import VineNav3DEnv
from vine_mujoco.physics import tip3d
from vine_mujoco.physics.sim3d import VineSim3D
from vine_mujoco.validation.agreement import knife_edge3d
from vine_mujoco.validation.passes import matched_ends
from vine_mujoco.validation.stress import empty_counters
from vine_mujoco.validation.stress3d import random_obstacles3d, run_stress3d
from vine_mujoco.validation.substeps3d import (
    FOLLOW_TOL,
    StressScene3D,
    released3d,
    settled_through,
    snapshot,
    sub_stepped3d,
    verdict3d,
)

RR = 0.05


def test_a_small_3d_stress_run_compares_the_backends_with_the_planar_keys(tmp_path):
    out = tmp_path / "stress3d.json"
    res = run_cli(
        "stress", "--3d", "--episodes", "1", "--obstacles", "3", "--seed", "0", "--json", out,
        "--no-progress", timeout=300,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    doc = json.loads(out.read_text())
    counters = doc["mujoco"]
    extra = {"swings", "straight_pass_throughs", "steps_in_contact"}
    assert set(empty_counters()) | extra == set(counters) and counters["steps"] > 0
    assert counters["worst_penetration_m"] <= 1e-3
    analytic = doc["analytic"]
    assert set(analytic) == set(counters) | {"beyond_bound_unjudged"}
    assert analytic["steps"] == counters["steps"]  # the same actions, step by step
    assert analytic["jumps"] is None and analytic["pass_throughs"] is None  # not judged
    gap = doc["tip_disagreement_m"]
    assert set(gap) == {"p50", "p99", "max"} and 0.0 <= gap["p50"] <= gap["p99"] <= gap["max"]
    assert gap["max"] < 5e-3  # the backends agree on this episode
    assert doc["episodes_parted"] == 0.0 and doc["parted"] == []
    assert doc["walls"] is None
    assert doc["dimension"] == 3 and doc["obstacles"] == 3 and doc["self_contact"] is False


def test_one_backend_leaves_the_comparison_null(tmp_path):
    doc = run_stress3d(episodes=1, obstacles=2, seed=3, progress=False, backends=("analytic",))
    assert "mujoco" not in doc and doc["analytic"]["steps"] > 0
    assert doc["tip_disagreement_m"] is None and doc["episodes_parted"] is None


@pytest.mark.parametrize(
    "flag",
    [("--walls", "1"), ("--self-contact", "--backend", "analytic")],
    ids=str,
)
def test_what_3d_lacks_is_refused_in_one_line(tmp_path, flag):
    res = run_cli("stress", "--3d", *flag, "--json", tmp_path / "s.json")
    assert res.returncode == 2 and len(res.stderr.strip().splitlines()) == 1
    assert flag[0] in res.stderr
    assert not (tmp_path / "s.json").exists()


def test_self_contact_stress_runs_mujoco_only_and_counts_the_body():
    doc = run_stress3d(
        episodes=1, obstacles=1, seed=0, progress=False, backends=("mujoco",), self_contact=True
    )
    assert doc["self_contact"] is True and doc["mujoco"]["steps"] > 0
    assert 0 <= doc["mujoco"]["steps_in_self_contact"] <= doc["mujoco"]["steps_in_contact"]
    assert doc["mujoco"]["worst_penetration_m"] <= 1e-3 and doc["mujoco"]["pass_throughs"] == 0
    with pytest.raises(ValueError, match="MuJoCo-only"):
        run_stress3d(episodes=1, progress=False, self_contact=True)  # both backends asked


def test_the_counters_count_on_a_case_made_to_fail(monkeypatch):
    ok = run_stress3d(episodes=1, obstacles=6, seed=0, progress=False, backends=("mujoco",))
    assert ok["mujoco"]["steps_in_contact"] > 0  # the case touches obstacles
    # one substep per settle (the continuation's last pieces too), and no cut-back of a
    # substep that tunnels into an obstacle
    monkeypatch.setattr(tip3d, "LAST_PIECE_BUDGET", 1)
    bad = run_stress3d(
        episodes=1,
        obstacles=6,
        seed=0,
        progress=False,
        sim=SimConfig(max_substeps=1, max_penetration=1.0),
        backends=("mujoco",),
    )
    assert bad["mujoco"]["unconverged_settles"] > ok["mujoco"]["unconverged_settles"] == 0


def test_random_3d_obstacles_have_their_count_and_keep_clear_of_the_start_vine():
    rng = np.random.default_rng(0)
    kinds = set()
    for _ in range(30):
        obs = random_obstacles3d(rng, 5, 1.0, RR)
        assert len(obs) == 5
        kinds |= {type(o).__name__ for o in obs}
        for x in np.linspace(0.0, 1.0, 41):  # the straight start vine
            assert all(o.surface_distance((x, 0.0, 0.0)) > RR for o in obs)
    assert kinds == {"Sphere", "Cylinder", "Box"}
    VineNav3DEnv(obstacles=tuple(obs), goal=(9.0, 9.0, 0.0)).reset(seed=0)  # a clear start


def test_a_path_through_a_sphere_passes_and_one_along_its_zone_within_the_sagitta_does_not():
    ball = (Sphere(1.0, 0.0, 0.0, 0.3),)
    reach = 0.3 + RR
    through = swept_depth3d(np.array([[0.5, 0.0, 0.0]]), np.array([[1.5, 0.0, 0.0]]), ball, RR)
    assert through == pytest.approx(0.3)  # to the centre line, beyond the sagitta (capped at r_r)
    t = 0.2
    a = np.array([[1.0 - reach * np.cos(t), reach * np.sin(t), 0.0]])
    b = np.array([[1.0 - reach * np.cos(t), -reach * np.sin(t), 0.0]])
    assert swept_depth3d(a, b, ball, RR) == pytest.approx(0.0, abs=1e-12)  # a chord: its sagitta


def test_a_path_along_a_box_face_stays_clear_and_one_across_a_corner_passes():
    box = (Box(0.0, 0.0, 0.0, 0.5, 0.5, 0.5, 0.0),)
    face = swept_depth3d(np.array([[-0.4, 0.0, 0.55]]), np.array([[0.4, 0.0, 0.55]]), box, RR)
    assert face <= 0.0  # r_r above the top face all along
    corner = swept_depth3d(np.array([[0.3, 0.6, 0.0]]), np.array([[0.6, 0.3, 0.0]]), box, RR)
    assert corner == pytest.approx(0.05, abs=1e-4)  # 5 cm into the box, beyond r_r's sagitta


def test_ends_are_matched_at_the_same_arc_positions_in_3d():
    p0 = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]])
    a, b = matched_ends(p0, 2.0, p0, 2.0)
    assert np.array_equal(a, p0[1:]) and np.array_equal(b, p0[1:])
    p1 = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.5], [0.0, 0.0, 3.0]])
    a, b = matched_ends(p0, 2.0, p1, 3.0)
    assert np.allclose(a, p0[1:]) and np.allclose(b, [[0.0, 0.0, 1.0], [0.0, 0.0, 2.0]])


def test_a_step_beyond_the_bound_is_judged_by_its_sub_steps():
    start, tip = np.zeros(3), np.array([1.0, 0.0, 0.0])
    near, far = tip + [0.0, FOLLOW_TOL / 2, 0.0], np.array([0.2, 0.0, 0.0])
    assert verdict3d((False, True, start, near), tip) == "jump"  # through an obstacle
    assert verdict3d((True, False, start, tip + [0.0, 0.3, 0.0]), tip) == "snap"  # a fold
    assert verdict3d((True, False, start, far), tip) == "jump"  # ends back near its start
    assert verdict3d((False, False, start, near), tip) == "swing"  # the path, steep
    assert verdict3d((False, False, start, tip + [0.0, 0.1, 0.0]), tip) == "jump"
    assert verdict3d((False, False, start, tip + [0.0, 0.003, 0.0]), tip, scale=2.0) == "swing"


def test_a_free_vine_is_released_and_one_touching_an_obstacle_is_not():
    env = VineNav3DEnv(goal=(9.0, 9.0, 0.0))
    env.reset(seed=0)
    sim = env.sim
    free = StressScene3D([], env.config.vine)
    assert released3d(sim.points(), sim.length, sim.target_curvature, env, free)
    near = Sphere(*(sim.tip() + [0.0, 0.0, 0.3 + RR + 5e-4]), 0.3)
    touched = StressScene3D([near], env.config.vine)
    assert not released3d(sim.points(), sim.length, sim.target_curvature, env, touched)
    assert not released3d(sim.points() + [0, 0, 0.01], sim.length, (0.01, 0.0), env, free)


def test_the_knife_edges_of_touch_and_stall_in_3d():
    ball = (Sphere(1.0, 0.0, 0.0, 0.3),)
    tip = np.array([1.0 - 0.3 - RR - 1.1e-3, 0.0, 0.0])  # 1.1 mm from the zone
    assert knife_edge3d(tip, np.array([1.0, 0.0, 0.0]), ball, RR, 0.3) == (True, False)
    far = np.array([0.0, 0.0, 0.0])
    assert knife_edge3d(far, np.array([1.0, 0.0, 0.0]), ball, RR, 0.3) == (False, False)
    on = np.array([1.0 - 0.3 - RR, 0.0, 0.0])  # on the zone, normal -x
    cone = np.arctan(0.3)
    for offset, want in ((0.0, True), (0.4, True), (0.7, False)):
        a = cone + np.radians(offset)  # from the inward normal +x
        heading = np.array([np.cos(a), 0.0, np.sin(a)])
        assert knife_edge3d(on, heading, ball, RR, 0.3)[1] is want, offset
    assert knife_edge3d(tip, np.array([1.0, 0.0, 0.0]), (), RR, 0.3) == (False, False)


def test_a_settles_substeps_are_logged_and_a_step_in_contact_passes_through_nothing():
    sim = VineSim3D([Sphere(1.6, 0.0, 0.0, 0.3)], length=1.0, k=(0.01, 0.0))
    sim.substep_log = []
    step = sim.step(0.3, (0.0, 0.02))
    log, sim.substep_log = sim.substep_log, None
    assert step.blocked or step.grown < 0.3  # it met the sphere
    assert len(log) >= 2 and np.array_equal(log[-1].points, sim.collision_points())
    assert sum(e.stepped for e in log) == step.substeps and not log[-1].stepped
    env = VineNav3DEnv(obstacles=(Sphere(1.6, 0.0, 0.0, 0.3),), goal=(9.0, 9.0, 0.0))
    env.reset(seed=0)
    for _ in range(4):
        env.step(9)  # grow straight on, into the sphere
    before = snapshot(env)
    scene = StressScene3D([Sphere(1.6, 0.0, 0.0, 0.3)], env.config.vine)
    assert not settled_through(env, before, 3, scene)
    jumped, passed, start, end = sub_stepped3d(env, before, 3, scene)
    assert not passed and np.linalg.norm(end - start) < 0.2


def test_the_3d_bench_times_steps_in_contact_against_their_bare_substeps():
    from vine_mujoco.validation.bench3d import run_bench3d

    out = run_bench3d(60, 0)
    assert out["steps_timed"] > 0 and out["substeps_mean"] >= 1
    assert out["steps_per_s_in_contact"] == out["steps_per_s"] > 0
    assert out["mj_step_us"] > 0 and out["overhead_ratio"] > 1.0
    assert out["steps_stalled"] >= 0 and out["overhead_ratio_all_steps"] > 1.0
    assert out["settle_loop"] == "compiled"


def test_a_restore_of_the_growth_rule_is_not_a_path_through_an_obstacle():
    from vine_mujoco.physics.settle3d import SubstepEntry
    from vine_mujoco.validation.substeps3d import _restored

    q, p = np.zeros(4), np.zeros((2, 3))
    end = SubstepEntry(q, q, p, stepped=False, length=3.75, k=(-0.09, 0.14))
    retry = SubstepEntry(q, q, p + 0.6, stepped=True, length=3.7125, k=(-0.08, 0.13))
    assert _restored(end, retry)  # the vine never shortens: the retry starts from before
    assert not _restored(retry, end)  # growing on is a path
    assert not _restored(SubstepEntry(q, q, p, True, 3.75), retry)  # within a settle: a path
    assert not _restored(end, SubstepEntry(q, q, p, True, 3.75))  # the next load step
