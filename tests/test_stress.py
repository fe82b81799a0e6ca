"""The stress test measures the physics' invariants, and its counters count."""

import json

import numpy as np
import pytest
from helpers import cli

from vine_mujoco.config import PAPER_OBSTACLE, SimConfig, VineConfig
from vine_mujoco.config.task import NavConfig
from vine_mujoco.core.zones import safe_zones
from vine_mujoco.envs import VineNavEnv
from vine_mujoco.envs.make import make_env
from vine_mujoco.reference.kinematics import planar_tip
from vine_mujoco.validation.agreement import knife_edge, parting
from vine_mujoco.validation.stress import (
    allowed_tip_move,
    fold_snap,
    random_obstacles,
    released,
    run_stress,
    sub_stepped,
)

KEYS = {
    "steps",
    "worst_penetration_m",
    "unconverged_settles",
    "nonfinite_steps",
    "mujoco_warnings",
    "jumps",
    "releases",
    "snaps",
    "pass_throughs",
    "chord_crossings",
    "blocked_steps",
    "knife_edges",
}


def test_a_small_stress_run_writes_the_documented_json(tmp_path, capsys):
    out = tmp_path / "stress.json"
    args = ["--episodes", "2", "--obstacles", "2", "--seed", "0", "--json", out, "--no-progress"]
    code, err = cli(["stress", *args], capsys)
    assert code == 0, err
    doc = json.loads(out.read_text())
    for backend in ("mujoco", "analytic"):
        assert KEYS <= set(doc[backend]) and doc[backend]["steps"] > 0
    assert set(doc["tip_disagreement_m"]) == {"p50", "p99", "max"}
    assert doc["tip_disagreement_m"]["p50"] < 1e-3  # the same actions, the same vine
    assert doc["episodes_parted"] == 0.0 and doc["parted"] == []  # 5 cm apart at no step


def test_an_episode_parts_at_its_first_step_more_than_5_cm_apart():
    assert parting([0.0, 0.01, 0.049, 0.05]) is None  # 5 cm is not more than 5 cm
    assert parting([0.0, 0.06, 0.02, 0.58, 0.3]) == (1, 0.58)
    assert parting([]) is None
    assert parting([0.002, 0.004], limit=0.003) == (1, 0.004)


def test_a_knife_edge_is_a_tip_gap_near_the_touch_tolerance_or_a_push_near_the_cone():
    circles = (*safe_zones([PAPER_OBSTACLE], 0.05), 0.05)
    centre, reach = np.array([1.0, 2.0]), 0.55
    cone = np.arctan(0.3)  # the friction cone's half-angle about the inward normal
    below = centre + reach * np.array([0.0, -1.0])  # on the surface, normal -y
    for offset, want in ((0.0, True), (0.4, True), (-0.4, True), (0.7, False), (-3.0, False)):
        heading = np.pi / 2 + cone + np.radians(offset)  # from the inward normal +y
        assert knife_edge(below, heading, circles, 0.3) == (False, want), offset
    for gap, want in ((1.1e-3, True), (0.85e-3, True), (1.3e-3, False), (0.5e-3, False)):
        tip = centre + (reach + gap) * np.array([0.0, -1.0])
        assert knife_edge(tip, 0.0, circles, 0.3)[0] is want, gap


def test_the_counters_count_on_a_case_made_to_fail():
    ok = run_stress(episodes=3, obstacles=6, seed=7, backends=("mujoco",), progress=False)
    # one substep per settle, and no cut-back of a substep that tunnels into an obstacle
    bad = run_stress(
        episodes=3,
        obstacles=6,
        seed=7,
        backends=("mujoco",),
        progress=False,
        sim=SimConfig(max_substeps=1, max_penetration=1.0),
    )
    assert bad["mujoco"]["unconverged_settles"] > ok["mujoco"]["unconverged_settles"]
    # growth that does not settle is undone: the tip stalls instead of entering
    assert bad["mujoco"]["blocked_steps"] > ok["mujoco"]["blocked_steps"]
    assert bad["tip_disagreement_m"] is None  # one backend only
    assert bad["episodes_parted"] is None and bad["parted"] is None


