"""Calibration: recovering a synthetic trial's parameters, the study's resumption, bad input."""

import dataclasses
import json
import math

import optuna
import pytest
from helpers import cli

import vine_mujoco.validation.calibrate_study as study_module
from vine_mujoco.config import VineConfig
from vine_mujoco.config.obstacles import Wall
from vine_mujoco.config.replay_params import ReplayParams, load_params, write_params
from vine_mujoco.config.trial_files import write_trial
from vine_mujoco.validation.calibrate import (
    CROSSING_PENALTY,
    objective,
    parse_indices,
    score,
    set_up_calibration,
)
from vine_mujoco.validation.calibrate_run import calibrate
from vine_mujoco.validation.calibrate_space import base_values, parse_fit_params, with_values
from vine_mujoco.validation.trials import synthetic_trial

TAN_TOUCH = 0.5
"""tan of the angle between the straight vine's heading and the steep wall's inward
normal where its tip first touches the wall: the tip slides for a friction below it."""
TRUTH = VineConfig(max_length=1.67, tip_friction=0.3)
"""The vine the synthetic trials are recorded with: clearance 0.05 + 0.02 m = 10.5 units."""
TRUE_CLEARANCE = (TRUTH.robot_radius + 0.02) * 150.0
BASE = ReplayParams(
    vine=VineConfig(segment_length=0.08, robot_radius=0.025, tip_friction=0.6, max_length=9.6),
    wall_half_thickness=0.015,
)
"""The base of the fits: the truth's segments and weights, a clearance of 6 units and a
friction of 0.6, at which the steep wall stalls the tip."""


def _steep_wall() -> Wall:
    """A wall across +x at 1.2 m whose inward normal is atan(TAN_TOUCH) from -x."""
    th = math.atan(TAN_TOUCH)
    dx, dy, half = math.sin(th), math.cos(th), 0.8
    return Wall(1.2 - half * dx, -half * dy, 1.2 + half * dx, half * dy, 0.02)


@pytest.fixture(scope="module")
def trials():
    """Two trials of 30 frames: into the steep wall (fit) and the default slanted one (test)."""
    steep = synthetic_trial(
        name="steep", walls=(_steep_wall(),), vine=TRUTH, frames=30, base=(12.0, -7.0, 0.4)
    )
    slanted = synthetic_trial(name="slanted", vine=TRUTH, frames=30)
    return [steep, slanted]


@pytest.fixture(scope="module")
def folder(tmp_path_factory, trials):
    root = tmp_path_factory.mktemp("calib")
    for k, t in enumerate(trials):
        write_trial(root / "trials" / f"t{k + 1}.npz", t)
    write_params(root / "base.yaml", BASE)
    return root


def _setup(trials, **kw):
    kw.setdefault("fit_params", "clearance,tip_friction")
    return set_up_calibration(trials, "1", "2", BASE, **kw)


def test_calibrate_recovers_the_clearance_of_a_synthetic_trial_with_wall_contact_and_bounds_its_friction(  # noqa: E501
    tmp_path, trials
):
    """The clearance sets how far from the wall the body slides: it is recovered to 0.25
    units (of 10.5). The friction only decides whether the tip slides or stalls, so a
    trial that slides bounds it from above (below TAN_TOUCH, the truth's side) and no
    replay along a recorded schedule sees it below that."""
    c = _setup(trials)
    doc, params = calibrate(c, study="s", storage=str(tmp_path / "s.log"), trials_count=30)
    values = doc["split"]["best"]["values"]
    assert abs(values["clearance"] - TRUE_CLEARANCE) < 0.25
    assert values["tip_friction"] < TAN_TOUCH
    fitted = doc["split"]["replays"]["fitted"]
    assert fitted["fit"]["steep"]["mean_error_share"] < 2e-4
    assert fitted["test"]["slanted"]["mean_error_share"] < 2e-4  # the held-out trial too
    base = doc["split"]["replays"]["base"]["fit"]["steep"]
    assert base["stalled_frames"] > 0 and base["mean_error_share"] > 0.02  # friction 0.6
    above, _ = objective(c, {"clearance": TRUE_CLEARANCE, "tip_friction": 0.55}, ["steep"])
    assert above > 0.02  # a friction past TAN_TOUCH stalls the tip on the steep wall
    assert params.clearance / params.scale == pytest.approx(values["clearance"])
    first = doc["split"]["trials"][0]["values"]  # the study's first trial is the base
    assert first == pytest.approx({k: base_values(BASE)[k] for k in ("clearance", "tip_friction")})


