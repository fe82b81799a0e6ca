"""The 3D fidelity study: its cases, a comparison against the optimiser, the CLI flag."""

import numpy as np
import pytest

from vine_mujoco.cli import main
from vine_mujoco.config import VineConfig
from vine_mujoco.physics.sim3d import VineSim3D
from vine_mujoco.validation.fidelity3d import REFERENCE_CASES, contact_cases3d, contact_study3d
from vine_mujoco.validation.figure3d import FIGURE_CASES, fidelity3d_figure, plot_fidelity3d


def test_the_contact_sweep_has_at_least_thirty_cases_of_every_kind():
    cases = contact_cases3d()
    assert len(cases) == 38
    names = " ".join(c.name for c in cases)
    for kind in ("sphere", "post", "slanted post", "box", "post and sphere", "box and sphere"):
        assert kind in names
    assert len({round(c.phi, 6) for c in cases}) >= 5  # several bending planes


def test_mujoco_matches_the_optimiser_on_a_turned_box_and_on_a_post_and_a_sphere():
    cases = {c.name: c for c in contact_cases3d()}
    report = contact_study3d([cases["box 0 yaw 0.4"], cases["post and sphere 1"]])
    assert report["cases_in_contact"] == 2
    for row in report["rows"]:
        assert row["max_m"] < 2e-3 and row["median_m"] < 1e-3
        assert row["contacts_mujoco"] == row["contacts_optimiser"]
        assert row["penetration_m"] <= 3e-4
        assert row["tip_moved_m"] > 0.5 and not row["jumped"]
    both = report["rows"][1]["contacts_optimiser"]
    assert {ob for ob, _ in both} == {0, 1}  # it rests on the post and on the sphere


def test_the_3d_figure_is_drawn_from_a_report(tmp_path):
    cases = {c.name: c for c in contact_cases3d()}
    report = {
        "contact": contact_study3d([cases[FIGURE_CASES[0]]]),
        "convergence": {
            "length": 3.0,
            "kappa": 1.3,
            "phi": 0.7,
            "rows": [{"segments": 10, "tip_error_m": 9e-3}, {"segments": 20, "tip_error_m": 2e-3}],
        },
        "free": {"tip_error_m": {"cases": 1, "median": 3e-4, "max": 3e-4}},
    }
    out = plot_fidelity3d(report, tmp_path / "f3.png")
    assert out.stat().st_size > 20_000
    # every panel states its gap, also those of cases the report left out (--quick)
    fig = fidelity3d_figure(report)
    titles = [ax.get_title() for ax in fig.axes[: len(FIGURE_CASES)]]
    assert len(titles) == len(FIGURE_CASES) and not any("nan" in t for t in titles)
    assert f"largest gap {report['contact']['rows'][0]['max_m'] * 1e3:.2f} mm" in titles[0]


def test_fidelity_3d_refuses_a_figure_path_it_cannot_write(capsys, tmp_path):
    assert main(["fidelity", "--3d", "--figure", str(tmp_path / "f.txt")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("vine-mujoco fidelity: error: --figure")


def test_fidelity_3d_is_in_the_help(capsys):
    with pytest.raises(SystemExit):
        main(["fidelity", "--help"])
    assert "--3d" in capsys.readouterr().out


def test_after_the_turned_box_snaps_through_each_answer_is_the_other_solvers_equilibrium():
    report = contact_study3d([c for c in REFERENCE_CASES if c.name == "turned box"])
    (row,) = report["rows"]
    assert row["jumped"] and row["max_m"] > 0.05  # the two land apart after the jump ...
    check = row["cross_check"]
    assert check["mujoco_from_optimiser_m"] < 2e-3  # ... and each stays on the other's
    assert check["optimiser_from_mujoco_m"] < 2e-3
    assert check["energy_optimiser_J"] < check["energy_from_mujoco_J"]  # the optimiser's is lower


def test_set_backbone_puts_the_vine_on_a_given_shape():
    sim = VineSim3D(vine=VineConfig(max_length=2.0), length=1.5, k=(0.6, -0.4))
    pts = sim.points()
    sim.reset(1.5, (0.0, 0.0))
    sim.set_backbone(pts)
    assert np.abs(sim.points() - pts).max() < 1e-12
    with pytest.raises(ValueError, match="points must be finite, of shape"):
        sim.set_backbone(pts[:-1])
