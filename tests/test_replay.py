"""Replaying recorded trials: the parameter file, the replay protocol, ``vine-mujoco replay``."""

import dataclasses
import json
import math

import numpy as np
import pytest
from helpers import cli

from vine_mujoco.config import VineConfig
from vine_mujoco.config.replay_params import (
    DEFAULT_SCALE,
    ReplayParams,
    load_params,
    params_path,
    parse_scale,
    shipped_params,
    write_params,
)
from vine_mujoco.config.trial import Trial
from vine_mujoco.config.trial_files import read_diffvine, write_diffvine, write_trial
from vine_mujoco.core.zones import chord_crossings
from vine_mujoco.validation.backbone import polyline_distances
from vine_mujoco.validation.replay import bodies, jumped, replay_trials, set_up
from vine_mujoco.validation.trials import synthetic_trial

BASE = (12.0, -7.0, 0.4)
"""The synthetic trials' base pose in their frame (units, rad)."""
SYNTHETIC_PARAMS = ReplayParams(scale=1 / 150, vine=VineConfig(), wall_half_thickness=0.02)
"""The parameters synthetic_trial records with (the package's default vine)."""
TOLERANCE = 5e-4
"""A synthetic trial replays within 0.05% of its length."""


@pytest.fixture(scope="module")
def synthetic():
    """150 frames, 0.2 -> 1.67 m, into a slanted wall it slides along, written as DiffVine."""
    return synthetic_trial(base=BASE)


# --- the parameter file -------------------------------------------------------------------


def test_parameter_files_round_trip_and_the_shipped_default_is_the_defaults(tmp_path):
    params = dataclasses.replace(
        SYNTHETIC_PARAMS,
        contact="chords",
        description="fitted on nothing",
        vine=dataclasses.replace(SYNTHETIC_PARAMS.vine, tip_friction=0.2),
    )
    path = write_params(tmp_path / "p.yaml", params)
    assert load_params(path) == params
    assert "default" in shipped_params()
    assert load_params("default") == ReplayParams(description=load_params("default").description)
    assert params_path("models/calibration/default.yaml") == params_path("default")
    d = ReplayParams()
    assert d.scale == DEFAULT_SCALE and d.clearance / d.scale == pytest.approx(6.0)
    assert d.vine.max_length == 120 * d.vine.segment_length  # set, not a parameter
    assert parse_scale("1/150") == 1 / 150 and parse_scale(0.01) == 0.01


def test_parameters_at_another_scale_keep_every_length_in_units():
    p = ReplayParams()
    q = p.at_scale(2 * p.scale)
    assert q.vine.robot_radius == pytest.approx(2 * p.vine.robot_radius)
    assert q.vine.segment_length == pytest.approx(2 * p.vine.segment_length)
    assert q.vine.growth_increment == pytest.approx(2 * p.vine.growth_increment)
    assert q.wall_half_thickness == pytest.approx(2 * p.wall_half_thickness)
    # the declared length scale follows, and with it every tolerance (max_penetration too)
    assert p.vine.length_scale == 1.0 and q.vine.length_scale == pytest.approx(2.0)
    assert q.sim.max_penetration == p.sim.max_penetration
    assert q.sim.penetration_for(q.vine) == pytest.approx(2 * p.sim.penetration_for(p.vine))
    # the strain energy of a joint configuration is unchanged: gamma1 * f, gamma2 * f^3
    assert q.vine.gamma1 == pytest.approx(2 * p.vine.gamma1)
    assert q.vine.gamma2 == pytest.approx(8 * p.vine.gamma2)
    assert q.vine.tip_friction == p.vine.tip_friction and q.sim.tolerance == p.sim.tolerance
    assert p.at_scale(p.scale) is p


