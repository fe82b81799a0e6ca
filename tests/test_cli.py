import json
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from vine_mujoco.cli import main

SCRIPT = Path(sys.executable).parent / "vine-mujoco"


def run(*args, timeout=120):
    return subprocess.run(
        [str(SCRIPT), *args], capture_output=True, text=True, timeout=timeout, check=False
    )


@pytest.mark.parametrize("sub", [[], ["shape"], ["fidelity"], ["export-model"]])
def test_every_subcommand_has_help(sub):
    out = run(*sub, "--help")
    assert out.returncode == 0
    assert "usage: vine-mujoco" in out.stdout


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
        (["--length", "-3", "--kappa", "1"], "length"),
        (["--length", "nan", "--kappa", "1"], "length"),
        (["--length", "3", "--kappa", "1", "--segments", "0"], "segments"),
        (["--length", "3", "--kappa", "1", "--gamma1", "0"], "gamma1"),
        (["--length", "3", "--kappa", "1", "--gamma2", "-1"], "gamma2"),
        (["--length", "3", "--kappa", "1", "--robot-radius", "-0.1"], "robot_radius"),
        (["--length", "3", "--kappa", "1", "--obstacle", "0.2", "0", "0.5"], "covers the base"),
        (["--length", "3", "--kappa", "1", "--obstacle", "1", "2", "-0.5"], "radius"),
        (["--length", "3", "--kappa", "1", "--backend", "bullet"], "backend"),
    ],
)
def test_bad_shape_input_is_a_one_line_error_with_exit_code_2(args, word):
    out = run("shape", *args)
    assert out.returncode == 2
    assert word in out.stderr
    assert "Traceback" not in out.stderr
    assert out.stderr.strip().splitlines()[-1].startswith("vine-mujoco")


def test_export_model_writes_loadable_models(tmp_path):
    out = run("export-model", "--out-dir", str(tmp_path))
    assert out.returncode == 0, out.stderr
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
            f"models/{name} is stale: run vine-mujoco export-model"
        )


def test_shipped_models_are_current_and_loadable():
    root = Path(__file__).resolve().parents[1] / "models"
    for name in ("vine_free.xml", "vine_obstacle.xml"):
        m = mujoco.MjModel.from_xml_path(str(root / name))
        d = mujoco.MjData(m)
        mujoco.mj_resetDataKeyframe(m, d, 0)
        mujoco.mj_forward(m, d)
        assert d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number == 0


def test_fidelity_writes_json_and_figure_and_meets_its_targets(tmp_path):
    js, png = tmp_path / "f.json", tmp_path / "f.png"
    out = run("fidelity", "--json", str(js), "--figure", str(png), "--no-progress", timeout=300)
    assert out.returncode == 0, out.stderr
    doc = json.loads(js.read_text())
    assert doc["free"]["cases"] >= 20
    assert set(doc["free"]["tip_error_m"]) == {"median", "max"}
    assert doc["free"]["tip_error_3m_m"]["max"] < 1e-3
    conv = [r["tip_error_m"] for r in doc["convergence"]]
    assert all(a > b for a, b in zip(conv, conv[1:], strict=False))
    c = doc["contact"]
    assert c["cases"] >= 20
    assert set(c["seconds_per_solve"]) == {"mujoco", "reference"} and c["speedup"] > 0
    assert c["tip_error_m"]["median"] < 2e-3 and c["tip_error_m"]["max"] < 1e-2
    assert c["shape_error_m"]["max"] < 1e-2
    assert all(r["contacts_mujoco"] > 0 and r["contacts_reference"] > 0 for r in c["rows"])
    both = [r for r in c["rows"] if r["obstacles_touched_reference"] == 2]
    assert len(both) >= 4 and all(r["obstacles_touched_mujoco"] == 2 for r in both)
    w = doc["walls"]  # walls alone and with circles, both directions, light and heavy
    assert w["cases"] >= 20
    on_two = [r for r in w["rows"] if r["obstacles_touched_reference"] == 2]
    assert len(on_two) >= 6 and all(r["obstacles_touched_mujoco"] == 2 for r in on_two)
    assert w["tip_error_m"]["median"] < 2e-3 and w["tip_error_m"]["max"] < 1e-2
    assert all(r["contacts_mujoco"] > 0 and r["contacts_reference"] > 0 for r in w["rows"])
    assert {r["kappa"] > 0 for r in w["rows"]} == {True, False}
    assert png.stat().st_size > 10_000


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
