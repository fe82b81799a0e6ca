"""Self-contact (``self_contact=True``): the vine's own body is an obstacle for the rest of it."""

import json

import numpy as np
import pytest
from helpers import cli

from vine_mujoco.config.task import NavConfig
from vine_mujoco.core.zones import SELF_SKIP, self_depth
from vine_mujoco.envs import VineNavEnv
from vine_mujoco.envs.goals import goal_reachable
from vine_mujoco.physics.sim import VineSim
from vine_mujoco.reference.vine import AnalyticVine
from vine_mujoco.rl.planning import config_key, planner_config
from vine_mujoco.validation.stress import run_stress

RR = 0.05
SIMS = (VineSim, AnalyticVine)


def _closest_pair(points, skip=2):
    """The least distance between points (the base and the segment ends) ``skip`` or
    more segments apart (m)."""
    i, j = np.triu_indices(len(points), skip)
    return float(np.min(np.hypot(*(points[i] - points[j]).T)))


@pytest.mark.parametrize("sim_cls", SIMS)
def test_a_vine_steered_into_a_coil_keeps_its_ends_apart(sim_cls):
    # The case: s = 5 m, kappa = 2 1/m (1.6 turns). Without self-contact its ends
    # overlap; with it, grown straight and steered there, it coils onto itself.
    free = sim_cls(length=5.0, kappa=0.0)
    for k in range(1, 41):
        free.set_target_curvature(0.05 * k) if sim_cls is VineSim else free.steer(0.05)
        free.settle()
    assert _closest_pair(free.points()) < 0.05  # passes through itself (by half its width)
    vine = sim_cls(length=5.0, kappa=0.0, self_contact=True)
    unsettled = 0
    for k in range(1, 41):  # kappa 0 -> 2 in 40 increments, each settled
        vine.set_target_curvature(0.05 * k) if sim_cls is VineSim else vine.steer(0.05)
        unsettled += not vine.settle().converged
        # no two non-adjacent segment ends (the base among them) closer than twice the
        # radius less 1 mm
        assert _closest_pair(vine.points()) >= 2 * RR - 1e-3, k
    assert vine.target_curvature == pytest.approx(2.0) and vine.length == 5.0
    assert unsettled <= (0 if sim_cls is VineSim else 1)  # the optimiser's snap (see docs)
    selfs = [c for c in (vine.contacts() if sim_cls is VineSim else vine.contacts)]
    assert len(selfs) >= 3 and all(c["obstacle"] is None for c in selfs)
    assert all(c["with_segment"] - c["segment"] >= SELF_SKIP for c in selfs)
    # the coil's inner turn rests on the base (segment -1: point 0)
    assert any(c["segment"] == -1 for c in selfs)
    assert np.min(np.hypot(*vine.points()[SELF_SKIP:].T)) >= 2 * RR - 1e-3


def test_a_vine_grown_round_a_loop_stalls_at_its_own_base_on_both_backends():
    tips = []
    for sim_cls in SIMS:
        vine = sim_cls(length=1.0, kappa=0.0, self_contact=True)
        vine.steer(2.0)
        vine.settle()
        for _ in range(40):
            step = vine.step(ds=0.1)
            assert self_depth(vine.points(), RR) <= 1e-3
        assert step.blocked and step.grown == 0.0
        # the loop of radius 0.5 m comes back to the base at pi; its tip meets the base's
        # sphere where its chord sin(s) is 2 r_r: s = pi - asin(0.1) = 3.0414 m
        assert vine.length == pytest.approx(np.pi - np.arcsin(2 * RR), abs=2e-3)
        assert np.hypot(*vine.tip()) == pytest.approx(2 * RR, abs=1e-3)
        tips.append(vine.tip())
    assert np.hypot(*(tips[0] - tips[1])) < 3e-3
    off = VineSim(length=1.0, kappa=0.0)
    off.steer(2.0)
    for _ in range(40):
        off.step(ds=0.1)
    assert off.length == pytest.approx(5.0) and self_depth(off.points(), RR) > 0.05


def test_a_start_vine_through_itself_and_chord_contact_are_refused():
    for sim_cls in SIMS:
        with pytest.raises(ValueError, match="intersects itself"):
            sim_cls(length=5.0, kappa=2.0, self_contact=True)
    with pytest.raises(ValueError, match="self_contact needs contact='ends'"):
        VineSim(contact="chords", self_contact=True)
    with pytest.raises(ValueError, match="self_contact must be true or false"):
        VineNavEnv(self_contact="yes")
    assert NavConfig().self_contact is False  # off by default, as in the paper's model
    assert NavConfig(self_contact=np.True_).self_contact is True  # numpy's bool, a bool


@pytest.mark.parametrize("backend", ["mujoco", "analytic"])
def test_the_env_passes_self_contact_to_its_backend(backend):
    env = VineNavEnv(backend=backend, self_contact=True, goal=(9.0, 9.0), kappa0=1.9)
    env.reset(seed=0)
    for _ in range(35):
        _, _, _, _, info = env.step(3)  # grow along the loop
        assert self_depth(env.backbone(), RR) <= 1e-3
    assert info["blocked"] and env.length < 3.5


