import argparse
import json
import re
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from tests.helpers import cli
from vine_mujoco.cli import build_parser, main
from vine_mujoco.cli.common import name_options, option_names
from vine_mujoco.validation.fidelity import contact_cases, wall_cases

SCRIPT = Path(sys.executable).parent / "vine-mujoco"


def run(*args, timeout=120):
    return subprocess.run(
        [str(SCRIPT), *args], capture_output=True, text=True, timeout=timeout, check=False
    )


def _subcommands() -> dict[str, argparse.ArgumentParser]:
    """The real parser's subcommands, by name (no hand-written list)."""
    parser = build_parser()
    (action,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return dict(action.choices)


SUBCOMMANDS = _subcommands()


def test_the_installed_script_has_help():
    out = run("--help")
    assert out.returncode == 0 and "usage: vine-mujoco" in out.stdout
    for name in SUBCOMMANDS:
        assert name in out.stdout


def test_the_cli_tells_its_version(capsys):
    from vine_mujoco import __version__

    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0 and capsys.readouterr().out == f"vine-mujoco {__version__}\n"


@pytest.mark.parametrize("name", sorted(SUBCOMMANDS))
def test_every_subcommands_help_works(name, capsys):
    with pytest.raises(SystemExit) as exit_:
        main([name, "--help"])
    assert exit_.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith(f"usage: vine-mujoco {name}") and "options:" in out


def test_every_option_of_every_subcommand_has_help():
    missing = [
        f"{name} {action.option_strings[0]}"
        for name, sub in SUBCOMMANDS.items()
        for action in sub._actions
        if action.option_strings and not (action.help and action.help != argparse.SUPPRESS)
    ]
    assert missing == []


def test_a_subcommands_help_names_only_its_own_options():
    # another command's option is named with that command ("evaluate --scenes")
    foreign = []
    for name, sub in SUBCOMMANDS.items():
        own = {o for a in sub._actions for o in a.option_strings}
        texts = [sub.description or ""] + [a.help or "" for a in sub._actions]
        for text in texts:
            for m in re.finditer(r"(\S+ )?(--[a-z][a-z0-9-]*[a-z0-9])", text):
                before, option = (m.group(1) or "").strip().lstrip("("), m.group(2)
                if option not in own and before not in SUBCOMMANDS:
                    foreign.append(f"{name}: {option} in {text[:60]!r}")
    assert foreign == []
    assert "--scenario" not in SUBCOMMANDS["shape"].format_help()
    assert "--scenario obstacle" in SUBCOMMANDS["evaluate"].format_help()


@pytest.mark.parametrize("backend", ["mujoco", "analytic", "reference"])
def test_shape_json_has_the_documented_fields(backend, capsys):
    code = main(
        [
            "shape",
            "--length",
            "3",
            "--kappa",
            "1",
            "--obstacle",
            "1",
            "2",
            "0.5",
            "--segments",
            "30",
            "--backend",
            backend,
            "--json",
        ]
    )
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc) == {"backend", "tip", "points", "curvatures", "contacts"}
    assert doc["backend"] == {"reference": "analytic"}.get(backend, backend)  # one vocabulary
    assert len(doc["points"]) == 31 and len(doc["curvatures"]) == 30
    assert doc["tip"] == doc["points"][-1]
    np.testing.assert_allclose(doc["tip"], [1.5485, 1.9591], atol=2e-3)
    assert len(doc["contacts"]) == 1 and doc["contacts"][0]["obstacle"] == 0