def _numbers(study):
    return [(t.number, t.state.name, t.params, t.value) for t in study.get_trials()]


def test_a_rerun_study_continues_and_an_interrupted_trial_is_queued_again(
    tmp_path, trials, monkeypatch
):
    c = _setup(trials)
    store = str(tmp_path / "s.log")
    calibrate(c, study="s", storage=store, trials_count=3)
    first = _numbers(
        optuna.load_study(study_name="s", storage=study_module.open_storage(store, tmp_path)[0])
    )
    real, calls = study_module.replay_summaries, []

    def interrupt_second(*args, **kw):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*args, **kw)

    monkeypatch.setattr(study_module, "replay_summaries", interrupt_second)
    doc, params = calibrate(c, study="s", storage=store, trials_count=6)
    assert doc["interrupted"] and params is None
    monkeypatch.setattr(study_module, "replay_summaries", real)
    doc, params = calibrate(c, study="s", storage=store, trials_count=6)
    assert not doc["interrupted"] and params is not None
    study = optuna.load_study(study_name="s", storage=study_module.open_storage(store, tmp_path)[0])
    rows = _numbers(study)
    assert rows[:3] == first  # finished trials are kept as they were
    states = [r[1] for r in rows]
    assert states.count("COMPLETE") == 6 and states.count("FAIL") == 1
    failed = next(r for r in rows if r[1] == "FAIL")
    assert any(r[2] == failed[2] and r[1] == "COMPLETE" for r in rows if r[0] > failed[0])
    # a resumed sampler proposes new parameters, not the finished trials' again
    done = [json.dumps(r[2], sort_keys=True) for r in rows if r[1] == "COMPLETE"]
    assert len(set(done)) == len(done)


def test_two_worker_processes_share_one_study_to_its_budget(tmp_path, trials):
    spec = study_module.StudySpec(
        "w", str(tmp_path / "s.log"), _setup(trials), ("steep",), 5, "tpe", 0
    )
    study, interrupted = study_module.run_study(spec, workers=2)
    assert not interrupted
    rows = _numbers(study)
    assert [r[1] for r in rows].count("COMPLETE") in (5, 6)  # the last two may race
    assert len({json.dumps(r[2], sort_keys=True) for r in rows}) == len(rows)  # no trial twice


def test_the_cmaes_sampler_runs_a_study(tmp_path, trials):
    c, store = _setup(trials), str(tmp_path / "s.log")
    doc, params = calibrate(c, study="s", storage=store, trials_count=3, sampler="cmaes")
    assert doc["sampler"] == "cmaes" and params is not None
    assert sum(t["state"] == "COMPLETE" for t in doc["split"]["trials"]) == 3


def test_a_study_with_other_settings_is_refused_naming_the_key(tmp_path, trials):
    store = str(tmp_path / "s.log")
    calibrate(_setup(trials), study="s", storage=store, trials_count=1)
    for kw, key in (
        ({"tip_weight": 0.5}, "tip_weight"),
        ({"fit_params": "clearance"}, "fit_params"),
    ):
        with pytest.raises(ValueError, match=f"study 's': its {key} differs"):
            calibrate(_setup(trials, **kw), study="s", storage=store, trials_count=2)
    with pytest.raises(ValueError, match="its seed differs"):
        calibrate(_setup(trials), study="s", storage=store, trials_count=2, seed=1)