def test_bad_parameter_files_are_one_line_errors_naming_the_key(tmp_path):
    cases = {
        "vine:\n  robot_radius: -1\n": "vine.robot_radius must be > 0",
        "vine:\n  max_length: 3\n": "vine.max_length: not a parameter",
        "vine:\n  radius: 1\n": "vine.radius: unknown key",
        "walls: 1\n": "walls: unknown key",
        "sim:\n  max_substeps: 0.5\n": "sim.max_substeps must be an integer",
        "scale: 1/0\n": "scale must be a number > 0",
        "contact: capsules\n": "contact must be one of ['ends', 'chords']",
        "wall_half_thickness: 0\n": "wall_half_thickness must be > 0",
        "vine: [1, 2]\n": "vine must be a mapping",
        "": "the parameter file is empty",
        "vine: {robot_radius: 1\n": "invalid YAML",
    }
    for i, (text, message) in enumerate(cases.items()):
        path = tmp_path / f"p{i}.yaml"
        path.write_text(text)
        with pytest.raises(ValueError) as exc:
            load_params(path)
        line = str(exc.value)
        assert "\n" not in line and line.startswith(str(path)) and message in line, line
    with pytest.raises(ValueError, match="names no shipped parameter file"):
        load_params(tmp_path / "none.yaml")


# --- geometry -----------------------------------------------------------------------------


def test_backbone_distances_and_chord_crossings_of_the_trial_bodies():
    line = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]])
    d = polyline_distances(np.array([[5.0, 2.0], [12.0, 5.0], [-3.0, 4.0]]), line)
    assert d.tolist() == [2.0, 2.0, 5.0]

    def crossings(walls=(), circles=(), h=0.25):
        trial = Trial("t", (line, line), (0.0, 1.0), walls=tuple(walls), circles=tuple(circles))
        return chord_crossings(line, *bodies(trial, h))  # the test a replay makes

    assert crossings(walls=[(5.0, -1.0, 5.0, 1.0)]) == 1
    assert crossings(walls=[(5.0, 0.5, 5.0, 1.0)]) == 0  # its end 0.5 from the chord
    assert crossings(walls=[(5.0, 0.5, 5.0, 1.0)], h=0.6) == 1  # its body reaches it
    assert crossings(walls=[(9.0, 5.0, 11.0, 5.0), (0, -1, 12, 11)]) == 2
    assert crossings(circles=[(5.0, 1.0, 1.5), (20.0, 0.0, 1.0)]) == 1


# --- the replay ---------------------------------------------------------------------------


def test_a_synthetic_trial_replays_within_0_05_percent_of_its_length(tmp_path, synthetic):
    trial = read_diffvine(write_diffvine(tmp_path / "syn", synthetic))
    doc = replay_trials([trial], SYNTHETIC_PARAMS, file_format="diffvine")
    rec = doc["trials"][0]
    s = rec["summary"]
    assert s["frames"] == 150 and s["stalled_frames"] == 0 and s["unconverged"] == 0
    assert s["crossing_frames"] == 0 and s["blocked_frames"] == 0 and s["jump_frames"] == 0
    assert s["mean_error_share"] < TOLERANCE and s["max_error_share"] < TOLERANCE
    assert s["final_tip_error_share"] < TOLERANCE
    assert s["final_length"] == pytest.approx(1.67 * 150, rel=TOLERANCE)
    # the base pose is fitted on the straight first frames: the recorded one
    assert rec["base"]["fitted"] and rec["base"]["offset"] < 1e-9
    assert math.isclose(rec["base"]["heading_deg"], math.degrees(0.4), abs_tol=1e-9)
    # the vine touched the wall: the replay had contact to follow
    final = rec["frames"][-1]
    raw = np.load(tmp_path / "syn" / "points.npy")
    n = int(raw[-1, 0, 0])
    # sim_points overlay the file's points as they are (y negated back)
    assert np.hypot(*(np.array(final["sim_points"][-1]) - raw[-1, n])) < TOLERANCE * 250
    straight_tip = np.array(BASE[:2]) + 250.5 * np.array([math.cos(0.4), math.sin(0.4)])
    assert np.hypot(*(synthetic.frames[-1][-1] - straight_tip)) > 30.0


def test_a_replay_at_another_scale_rescales_the_parameters(synthetic):
    unscaled = dataclasses.replace(synthetic, unit=None)  # a video's pixels: no scale
    for scale in (1 / 75, 1 / 300):
        doc = replay_trials([unscaled], SYNTHETIC_PARAMS, scale=scale)
        s = doc["summary"]
        assert doc["scale"] == scale and s["stalled_frames"] == 0
        assert s["mean_error_share"] < TOLERANCE and s["final_tip_error_share"] < TOLERANCE