@pytest.mark.parametrize(
    "args, word",
    [
        (["--length", "-3", "--kappa", "1"], "--length must be > 0"),
        (["--length", "nan", "--kappa", "1"], "argument --length: expected a finite number"),
        (["--length", "3", "--kappa", "1", "--segments", "0"], "--segments must be"),
        (["--length", "3", "--kappa", "1", "--gamma1", "0"], "--gamma1 must be > 0"),
        (["--length", "3", "--kappa", "1", "--gamma2", "-1"], "--gamma2 must be > 0"),
        (["--length", "3", "--kappa", "1", "--robot-radius", "-0.1"], "--robot-radius must be"),
        (["--length", "3", "--kappa", "1", "--ramp-steps", "0"], "--ramp-steps must be"),
        (["--length", "3", "--kappa", "1", "--obstacle", "0.2", "0", "0.5"], "covers the base"),
        (["--length", "3", "--kappa", "1", "--obstacle", "1", "2", "-0.5"], "radius"),
        (["--length", "3", "--kappa", "1", "--backend", "bullet"], "backend"),
    ],
)
def test_bad_shape_input_is_a_one_line_error_with_exit_code_2(args, word, capsys):
    code, err = cli(["shape", *args], capsys)  # the installed script's exit path: test_training
    assert code == 2
    assert word in err
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1 and err.startswith("vine-mujoco")


def test_export_model_writes_loadable_models(tmp_path):
    assert main(["export-model", "--out-dir", str(tmp_path)]) == 0
    for name in ("vine_free.xml", "vine_obstacle.xml"):
        m = mujoco.MjModel.from_xml_path(str(tmp_path / name))
        assert m.key("current").id == 0
    m = mujoco.MjModel.from_xml_path(str(tmp_path / "vine_obstacle.xml"))
    assert m.body("obstacle_0").id >= 0


def test_shipped_models_equal_what_export_model_writes_now(tmp_path):
    root = Path(__file__).resolve().parents[1] / "models"
    assert main(["export-model", "--out-dir", str(tmp_path)]) == 0
    for name in ("vine_free.xml", "vine_obstacle.xml"):
        assert (root / name).read_text() == (tmp_path / name).read_text(), (
            f"models/{name} is stale: run vine-mujoco export-model --out-dir models"
        )


def test_shipped_models_are_current_and_loadable():
    root = Path(__file__).resolve().parents[1] / "models"
    for name in ("vine_free.xml", "vine_obstacle.xml"):
        m = mujoco.MjModel.from_xml_path(str(root / name))
        d = mujoco.MjData(m)
        mujoco.mj_resetDataKeyframe(m, d, 0)
        mujoco.mj_forward(m, d)
        assert d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number == 0


def test_fidelity_writes_json_and_figure_and_meets_its_targets(tmp_path, capsys):
    # --quick: every contact and wall scene once, in alternating bending directions
    js, png = tmp_path / "f.json", tmp_path / "f.png"
    args = ["--quick", "--json", js, "--figure", png, "--no-progress"]
    code, err = cli(["fidelity", *args], capsys)
    assert code == 0, err
    doc = json.loads(js.read_text())
    assert doc["quick"] is True
    assert doc["free"]["cases"] >= 20
    assert set(doc["free"]["tip_error_m"]) == {"median", "max"}
    assert doc["free"]["tip_error_3m_m"]["max"] < 1e-3
    conv = [r["tip_error_m"] for r in doc["convergence"]]
    assert all(a > b for a, b in zip(conv, conv[1:], strict=False))
    c = doc["contact"]
    assert c["cases"] == 15
    assert set(c["seconds_per_solve"]) == {"mujoco", "reference"} and c["speedup"] > 0
    assert c["tip_error_m"]["median"] < 2e-3 and c["tip_error_m"]["max"] < 1e-2
    assert c["shape_error_m"]["max"] < 1e-2
    assert all(r["contacts_mujoco"] > 0 and r["contacts_reference"] > 0 for r in c["rows"])
    both = [r for r in c["rows"] if r["obstacles_touched_reference"] == 2]
    assert len(both) >= 3 and all(r["obstacles_touched_mujoco"] == 2 for r in both)
    w = doc["walls"]  # walls alone and with circles, both directions, light and heavy
    assert w["cases"] == 12
    on_two = [r for r in w["rows"] if r["obstacles_touched_reference"] == 2]
    assert len(on_two) >= 4 and all(r["obstacles_touched_mujoco"] == 2 for r in on_two)
    assert w["tip_error_m"]["median"] < 2e-3 and w["tip_error_m"]["max"] < 1e-2
    assert all(r["contacts_mujoco"] > 0 and r["contacts_reference"] > 0 for r in w["rows"])
    assert {r["kappa"] > 0 for r in w["rows"]} == {True, False}
    assert png.stat().st_size > 10_000