def test_random_obstacles_are_clear_of_the_base_and_the_start_vine():
    rng = np.random.default_rng(0)
    for _ in range(200):
        for o in random_obstacles(rng, 6, 1.0, 0.05):
            nearest_x = min(max(o.x, 0.0), 1.0)  # the start vine: x in [0, 1], y = 0
            assert np.hypot(o.x - nearest_x, o.y) > o.radius + 0.05
            assert 0.2 <= o.radius <= 0.5 and 0.6 <= o.x <= 4.0 and abs(o.y) <= 3.5
    env = VineNavEnv(backend="mujoco", obstacles=random_obstacles(rng, 6, 1.0, 0.05))
    env.reset(seed=0)  # MuJoCo refuses a start vine through an obstacle


def test_a_range_of_obstacle_counts_is_drawn_per_episode_and_bad_ranges_are_refused(
    tmp_path, capsys
):
    doc = run_stress(episodes=2, obstacles=(1, 2), seed=3, backends=("mujoco",), progress=False)
    assert doc["obstacles"] == [1, 2] and doc["mujoco"]["steps"] > 0
    for bad in ("7-3", "1-13", "x", "1-2-3"):
        code, err = cli(["stress", "--obstacles", bad, "--json", tmp_path / "s.json"], capsys)
        assert code == 2 and len(err.strip().splitlines()) == 1, bad
        assert "--obstacles" in err
    assert not (tmp_path / "s.json").exists()


def test_long_segments_among_walls_keep_their_chords_out_and_bad_sizes_are_refused(
    tmp_path, capsys
):
    # The first episode of `stress --seed 3 --walls 1-3 --obstacles 1-6 --segment-length
    # 0.25`: on the segment ends alone 19 of its 67 steps had a chord through a wall
    vine = VineConfig(segment_length=0.25)
    doc = run_stress(1, (1, 6), 3, ("mujoco",), progress=False, walls=(1, 3), vine=vine)
    assert doc["mujoco"]["steps"] == 67 and doc["mujoco"]["chord_crossings"] == 0
    assert doc["segment_length"] == 0.25 and doc["robot_radius"] == 0.05
    assert doc["mujoco"]["pass_throughs"] == 0 and doc["mujoco"]["unconverged_settles"] == 0
    for option in ("--segment-length", "--robot-radius"):
        code, err = cli(["stress", option, "0", "--json", tmp_path / "s.json"], capsys)
        assert code == 2 and len(err.strip().splitlines()) == 1
        assert option in err
    assert not (tmp_path / "s.json").exists()


# Episode 90 of `stress --episodes 150 --obstacles 1-6 --seed 11`: the tip stalls head-on
# against the last circle, and steering then slides it along until it slips off, a snap
# off a fold of the equilibrium path onto the free arc.
SNAP_OBSTACLES = (
    (2.2397403082984346, -0.4454854026951218, 0.22008166463864087),
    (2.8783450057073567, 1.7015971097038403, 0.44341524129569737),
    (1.1373063151010772, 1.8251801391262958, 0.3821608701401439),
    (3.086328828636726, -0.2815171389533635, 0.41592035098918967),
)
SNAP_ACTIONS = [5, 0, 2, 1, 0, 1, 4, 5, 2, 5, 5, 4, 1, 3, 2, 5, 2, 4, 3, 5, 5, 3, 1, 5, 2, 3, 1]


@pytest.mark.parametrize("backend", ["mujoco", "analytic"])
def test_a_snap_off_an_obstacle_is_a_converged_release_onto_the_free_arc(backend):
    env = VineNavEnv(backend=backend, obstacles=SNAP_OBSTACLES, goal=(9.0, 9.0))
    env.reset(seed=101)
    for a in SNAP_ACTIONS:
        env.step(a)
    circles = (
        np.array([o[:2] for o in SNAP_OBSTACLES]),
        np.array([o[2] + 0.05 for o in SNAP_OBSTACLES]),
        0.05,
        1.0,
    )
    before = env.backbone()
    assert not released(before, env.length, env.target_curvature, circles)  # held on it
    snaps = 0
    for _ in range(4):  # steer toward +kappa (action 0) without growing
        p0, k0 = env.backbone(), env.target_curvature
        _, _, _, _, info = env.step(0)
        assert info["settled"]  # the analytic continuation accepts the release
        p1 = env.backbone()
        move = float(np.hypot(*(p1[-1] - p0[-1])))
        bound = allowed_tip_move(0.0, abs(env.target_curvature - k0), env.length, True, 0.3)
        if move > bound:
            snaps += 1
            assert released(p1, env.length, env.target_curvature, circles)
            assert np.allclose(p1[-1], planar_tip(env.length, env.target_curvature), atol=1e-3)
    assert snaps == 1  # one snap: then the vine is free and follows its arc


