"""Wrinkling (``VineConfig.kink_radius``): the bending moment caps at a plateau, MuJoCo only,
off by default."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from vine_mujoco.config import VineConfig
from vine_mujoco.config.obstacles import Wall
from vine_mujoco.config.replay_params import ReplayParams
from vine_mujoco.physics.sim import VineSim
from vine_mujoco.reference.vine import AnalyticVine
from vine_mujoco.validation.calibrate_space import base_values, with_values

_WALL = (1.0, -0.6, 2.2, 0.6, 0.02)


def _slide_up_slanted_wall(vine: VineConfig, scale: float = 1.0) -> VineSim:
    """Grow a vine along +x into a wall at 45 degrees until its tip has slid up it."""
    sim = VineSim(vine=vine, obstacles=[Wall(*(scale * v for v in _WALL))], length=scale)
    for _ in range(20):
        step = sim.step(0.04 * scale, 0.0)
        assert step.converged and not step.blocked
    assert sim.tip()[1] > 0.25 * scale  # slid up the wall
    return sim


def _bow(points: np.ndarray) -> float:
    """The body's largest distance from the straight line through base and tip (m)."""
    tip = points[-1]
    return float(np.max(np.abs(tip[0] * points[:, 1] - tip[1] * points[:, 0])) / np.hypot(*tip))


def _vine(kink_radius: float | None) -> VineConfig:
    return VineConfig(
        segment_length=0.04, growth_increment=0.01, max_length=2.4, kink_radius=kink_radius
    )


def test_default_vine_has_no_kink_actuators() -> None:
    sim = VineSim(length=1.0)
    assert sim.vine.kink_radius is None and sim.vine.kink_moment == np.inf
    assert sim.model.nu == 0
    assert sim._stage.kink is None and sim._stage.quadratic


def test_wrinkling_leaves_free_shapes_unchanged() -> None:
    # The cap acts only on a moment; a free vine at its rest arc has none, even when the
    # target curvature is past the wrinkling curvature 1 / kink_radius.
    plain = VineSim(vine=_vine(None), length=1.0)
    plain.ramp_target_curvature(1.5, 5)
    for radius in (0.2, 2.0):
        sim = VineSim(vine=_vine(radius), length=1.0)
        assert sim.model.nu == sim.n_pool and not sim._stage.quadratic
        sim.ramp_target_curvature(1.5, 5)
        np.testing.assert_allclose(sim.points(), plain.points(), atol=1e-5)


def test_wrinkled_body_holds_the_plateau_moment_and_straightens() -> None:
    elastic = _slide_up_slanted_wall(_vine(None))
    bow = _bow(elastic.points())
    assert 0.05 < bow < 0.06  # the elastica from the clamped base bows 5.4 cm
    k_elastic = np.abs(elastic.curvatures())
    assert k_elastic.max() == pytest.approx(0.239, abs=0.002)  # at the base
    # A wrinkling curvature well below that: the base stretch kinks past 1 / R and the
    # body between it and the wall is straighter.
    radius = 20.0
    sim = _slide_up_slanted_wall(_vine(radius))
    k = np.abs(sim.curvatures())
    assert k[0] > 1.3 * k_elastic[0] and k[0] > 1.0 / radius
    assert _bow(sim.points()) < 0.8 * bow
    # The tip's push bends the body most at the base: the joints whose elastic moment
    # 2 gamma1 kappa would pass the plateau 2 gamma1 / R are one stretch from the base,
    # and the body beyond it bends elastically, below the wrinkling curvature.
    wrinkled = np.flatnonzero(k > 1.0 / radius)
    assert wrinkled.size >= 3 and np.array_equal(wrinkled, np.arange(wrinkled.size))
    # A wrinkling curvature above every curvature the shape needs changes nothing.
    high = _slide_up_slanted_wall(_vine(2.0))
    np.testing.assert_allclose(high.points(), elastic.points(), atol=1e-5)


def test_wrinkled_shape_scales_with_the_scene() -> None:
    base = _slide_up_slanted_wall(_vine(20.0))
    half = _slide_up_slanted_wall(_vine(20.0).scaled(0.5), scale=0.5)
    np.testing.assert_allclose(half.points(), 0.5 * base.points(), atol=2e-4 * 0.5)


def test_kink_radius_must_be_positive() -> None:
    with pytest.raises(ValueError, match="kink_radius must be > 0"):
        VineConfig(kink_radius=0.0)
    with pytest.raises(ValueError, match="kink_radius must be > 0"):
        VineConfig(kink_radius=-1.0)


def test_analytic_backend_refuses_wrinkling() -> None:
    with pytest.raises(ValueError, match="kink_radius must be None on the analytic backend"):
        AnalyticVine(vine=VineConfig(kink_radius=0.3), length=1.0)


def test_replay_params_read_rescale_and_fit_kink_radius() -> None:
    p = ReplayParams.from_mapping({"vine": {"kink_radius": 1.5}})
    assert p.vine.kink_radius == 1.5
    assert ReplayParams().vine.kink_radius is None
    q = p.at_scale(2.0 * p.scale)
    assert q.vine.kink_radius == pytest.approx(3.0)
    assert q.vine.kink_moment == pytest.approx(p.vine.kink_moment)  # gamma1 scales by f too
    assert VineConfig(kink_radius=0.5).scaled(0.1).kink_radius == pytest.approx(0.05)
    # the fitted parameter is the wrinkling curvature in 1 / trial units; 0 is none
    assert base_values(ReplayParams())["kink_curvature"] == 0.0
    fitted = with_values(ReplayParams(), {"kink_curvature": 0.005})
    assert fitted.vine.kink_radius == pytest.approx(ReplayParams().scale / 0.005)
    assert base_values(fitted)["kink_curvature"] == pytest.approx(0.005)
    assert with_values(fitted, {"kink_curvature": 0.0}).vine.kink_radius is None
    with pytest.raises(ValueError, match=r"kink_curvature must be in \[0, 0.02\]"):
        with_values(ReplayParams(), {"kink_curvature": 0.5})
    assert dataclasses.asdict(p.vine)["kink_radius"] == 1.5


def test_exported_model_keeps_the_kink_actuators_and_rest_angles(tmp_path) -> None:
    sim = VineSim(vine=VineConfig(kink_radius=1.0, max_length=2.0), length=1.0)
    sim.ramp_target_curvature(0.5, 3)
    model = mujoco.MjModel.from_xml_path(sim.export(str(tmp_path / "vine.xml")))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    assert model.nu == sim.vine.max_segments
    np.testing.assert_allclose(model.actuator_forcerange[0], [-2.0, 2.0])
    np.testing.assert_allclose(data.ctrl[:3], [0.02, 0.04, 0.04])  # kappa_t w_i


def test_wrinkling_and_tension_together_straighten_more_and_scale() -> None:
    # The shipped DiffVine calibration uses both: the kink lets the base stretch bend past
    # 1 / R while the tension pulls the rest taut, so the body is straighter than with
    # either alone (bows of 3.9 cm wrinkled here, 2.5 cm taut in test_tension's same
    # slide, 1.7 cm with both).
    both = dataclasses.replace(_vine(20.0), tension_length=0.2)
    sim = _slide_up_slanted_wall(both)
    assert 0.015 < _bow(sim.points()) < 0.019  # < 0.8 of the taut body's 2.45 cm
    half = _slide_up_slanted_wall(both.scaled(0.5), scale=0.5)
    np.testing.assert_allclose(half.points(), 0.5 * sim.points(), atol=2e-4 * 0.5)