def test_the_reachable_goal_labels_and_the_planner_follow_the_option():
    off, on = NavConfig(), NavConfig(self_contact=True)
    # near the base, reached only by going once round a loop: not with self-contact
    assert goal_reachable(0.3, 0.2, off) and not goal_reachable(0.3, 0.2, on)
    assert goal_reachable(2.0, 1.0, off) and goal_reachable(2.0, 1.0, on)
    assert planner_config(on).self_contact
    assert config_key(on, 100) != config_key(off, 100)  # a search of its own


def test_the_stress_test_counts_self_overlap(tmp_path, capsys):
    out = tmp_path / "stress.json"
    code, err = cli(
        ["stress", "--episodes", "2", "--obstacles", "1", "--seed", "0", "--self-contact",
         "--json", out, "--no-progress"], capsys,
    )  # fmt: skip
    assert code == 0, err
    doc = json.loads(out.read_text())
    assert doc["self_contact"] is True and doc["mujoco"]["steps"] > 0
    # the counters count: overlap of a vine passing through itself is penetration
    from vine_mujoco.validation.stress import _penetration

    off = VineSim(length=1.0, kappa=0.0)
    off.steer(2.0)
    for _ in range(40):
        off.step(ds=0.1)
    assert _penetration(off.points(), [], RR, True) > 0.05
    assert _penetration(off.points(), [], RR, False) == 0.0
    assert run_stress(episodes=1, obstacles=0, seed=0, progress=False)["self_contact"] is False


def test_self_contact_needs_segments_no_shorter_than_the_radius():
    from vine_mujoco.config import VineConfig

    wide = VineConfig(robot_radius=0.1)  # ends three segments apart: 0.16 m < 0.2 m
    for sim_cls in SIMS:
        with pytest.raises(ValueError, match="segment_length >= robot_radius"):
            sim_cls(vine=wide, self_contact=True)
    with pytest.raises(ValueError, match="segment_length >= robot_radius"):
        NavConfig(vine=wide, self_contact=True)
    assert VineSim(vine=wide).step(ds=0.1).grown == pytest.approx(0.1)  # off: as before


def test_evaluate_runs_the_policy_and_the_planner_with_self_contact(tmp_path, monkeypatch, capsys):
    from helpers import cli

    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("VINE_MUJOCO_CACHE", str(tmp_path / "cache"))
    out = tmp_path / "eval.json"
    args = ["evaluate", "--policy", "planner", "--goal", "2.0", "0.5", "--max-steps", "30"]
    code, err = cli([*args, "--self-contact", "--json", out, "--no-progress"], capsys)
    assert code == 0, err
    doc = json.loads(out.read_text())
    assert doc["self_contact"] is True and doc["planner"]["success_rate"] == 1.0
    assert "lower_bound_steps" not in doc["episodes"][0]  # coiled shapes are not arcs
    code, err = cli([*args, "--json", tmp_path / "off.json", "--no-progress"], capsys)
    assert code == 0, err
    assert json.loads((tmp_path / "off.json").read_text())["self_contact"] is False
    # own searches, in the user's cache folder, not under the working folder
    assert len(list((tmp_path / "cache" / "planner").glob("planner-*.npz"))) == 2
    assert not (tmp_path / "runs").exists()


def test_a_far_segment_swept_across_the_base_is_a_crossing():
    from vine_mujoco.validation.stress import self_crossed

    # segment 3 (points 3 -> 4) passes 6 cm above the base, then 6 cm below it; no end
    # crosses a far segment: only the base, a point of the chain, tells the crossing
    def chain(y):
        return np.array([[0, 0], [0.5, 0], [0.5, 0.3], [0.2, y], [-0.2, y]], dtype=float)

    assert self_crossed(chain(0.06), chain(-0.06), RR)
    assert not self_crossed(chain(0.06), chain(0.02), RR)
    on_base = chain(0.06)
    on_base[4] = (0.03, 0.04)  # end 4 5 cm from the base: 5 cm of overlap, the base's
    assert self_depth(chain(0.06), RR) < 0 and self_depth(on_base, RR) == pytest.approx(0.05)


def test_a_cut_back_lands_the_deepest_point_among_walls_with_self_contact():
    # A new user's stress case (seed 3, walls, episode 11): a substep near the wall was
    # cut back, and the cut-back landed the tip instead of the point that went too deep
    # (a loop variable reused); its secant then had no slope and the settle raised
    # ZeroDivisionError. Now every step settles clear of the wall and of itself.
    from vine_mujoco.config import Wall
    from vine_mujoco.validation.stress import _penetration

    wall = (3.2108234014677612, 0.00109548987676137, 1.4858358642391472, 0.044804054259317404)
    half = 0.0753527934779614
    env = VineNavEnv(
        backend="mujoco", self_contact=True, goal=(9.0, 9.0), obstacles=[(*wall, half)]
    )
    env.reset(seed=14)
    actions = "4530510555531143045522444405510405201535113240512410323554332212413203101"
    for a in actions:
        _, _, _, _, info = env.step(int(a))
        assert info["settled"]
        assert _penetration(env.backbone(), [Wall(*wall, half)], RR, True) <= 1e-3