def test_a_trial_that_records_its_unit_is_replayed_at_it_with_the_parameters_in_metres(
    synthetic,
):
    # The same growth recorded in millimetres: the vine's radius and walls stay in metres.
    mm = dataclasses.replace(
        synthetic,
        frames=tuple(f * (1 / 150) / 1e-3 for f in synthetic.frames),
        walls=tuple(tuple(v * (1 / 150) / 1e-3 for v in w) for w in synthetic.walls),
        base=(BASE[0] / 0.15, BASE[1] / 0.15, BASE[2]),
        unit=1e-3,
    )
    params = dataclasses.replace(SYNTHETIC_PARAMS, scale=0.05)  # another camera's scale
    doc = replay_trials([mm], params)
    assert (
        doc["scale"] == 1e-3
        and doc["params"]["vine"] == replay_trials([synthetic], SYNTHETIC_PARAMS)["params"]["vine"]
    )
    assert doc["summary"]["mean_error_share"] < TOLERANCE
    with pytest.raises(ValueError, match=r"trial syn\w*: it records 0.001 m per unit, and scale"):
        replay_trials([mm], params, scale=1 / 150)


def test_a_wall_the_recorded_vine_passed_stalls_the_replay():
    free = synthetic_trial(walls=(), final_length=1.0, frames=40, base=(0.0, 0.0, 0.0))
    # head-on across the straight vine's path at 120 units: the tip stalls against it
    blocked = dataclasses.replace(free, walls=((120.0, -40.0, 120.0, 40.0),))
    doc = replay_trials([blocked], SYNTHETIC_PARAMS, fit=False)
    frames = doc["trials"][0]["frames"]
    reach = 120.0 - (0.05 + 0.02) * 150  # the wall's centre line less the clearance, units
    assert frames[-1]["sim_length"] == pytest.approx(reach, abs=0.2)
    assert frames[-1]["stalled"] and frames[-1]["length"] == pytest.approx(150.0, rel=1e-3)
    stalled = [f["stalled"] for f in frames]
    first = stalled.index(True)
    assert all(stalled[first:]) and frames[first]["length"] > reach / 0.98
    assert doc["summary"]["trials_stalled"] == 1


def test_a_tip_that_moves_farther_than_its_growth_allows_is_a_jump():
    free = synthetic_trial(walls=(), final_length=1.0, frames=40, base=(0.0, 0.0, 0.0))
    setup = set_up(dataclasses.replace(free, walls=((120.0, -40.0, 120.0, 40.0),)),
                   SYNTHETIC_PARAMS, fit=False)  # fmt: skip
    # free: the growth (2 units) plus 1 cm of the length scale (1.5 units at 1/150)
    assert not jumped(setup, np.array([50.0, 0.0]), np.array([53.4, 0.0]), 2.0, False)
    assert jumped(setup, np.array([50.0, 0.0]), np.array([53.6, 0.0]), 2.0, False)
    # touching the wall (its centre line less the clearance of 10.5 units): a slide of
    # 2 sqrt(1 + mu^2) / mu = 6.96 units at mu = 0.3, plus the same 1.5
    at = np.array([109.5, 0.0])
    assert not jumped(setup, at, at + [0.0, 8.4], 2.0, False)
    assert jumped(setup, at, at + [0.0, 8.6], 2.0, False)
    assert not jumped(setup, np.array([50.0, 0.0]), np.array([50.0, 8.4]), 2.0, True)  # blocked


def test_set_up_refuses_a_trial_the_simulator_cannot_hold(synthetic):
    over_base = dataclasses.replace(synthetic, walls=((10.0, -10.0, 14.0, -4.0),))
    with pytest.raises(ValueError, match=r"^trial synthetic: obstacles\[0\] covers the base"):
        set_up(over_base, SYNTHETIC_PARAMS)
    short = dataclasses.replace(
        SYNTHETIC_PARAMS, vine=VineConfig(segment_length=0.01, max_length=1.2)
    )
    with pytest.raises(ValueError, match="needs more than 120 segments of 0.01 m"):
        set_up(synthetic, short)
    # the parameters scale with the scale, but the world (10 m about the base) does not
    with pytest.raises(ValueError, match=r"obstacles\[0\] ends must lie within \|x\|"):
        set_up(dataclasses.replace(synthetic, unit=None), SYNTHETIC_PARAMS, scale=1 / 10)


# --- the command --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def written(tmp_path_factory, synthetic):
    """The synthetic trial as a DiffVine folder, and the parameters it was recorded with."""
    root = tmp_path_factory.mktemp("trials")
    write_diffvine(root / "trials" / "syn", synthetic)
    write_params(root / "params.yaml", SYNTHETIC_PARAMS)
    return root