def test_fit_parameters_and_trial_lists_are_checked():
    assert parse_indices("1-2,5", 6, "fit") == (0, 1, 4)
    assert parse_fit_params(None)[0] == "clearance"
    for text, message in (
        ("clearance,stiffness", "unknown parameter 'stiffness'"),
        ("clearance,robot_radius", "clearance sets robot_radius and wall_half_thickness"),
        ("tip_friction,tip_friction", "named twice"),
    ):
        with pytest.raises(ValueError, match=message):
            parse_fit_params(text)
    with pytest.raises(ValueError, match=r"clearance must be in \[2, 12\] units"):
        with_values(BASE, {"clearance": 20.0})
    p = with_values(BASE, {"clearance": 8.0, "segment_length": 4.0, "gamma_ratio": 900.0})
    assert p.clearance / p.scale == pytest.approx(8.0)
    assert p.vine.robot_radius / p.clearance == pytest.approx(0.025 / 0.04)  # the base's split
    assert p.vine.segment_length == pytest.approx(4.0 / 150) and p.vine.max_length == pytest.approx(
        4.8 / 1.5
    )
    assert p.vine.gamma2 / p.vine.gamma1 == pytest.approx(900.0 / 150**2)


def test_calibrate_command_writes_parameters_that_replay_reads_and_reproduces(folder, capsys):
    out = folder / "out"
    out.mkdir()  # a journal's folder must exist (a mistyped shared path is told)
    args = [
        "calibrate", "--trials", folder / "trials", "--format", "npz", "--fit", "1",
        "--test", "2", "--fit-params", "clearance,tip_friction", "--params",
        folder / "base.yaml", "--trials-count", "2", "--storage", out / "s.log",
        "--out", out / "p.yaml", "--json", out / "c.json", "--table", out / "c.md",
        "--leave-one-out",
    ]  # fmt: skip
    code, err = cli(args, capsys)
    assert code == 0, err
    assert "calibrate: " in err  # the progress bar, on stderr
    doc = json.loads((out / "c.json").read_text())
    params = load_params(out / "p.yaml")
    assert params.to_mapping() == doc["params"] and "on trials t1" in params.description
    assert [f["test"] for f in doc["leave_one_out"]] == [["t1"], ["t2"]]
    for f in [doc["split"], *doc["leave_one_out"]]:
        assert sum(t["state"] == "COMPLETE" for t in f["trials"]) >= 2
    table = (out / "c.md").read_text()
    assert "| t1 | fit |" in table and "| t2 | t1 |" in table
    code, err = cli(
        [
            "replay", "--trials", folder / "trials", "--format", "npz", "--params",
            out / "p.yaml", "--json", out / "r.json", "--no-progress",
        ],
        capsys,
    )  # fmt: skip
    assert code == 0, err
    replay = {t["name"]: t["summary"] for t in json.loads((out / "r.json").read_text())["trials"]}
    test = doc["split"]["replays"]["fitted"]["test"]["t2"]
    assert replay["t2"]["mean_error_share"] == test["mean_error_share"]
    assert replay["t2"]["final_tip_error_share"] == test["final_tip_error_share"]


def test_calibrate_command_bad_input_is_one_line_with_exit_code_2(folder, tmp_path, capsys):
    common = [
        "calibrate", "--trials", folder / "trials", "--format", "npz", "--json",
        tmp_path / "c.json", "--trials-count", "1",
    ]  # fmt: skip
    ok = ["--storage", tmp_path / "s.log", "--out", tmp_path / "p.yaml"]
    fit = ["--fit", "1", "--test", "2"]
    txt_store = ["--storage", tmp_path / "s.txt", "--out", tmp_path / "p.yaml"]
    no_folder = ["--storage", tmp_path / "no" / "s.log", "--out", tmp_path / "p.yaml"]
    txt_out = ["--storage", tmp_path / "s.log", "--out", tmp_path / "p.txt"]
    cases = [
        (["--fit", "1", "--test", "1,2", *ok], "fit and test share trial 1 (t1)"),
        (["--fit", "1", "--test", "3", *ok], "--test: trial 3 is out of range"),
        (["--fit", "x", "--test", "2", *ok], "--fit must be trial numbers"),
        ([*fit, "--fit-params", "stiffness", *ok], "unknown parameter"),
        ([*fit, *txt_store], "--storage must be an Optuna RDB URL"),
        ([*fit, *no_folder], "does not exist"),
        ([*fit, *txt_out], "--out must end in"),
        ([*fit, "--tip-weight", "-1", *ok], "--tip-weight must be"),
        ([*fit, "--study", "a/b", *ok], "--study must be a name"),
    ]  # fmt: skip
    for extra, message in cases:
        code, err = cli([*common, *extra], capsys)
        assert code == 2 and err.count("\n") == 1 and message in err, (extra, err)
        assert not (tmp_path / "p.yaml").exists() and not (tmp_path / "c.json").exists()