# Episode 495 of `stress --episodes 1000 --obstacles 1-6 --seed 11` (reset seed 506): at
# step 65 the stalled tip, steered by -0.02 1/m without growing, snaps 0.38 m along the
# third circle into another contact configuration, on both backends alike.
FOLD_OBSTACLES = (
    (1.7228758650886475, -0.4885783427958086, 0.20110330278768426),
    (3.313590510748873, 2.596863602296467, 0.2943117992148243),
    (3.9739980493323235, -0.926635352138212, 0.4828431005521869),
    (3.2672791190013886, -3.0941651440608684, 0.2189303956918393),
    (1.6173418439126848, -1.6058959784948696, 0.47678136133028204),
    (1.2977027848112597, 2.4937038630873936, 0.29739770149722056),
)
FOLD_ACTIONS = [
    5, 1, 3, 0, 2, 0, 0, 3, 4, 0, 4, 4, 1, 4, 3, 0, 2, 2, 4, 2, 3, 3, 2, 3, 4, 1, 4, 5, 1, 5,
    5, 1, 2, 0, 4, 1, 4, 1, 4, 2, 4, 2, 4, 4, 5, 0, 3, 2, 4, 0, 3, 5, 2, 1, 5, 4, 1, 3, 5, 4,
    0, 5, 5, 5, 3, 5,
]  # fmt: skip


@pytest.mark.parametrize("backend", ["mujoco", "analytic"])
def test_a_snap_at_a_fold_survives_64_sub_steps_and_is_told_from_a_jump(backend):
    config = NavConfig(goal=(9.0, 9.0), backend=backend, obstacles=FOLD_OBSTACLES)
    circles = (*safe_zones(config.obstacles, 0.05), 0.05, 1.0)
    env = make_env(config)
    env.reset(seed=506)
    for a in FOLD_ACTIONS[:-1]:
        env.step(a)
    p0 = env.backbone()
    _, _, _, _, info = env.step(FOLD_ACTIONS[-1])
    p1 = env.backbone()
    assert info["settled"] and info["blocked"]  # the optimiser accepts the snap
    move = float(np.hypot(*(p1[-1] - p0[-1])))
    assert move == pytest.approx(0.377, abs=2e-3)  # both backends, within 0.2 mm
    assert move > allowed_tip_move(0.0, 0.02, env.length, True, 0.3) + 0.2
    jumped, passed, start, end = sub_stepped(config, FOLD_ACTIONS, 506, 65, circles)
    assert jumped and not passed  # one sub-step of 1/64 the steering still snaps
    assert np.array_equal(start, p0[-1])  # the replay reproduces the episode
    # past the fold the sub-steps follow the quasi-static path: 2.5 cm from the step's end
    assert float(np.hypot(*(end - p1[-1]))) == pytest.approx(0.024, abs=3e-3)
    assert fold_snap(config, FOLD_ACTIONS, 506, 65, p1[-1], circles)
    # the step before moves continuously: no sub-step of it jumps, so no snap
    assert not sub_stepped(config, FOLD_ACTIONS, 506, 64, circles)[0]


def test_the_jump_bound_allows_a_slide_its_friction_cone_permits():
    free = allowed_tip_move(0.1, 0.02, 3.0, False, 0.3)
    assert free == pytest.approx(0.1 + 0.5 * 0.02 * 9.0 + 0.01)
    slid = allowed_tip_move(0.1, 0.02, 3.0, True, 0.3)  # ds / sin(atan(0.3)) = 0.348 m
    assert slid - free == pytest.approx(0.1 * (np.sqrt(1.09) / 0.3 - 1.0))
    assert allowed_tip_move(0.1, 0.0, 3.0, True, 0.0) == float("inf")  # frictionless
