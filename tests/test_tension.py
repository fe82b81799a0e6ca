"""Body tension (``VineConfig.tension_length``): a follower force pulling the tip along its
heading, MuJoCo only, off by default."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from vine_mujoco.config import VineConfig
from vine_mujoco.config.obstacles import Wall
from vine_mujoco.config.replay_params import ReplayParams
from vine_mujoco.physics.sim import VineSim
from vine_mujoco.reference.vine import AnalyticVine


def _sag_into_slanted_wall(tension_length: float | None) -> float:
    """Grow a vine along +x into a wall at 45 degrees; the body's largest distance (m)
    from the straight line through base and tip once the tip has slid 0.55 m along it."""
    vine = VineConfig(
        segment_length=0.04, growth_increment=0.01, max_length=2.4, tension_length=tension_length
    )
    sim = VineSim(vine=vine, obstacles=[Wall(1.0, -0.6, 2.2, 0.6, 0.02)], length=1.0)
    for _ in range(20):
        step = sim.step(0.04, 0.0)
        assert step.converged and not step.blocked
    points = sim.points()
    tip = points[-1]
    assert tip[1] > 0.25  # slid up the wall
    return float(np.max(np.abs(tip[0] * points[:, 1] - tip[1] * points[:, 0])) / np.hypot(*tip))


def test_default_vine_model_has_no_tension_elements() -> None:
    sim = VineSim(length=1.0)
    assert sim.vine.tension_length is None and sim.vine.tip_tension == 0.0
    assert sim.model.nu == 0
    assert sim.model.ntendon == sim.n_pool - 1  # the bending tendons only


def test_tension_leaves_a_free_straight_vine_straight() -> None:
    vine = VineConfig(segment_length=0.04, max_length=1.2, tension_length=0.3)
    sim = VineSim(vine=vine, length=1.0)
    assert sim.model.nu == 1 and sim.vine.tip_tension == pytest.approx(2.0 / 0.09)
    sim.step(0.1, 0.0)
    np.testing.assert_allclose(sim.tip(), [1.1, 0.0], atol=1e-9)


def test_tension_bends_a_steered_free_vine_as_the_follower_force_theory() -> None:
    # Linear theory of a clamped rod with tip follower tension T, EI = 2 gamma1, l^2 = EI/T:
    # EI theta'' = T (theta - theta_L), theta(0) = 0, theta'(L) = kappa_t, so the tip turns
    # by kappa_t l sinh(L / l) (here 1.81 times kappa_t L).
    kappa, ell = 0.01, 0.5
    vine = VineConfig(segment_length=0.02, max_length=1.2, tension_length=ell)
    sim = VineSim(vine=vine, length=1.0)
    sim.ramp_target_curvature(kappa, 5)
    theory = kappa * ell * math.sinh(1.0 / ell)
    assert sim.push_heading() == pytest.approx(theory, rel=0.02)
    free = VineSim(vine=dataclasses.replace(vine, tension_length=None), length=1.0)
    free.ramp_target_curvature(kappa, 5)
    assert free.push_heading() == pytest.approx(kappa * 1.0, rel=1e-4)


def test_taut_body_is_straighter_between_base_and_wall_contact() -> None:
    elastic = _sag_into_slanted_wall(None)
    assert 0.05 < elastic < 0.06  # the elastica from the clamped base bows 5.4 cm
    taut = _sag_into_slanted_wall(0.4)
    tauter = _sag_into_slanted_wall(0.2)
    assert tauter < taut < 0.75 * elastic
    assert tauter < 0.5 * elastic


def test_tension_length_must_be_positive() -> None:
    with pytest.raises(ValueError, match="tension_length must be > 0"):
        VineConfig(tension_length=0.0)


def test_analytic_backend_refuses_tension() -> None:
    with pytest.raises(ValueError, match="tension_length must be None on the analytic backend"):
        AnalyticVine(vine=VineConfig(tension_length=0.3), length=1.0)


def test_replay_params_read_and_rescale_tension_length() -> None:
    p = ReplayParams.from_mapping({"vine": {"tension_length": 0.18}})
    assert p.vine.tension_length == 0.18
    assert ReplayParams().vine.tension_length is None
    q = p.at_scale(2.0 * p.scale)
    assert q.vine.tension_length == pytest.approx(0.36)
    # the same shapes in trial units: T l^2 / gamma1 is unchanged
    assert q.vine.tip_tension * q.vine.tension_length**2 / q.vine.gamma1 == pytest.approx(2.0)
    assert ReplayParams().at_scale(2.0 * p.scale).vine.tension_length is None


def test_calibrate_fits_tension_as_an_inverse_length_in_trial_units() -> None:
    from vine_mujoco.validation.calibrate_space import base_values, with_values

    assert base_values(ReplayParams())["inverse_tension_length"] == 0.0
    fitted = with_values(ReplayParams(), {"inverse_tension_length": 0.025})  # l = 40 units
    assert fitted.vine.tension_length == pytest.approx(40.0 * ReplayParams().scale)
    assert base_values(fitted)["inverse_tension_length"] == pytest.approx(0.025)
    assert with_values(fitted, {"inverse_tension_length": 0.0}).vine.tension_length is None
    with pytest.raises(ValueError, match=r"inverse_tension_length must be in \[0, 0.035\]"):
        with_values(ReplayParams(), {"inverse_tension_length": 0.05})


def test_a_steered_vine_under_tension_is_refused() -> None:
    from vine_mujoco.config.physical import ShapeQuery
    from vine_mujoco.config.task import NavConfig

    with pytest.raises(ValueError, match=r"vine.tension_length: the env steers the vine"):
        NavConfig(vine=VineConfig(tension_length=10.0))
    taut = VineConfig(tension_length=0.25)
    with pytest.raises(ValueError, match="the shape query steers the vine"):
        ShapeQuery(length=0.5, kappa=0.5, vine=taut)
    assert ShapeQuery(length=1.0, kappa=0.0, vine=taut).kappa == 0.0  # a replay's query