def test_replay_command_reads_diffvine_trials_and_writes_json_table_and_figure(written, capsys):
    out = written / "out"
    code, err = cli(
        [
            "replay", "--trials", written / "trials", "--params", written / "params.yaml",
            "--json", out / "r.json", "--table", out / "r.md", "--figure", out / "r.png",
            "--no-progress",
        ],
        capsys,
    )  # fmt: skip
    assert code == 0, err
    doc = json.loads((out / "r.json").read_text())
    assert doc["format"] == "diffvine" and doc["scale"] == 1 / 150
    assert doc["summary"]["mean_error_share"] < TOLERANCE
    frame = doc["trials"][0]["frames"][-1]
    assert set(frame) >= {
        "t", "length", "sim_length", "sim_points", "mean_error", "max_error", "tip_error",
        "mean_error_share", "max_error_share", "tip_error_share", "chord_crossings",
        "stalled", "jumped", "unconverged",
    }  # fmt: skip
    table = (out / "r.md").read_text().splitlines()
    assert table[0].startswith("Replay of `")
    assert "(format diffvine) at 0.00666667 m per unit" in table[0]
    assert table[4].startswith("| syn | 150 | 250.5 | 0.00% |") and table[5].startswith("| all (1)")
    assert (out / "r.png").stat().st_size > 10_000


def test_replay_writes_the_overlay_video_of_npz_trials_with_progress_on_stderr(tmp_path, capsys):
    trial = synthetic_trial(name="short", final_length=0.4, frames=8)
    write_trial(tmp_path / "trials" / "short.npz", trial)
    write_params(tmp_path / "p.yaml", SYNTHETIC_PARAMS)
    code, err = cli(
        [
            "replay", "--trials", tmp_path / "trials", "--format", "npz", "--params",
            tmp_path / "p.yaml", "--json", tmp_path / "r.json", "--video", tmp_path / "r.mp4",
        ],
        capsys,
    )  # fmt: skip
    assert code == 0, err
    assert "replay: " in err and "video: " in err  # the progress bars, on stderr
    import imageio.v2 as imageio

    frames = imageio.mimread(tmp_path / "r.mp4")
    assert len(frames) == 8 + 10 and frames[0].shape == (480, 640, 3)  # last held 0.5 s


def test_replay_command_bad_input_is_one_line_with_exit_code_2(written, tmp_path, capsys):
    trials, params = written / "trials", written / "params.yaml"
    old = tmp_path / "old.json"
    old.write_text("{}")
    bad_params = tmp_path / "bad.yaml"
    bad_params.write_text("vine:\n  gamma3: 1\n")
    cases = [
        (["--trials", tmp_path / "none"], "none: no such folder"),
        (["--trials", trials, "--format", "npz"], "no npz trial"),
        (["--trials", trials, "--scale", "-1"], "--scale: must be a number > 0"),
        (["--trials", trials, "--params", bad_params], "vine.gamma3: unknown key"),
        (["--trials", trials, "--params", "nonesuch"], "names no shipped parameter file"),
        (["--trials", trials, "--table", old], "--table must end in one of ('.md',)"),
        (["--trials", trials, "--figure", tmp_path / "f.jpg"], "--figure must end in one of"),
        (["--trials", trials, "--table", tmp_path / "t.md", "--video", tmp_path], "--video"),
        (["--trials", trials, "--scale", "1/10"], "ends must lie within |x|, |y| <= 10.0 m"),
    ]
    for extra, message in cases:
        code, err = cli(["replay", "--json", old, "--params", params, *extra], capsys)
        assert code == 2 and err.count("\n") == 1 and message in err, (extra, err)
        assert old.read_text() == "{}"  # a failed replay leaves its --json as it was
    code, err = cli(["replay", "--trials", trials, "--json", tmp_path / "x.txt"], capsys)
    assert code == 2 and "--json must end in one of ('.json',)" in err
    code, err = cli(["replay", "--trials", trials, "--json", old, "--table", old], capsys)
    assert code == 2 and err.count("\n") == 1
    code, _ = cli(["replay", "--trials", trials, "--json", old, "--params", params], capsys)
    assert code == 0 and json.loads(old.read_text())["summary"]["trials"] == 1  # replaced