def test_quick_fidelity_takes_every_scene_once_in_alternating_directions():
    for full, quick in ((contact_cases(), contact_cases(True)), (wall_cases(), wall_cases(True))):
        names = [c.name for c in quick]
        assert len(quick) * 2 == len(full) and set(names) <= {c.name for c in full}
        scenes = [n.rsplit(" (", 1)[0] for n in names]
        assert len(set(scenes)) == len(scenes) == len(full) // 2
        assert [n.endswith("(+y)") for n in names] == [k % 2 == 0 for k in range(len(names))]


def test_a_reader_that_leaves_ends_the_command_quietly():
    # `vine-mujoco ... | head`: the pipe's reader is gone before the output is written
    proc = subprocess.Popen(
        [str(SCRIPT), "shape", "--length", "1", "--kappa", "0.5", "--json"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    proc.stdout.close()
    err = proc.stderr.read()
    assert proc.wait(timeout=120) == 141  # 128 + SIGPIPE, as a shell reports it
    assert "Traceback" not in err and "BrokenPipe" not in err


@pytest.mark.parametrize(
    "args, message",
    [
        (["render", "--success-radius", "0"], "--success-radius must be > 0, got 0.0"),
        (["render", "--width", "0"], "--width must be an integer in [16, 1280], got 0"),
        (["render", "--policy", "nope.zip"], "--policy: model file 'nope.zip' does not exist"),
        (["render", "--walled"], "--walled: only with --scenes"),
        (["render", "--scenes", "1", "--goal", "1", "2"], "--scenes: --goal is not allowed"),
        (["evaluate", "--policy", "greedy", "--success-radius", "-1"], "--success-radius must"),
        (["evaluate", "--model", "nope.zip"], "--model: model file 'nope.zip' does not exist"),
        (["evaluate", "--policy", "greedy", "--goals", "nope.csv"], "--goals: file 'nope.csv'"),
        (["evaluate", "--policy", "greedy", "--goals", "GOALS", "--episodes", "2"],
         "--episodes and --goals: the goal set gives one episode per goal"),
        (["evaluate", "--policy", "greedy", "--goal-grid", "5"], "--goal-grid must be in"),
        (["evaluate", "--policy", "greedy", "--goal-grid", "1", "--episodes", "2"],
         "--episodes and --goal-grid"),
        (["evaluate", "--policy", "greedy", "--scene-preset", "clutter"],
         "--scene-preset: only with --scenes"),
        (["evaluate", "--policy", "greedy", "--scenes", "2", "--scene", "paper"],
         "--scenes: --scene is not allowed with it"),
        (["evaluate", "--policy", "greedy", "--scenes", "1", "--scene-preset", "fixed-goal"],
         "--scene-preset: 'fixed-goal' draws no random scenes"),
        (["evaluate", "--policy", "greedy", "--scenes", "1", "--scene-preset", "nope"],
         "--scene-preset: preset must be one of"),
        (["evaluate", "--policy", "greedy", "--scenes", "0"], "--scenes: expected a count"),
        (["evaluate", "--policy", "greedy", "--scenes", "none.yaml"], "none.yaml: cannot read"),
        (["report"], "give at least one of --runs, --fixed-goal"),
        (["report", "--fixed-goal", "nope.json"], "--fixed-goal: evaluation file 'nope.json'"),
        (["report", "--heatmap", "GOALS"], "--heatmap: "),
        (["report", "--runs", "EMPTY"], "--runs: no monitor.csv in"),
        (["report", "--snapshots", "nope.zip"], "--snapshots: model file 'nope.zip'"),
        (["report", "--snapshots", "obstacle", "--snapshot-goal", "1", "2"], "--snapshots: goal"),
        (["report", "--runs", "EMPTY", "--out-dir", "FILE"], "--out-dir: "),
        (["report", "--table", "EMPTY"], "--table: "),
        (["report", "--table", "EMPTY", "--runs", "EMPTY"], "--table: --runs is not allowed"),
        (["report", "--table-out", "t.md", "--runs", "EMPTY"], "--table-out: only with --table"),
    ],
)  # fmt: skip
def test_errors_name_options_as_the_user_typed_them(args, message, tmp_path, capsys):
    (tmp_path / "goals.csv").write_text("x,y\n1,1\n")
    (tmp_path / "FILE").write_text("a file")
    (tmp_path / "empty").mkdir()
    subst = {
        "GOALS": tmp_path / "goals.csv",
        "FILE": tmp_path / "FILE",
        "EMPTY": tmp_path / "empty",
    }
    code, err = cli([subst.get(a, a) for a in args] + ["--no-progress"] * (args[0] != "report"),
                    capsys)  # fmt: skip
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err
    assert err.startswith(f"vine-mujoco {args[0]}: error: ")


def test_library_names_become_the_options_that_set_them():
    args = build_parser().parse_args(["render", "--success-radius", "0.2"])
    names = option_names(args)
    assert name_options("out: cannot write 'x.gif' (disk full)", names) == (
        "--out: cannot write 'x.gif' (disk full)"
    )
    assert name_options("success_radius must be > 0", names) == "--success-radius must be > 0"
    assert name_options("d_max must be > 0", names) == "--success-radius must be > 0"
    assert name_options("--out must end in ('.mp4', '.gif')", names).startswith("--out must")
    for kept in (  # key paths, indexed names, files and prose stay
        "env.vine.gamma1 must be > 0",
        "obstacles[0]: radius must be > 0",
        "/tmp/out: cannot write",
        "the vine touched no obstacle: out of reach",
    ):
        assert name_options(kept, names) == kept
    # an option that defers to the preset counts only when given
    train = option_names(build_parser().parse_args(["train", "--preset", "fixed-goal"]))
    assert name_options("timesteps must be an integer", train) == "timesteps must be an integer"
    assert name_options("preset must be one of", train) == "--preset must be one of"
    given = option_names(build_parser().parse_args(["train", "--preset", "p", "--seed", "2"]))
    assert name_options("seed must be <= 2**32", given) == "--seed must be <= 2**32"


def test_a_presets_own_bad_key_is_not_named_as_an_option(tmp_path, capsys):
    import yaml

    from vine_mujoco.rl.presets import PRESET_DIR

    preset = yaml.safe_load((PRESET_DIR / "fixed-goal.yaml").read_text())
    preset["timesteps"] = "many"
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(preset))
    code, err = cli(["train", "--preset", path, "--out", tmp_path / "run"], capsys)
    assert code == 2 and "timesteps must be an integer" in err and "--timesteps" not in err, err


def test_an_unknown_option_is_told_by_its_subcommand_and_python_m_runs_the_cli(capsys):
    code, err = cli(["evaluate", "--policy", "greedy", "--sucess-radius", "0.1"], capsys)
    assert code == 2 and err.strip() == (
        "vine-mujoco evaluate: error: unrecognized arguments: --sucess-radius 0.1 "
        "(see vine-mujoco evaluate --help)"
    )
    res = subprocess.run(
        [sys.executable, "-m", "vine_mujoco", "shape", "--help"], capture_output=True, text=True
    )
    assert res.returncode == 0 and "--length" in res.stdout