# --- the parameter file read by shape and by the env ----------------------------------------

FILE_PARAMS = ReplayParams(
    vine=VineConfig(segment_length=0.06, gamma2=0.02, robot_radius=0.03, tip_friction=0.1),
    sim=dataclasses.replace(ReplayParams().sim, max_substeps=300),
)


def test_shape_reads_a_parameter_file_for_its_vine_solver_and_contact(tmp_path, capsys):
    from vine_mujoco.cli import main

    path = write_params(tmp_path / "p.yaml", dataclasses.replace(FILE_PARAMS, contact="chords"))
    capsys.readouterr()
    assert main(["shape", "--length", "1.2", "--kappa", "1", "--params", str(path), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert len(doc["points"]) == 21  # 1.2 m in segments of 0.06 m (the default's: 16)
    code, err = cli(
        ["shape", "--length", "1", "--kappa", "1", "--params", path, "--gamma1", "2"], capsys
    )
    assert code == 2 and err.count("\n") == 1 and "--params: --gamma1 is not allowed" in err


def test_a_presets_env_params_key_sets_the_envs_vine_and_solver(tmp_path):
    import yaml

    from vine_mujoco.rl.presets import PRESET_DIR, preset_from_mapping

    path = write_params(tmp_path / "p.yaml", FILE_PARAMS)
    preset = yaml.safe_load((PRESET_DIR / "fixed-goal.yaml").read_text())
    preset["env"]["params"] = str(path)
    cfg = preset_from_mapping(preset)
    assert cfg.env.vine == dataclasses.replace(FILE_PARAMS.vine, max_length=cfg.env.s_max)
    assert cfg.env.sim.max_substeps == 300
    preset["env"]["vine"] = {"gamma1": 2.0}
    with pytest.raises(ValueError, match="env.params: env.vine is not allowed with it"):
        preset_from_mapping(preset)
    del preset["env"]["vine"]
    write_params(path, dataclasses.replace(FILE_PARAMS, contact="chords"))
    with pytest.raises(ValueError, match="the env collides at segment ends"):
        preset_from_mapping(preset)
    # the shipped default's 4 cm segments make at most 4.8 m: a shorter env takes it
    preset["env"]["params"] = "default"
    with pytest.raises(ValueError, match=r"'default' has vine.segment_length 0.04 m, at most"):
        preset_from_mapping(preset)
    preset["env"]["s_max"] = 4.5
    assert preset_from_mapping(preset).env.vine.max_length == 4.5
    preset["env"]["params"] = "diffvine"  # body tension: replays only
    with pytest.raises(ValueError, match="env.vine.tension_length: the env steers the vine"):
        preset_from_mapping(preset)


def test_the_shipped_diffvine_parameters_are_found_by_name_and_path():
    p = load_params("diffvine")
    assert load_params("models/calibration/diffvine.yaml") == p
    assert "on trials vid1, vid2, vid3" in p.description  # fitted on trials 1-3 only


def test_the_objective_refuses_a_fit_that_crosses_a_wall_jumps_or_stalls():
    row = {"mean_error_share": 0.01, "final_tip_error_share": 0.02}
    counts = {"crossing_frames": 0, "jump_frames": 0, "stalled_frames": 0}
    clean = {"a": {**row, **counts}}
    assert score(clean, 0.5) == pytest.approx(0.02)
    for key in counts:
        bad = {**clean, "b": {**row, **counts, key: 1}}
        assert score(bad, 0.5) == pytest.approx(0.02 + CROSSING_PENALTY)


def test_base_parameters_outside_the_ranges_are_told_on_stderr(trials, capsys):
    from vine_mujoco.cli.calibrate import _note_base_outside

    _note_base_outside(_setup(trials))  # clearance 6 units, friction 0.6: inside
    assert capsys.readouterr().err == ""
    wide = dataclasses.replace(BASE, wall_half_thickness=0.1)  # clearance 18.75 units
    _note_base_outside(dataclasses.replace(_setup(trials), base=wide))
    err = capsys.readouterr().err
    assert "clearance 18.75 not in [2, 12] units" in err and "does not start from them" in err
