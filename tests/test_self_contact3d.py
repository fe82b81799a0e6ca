"""Self-contact in 3D: the spatial vine's own capsules keep ``2 r_r`` apart (an option)."""

import math

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from vine_mujoco.config import VineConfig
from vine_mujoco.config.obstacles3d import Sphere
from vine_mujoco.config.task3d import Nav3DConfig
from vine_mujoco.core.self3d import (
    segment_distance,
    self_depth3d,
    self_distances,
    self_new_depth,
    self_swept_depth3d,
)
from vine_mujoco.core.zones import SELF_SKIP
from vine_mujoco.envs import VineNav3DEnv
from vine_mujoco.physics.mjcf import SELF_BIT
from vine_mujoco.physics.sim3d import VineSim3D
from vine_mujoco.reference.vine3d import AnalyticVine3D

R = VineConfig().robot_radius
TOL = 1e-3
"""How far inside ``2 r_r`` a MuJoCo self-contact may rest (m; soft contacts, as in 2D)."""


def _closest(sim: VineSim3D) -> float:
    return self_distances(sim.points(), SELF_SKIP)[0]


def test_segment_distance_matches_a_fine_sampling():
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 1.0, 401)
    for _ in range(20):
        a0, a1, b0, b1 = rng.normal(size=(4, 3))
        pa = a0 + t[:, None] * (a1 - a0)
        pb = b0 + t[:, None] * (b1 - b0)
        sampled = np.min(np.linalg.norm(pa[:, None] - pb[None], axis=2))
        exact = segment_distance(a0, a1, b0, b1)
        assert exact <= sampled + 1e-12
        assert sampled - exact < 1e-2


def test_a_segment_moved_through_another_is_a_pass_and_a_new_depth():
    # a chain whose fourth segment sweeps down through the first, ends clear of it
    p0 = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0.5, 1, 0.5], [0.5, -1, 0.5]], float)
    p1 = p0.copy()
    p1[3:, 2] = -0.5
    assert self_depth3d(p0, R) < 0.0 and self_depth3d(p1, R) < 0.0  # clear at both ends
    assert self_new_depth(p0, p1, R, SELF_SKIP) == pytest.approx(-2 * R, abs=1e-6)
    assert self_swept_depth3d(p0, p1, R) == pytest.approx(2 * R, abs=1e-6)
    p2 = p0.copy()
    p2[3:, 2] = 0.3  # moves nearer, never within 2 r_r
    assert self_new_depth(p0, p2, R, SELF_SKIP) > 0.0
    assert self_swept_depth3d(p0, p2, R) <= 0.0


def test_the_option_builds_colliding_capsules_and_named_excludes():
    off = VineSim3D(length=1.0)
    assert not np.any(off.model.geom_contype[off._capsule])
    assert off.model.nexclude == 0
    on = VineSim3D(length=1.0, self_contact=True)
    n = on.n_segments
    assert np.all(on.model.geom_contype[on._capsule[:n]] == SELF_BIT)
    assert not np.any(on.model.geom_contype[on._capsule[n:]])  # inactive: off
    assert on.model.exclude(0).name == "exclude_0_2"
    assert on.model.nexclude == on._n_pool - 2
    for k in range(on.model.ngeom):  # the capsules never touch an obstacle or a sphere
        if k not in set(on._capsule.tolist()):
            assert not on.model.geom_contype[k] & SELF_BIT
            assert not on.model.geom_conaffinity[k] & SELF_BIT


def test_growth_round_a_loop_stalls_on_the_body_and_passes_through_without_it():
    # grown at k = 2 1/m from 1 m: the loop comes back to the base at about pi m
    ends = {}
    for selfc in (False, True):
        sim = VineSim3D(length=1.0, k=(2.0, 0.0), self_contact=selfc)
        closest = math.inf
        for _ in range(30):
            step = sim.step(0.1, (0.0, 0.0))
            assert step.converged
            closest = min(closest, _closest(sim))
        ends[selfc] = (sim.length, closest, sim.contacts())
    length, closest, _ = ends[False]
    assert length == pytest.approx(4.0) and closest < 0.01  # through itself
    length, closest, contacts = ends[True]
    # the tip stalls where the loop's chord sin(s) / 1 ... meets the first segment's capsule
    assert 3.0 < length < 3.1
    assert closest >= 2 * R - TOL
    assert any(c["obstacle"] is None and c["with_segment"] is not None for c in contacts)


def test_a_coil_steered_onto_itself_keeps_its_turns_apart():
    # 5 m steered from straight to k = 2 1/m: the loop overlaps after 2 pi / k = 3.14 m
    closest = {}
    for selfc in (False, True):
        sim = VineSim3D(length=5.0, self_contact=selfc)
        worst = math.inf
        for _ in range(40):
            assert sim.step(0.0, (0.05, 0.0)).converged
            worst = min(worst, _closest(sim))
        closest[selfc] = (worst, sim.penetration())
    assert closest[False][0] < 0.01  # the turns cross
    assert closest[True][0] >= 2 * R - TOL
    assert closest[True][1] <= TOL


def test_self_contact_with_an_obstacle_keeps_both():
    sim = VineSim3D([Sphere(0.3, 0.9, 0.0, 0.2)], length=4.0, self_contact=True)
    for _ in range(40):
        sim.step(0.0, (0.05, 0.01))
    assert _closest(sim) >= 2 * R - TOL
    assert sim.penetration() <= TOL


def test_the_env_with_self_contact_passes_the_checkers():
    kwargs = {"self_contact": True, "s0": 2.0, "k0": (1.5, 0.0)}
    env = VineNav3DEnv(**kwargs)
    assert env.sim.self_contact and env.config.self_contact
    check_env(VineNav3DEnv(**kwargs), skip_render_check=True)
    sb3_check_env(VineNav3DEnv(**kwargs), warn=True)
    assert not VineNav3DEnv().sim.self_contact  # off by default


def test_the_analytic_backend_refuses_self_contact_in_one_line():
    for make in (
        lambda: Nav3DConfig(backend="analytic", self_contact=True),
        lambda: AnalyticVine3D(self_contact=True),
    ):
        with pytest.raises(ValueError, match="MuJoCo-only in 3D") as err:
            make()
        assert "\n" not in str(err.value)
    with pytest.raises(ValueError, match="self_contact must be true or false"):
        VineSim3D(self_contact="yes")
    with pytest.raises(ValueError, match="segment_length >= robot_radius"):
        VineSim3D(vine=VineConfig(segment_length=0.045), self_contact=True)


def test_the_stress_checks_flag_a_body_passed_through_itself():
    from vine_mujoco.validation.passes import self_passed3d
    from vine_mujoco.validation.substeps3d import StressScene3D

    p0 = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0.5, 1, 0.5], [0.5, -1, 0.5]], float)
    p1 = p0.copy()
    p1[3:, 2] = -0.5
    assert self_passed3d(p0, 4.0, p1, 4.0, R)
    assert not self_passed3d(p0, 4.0, p0 + 0.01, 4.0, R)
    scene = StressScene3D([], VineConfig(), self_contact=True, base=p0[0])
    assert scene.self_through(p0[1:], p1[1:])
    assert not StressScene3D([], VineConfig()).self_through(p0[1:], p1[1:])  # option off


def test_the_3d_search_key_names_self_contact_only_when_it_is_on():
    from dataclasses import fields

    from vine_mujoco.rl.planning3d import CACHE_VERSION3D, config_key3d, planner_config3d
    from vine_mujoco.rl.search_keys import search_key

    off, on = Nav3DConfig(), Nav3DConfig(self_contact=True)
    c = planner_config3d(off)
    names = [f.name for f in fields(c) if f.name != "self_contact"]
    text = ", ".join(f"{n}={getattr(c, n)!r}" for n in names)
    assert config_key3d(off, 100) == search_key(text, 100, CACHE_VERSION3D)  # older caches hit
    assert config_key3d(on, 100) != config_key3d(off, 100)  # a search of its own
