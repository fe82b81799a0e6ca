"""``vine-mujoco shape --3d`` and ``export-model --3d``: the spatial vine at the command line."""

import json
import math

import mujoco
import numpy as np
import pytest

from tests.helpers import cli
from vine_mujoco.cli import main
from vine_mujoco.config.obstacles3d import Cylinder
from vine_mujoco.config.scene3d import Scene3D, write_scene3d

POST = Cylinder(1.0, 1.0, -1.0, 1.0, 1.0, 1.0, 0.3)


def shape3d(capsys, *args):
    assert main(["shape", "--3d", *map(str, args), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def closed_form_tip(s, k, phi):
    """The issue's free tip: (sin(ks)/k, cos(phi)(1 - cos ks)/k, sin(phi)(1 - cos ks)/k)."""
    c = (1.0 - math.cos(k * s)) / k
    return np.array([math.sin(k * s) / k, math.cos(phi) * c, math.sin(phi) * c])


@pytest.fixture
def post_scene(tmp_path):
    return write_scene3d(tmp_path / "post.yaml", Scene3D((POST,)))


@pytest.mark.parametrize("backend, tol", [("analytic", 1e-12), ("mujoco", 1e-3)])
@pytest.mark.parametrize("phi", [0.0, 0.5, math.pi / 2, -2.0])
def test_the_free_tip_is_the_closed_form_on_both_backends(capsys, backend, tol, phi):
    doc = shape3d(capsys, "--length", 3, "--kappa", 1, "--phi", phi, "--backend", backend)
    assert set(doc) == {"backend", "robot_radius", "tip", "points", "curvatures", "contacts"}
    assert doc["backend"] == backend and doc["robot_radius"] == 0.05
    assert len(doc["points"]) == 39 and len(doc["curvatures"]) == 38
    assert doc["tip"] == doc["points"][-1] and doc["contacts"] == []
    np.testing.assert_allclose(doc["tip"], closed_form_tip(3.0, 1.0, phi), atol=tol)
    # every arc carries the target curvature vector kappa (cos phi, sin phi)
    np.testing.assert_allclose(doc["curvatures"], [[math.cos(phi), math.sin(phi)]] * 38, atol=1e-5)


def test_the_two_backends_agree_against_a_post(capsys, post_scene):
    args = ("--length", 3, "--kappa", 1, "--phi", 0.3, "--scene", post_scene)
    mj = shape3d(capsys, *args, "--backend", "mujoco")
    ref = shape3d(capsys, *args, "--backend", "analytic")
    free = closed_form_tip(3.0, 1.0, 0.3)
    assert np.linalg.norm(np.subtract(ref["tip"], free)) > 0.3  # the post moved the tip
    gap = np.linalg.norm(np.subtract(mj["points"], ref["points"]), axis=1)
    assert gap.max() < 2e-3
    assert [c["obstacle"] for c in mj["contacts"]] == [0]
    assert {c["obstacle"] for c in ref["contacts"]} == {0}
    assert {c["segment"] for c in mj["contacts"]} <= {c["segment"] for c in ref["contacts"]}
    # the contact lies r_r + r_o from the post's axis, on the post's surface
    (point,) = [c["point"] for c in mj["contacts"]]
    assert math.hypot(point[0] - 1.0, point[1] - 1.0) == pytest.approx(0.3, abs=2e-3)


def test_the_summary_line_names_the_3d_tip(capsys):
    args = ["--length", "1", "--kappa", "1", "--phi", "1.2", "--backend", "analytic"]
    assert main(["shape", "--3d", *args]) == 0
    out = capsys.readouterr().out
    x, y, z = closed_form_tip(1.0, 1.0, 1.2)
    assert out.startswith(f"analytic: tip ({x:.4f}, {y:.4f}, {z:.4f}) m, 13 segments, 0 contacts")


@pytest.mark.parametrize(
    "args, word",
    [
        (["--3d", "--length", "3", "--kappa", "1", "--obstacle", "1", "2", "0.5"], "--obstacle"),
        (["--3d", "--length", "3", "--kappa", "1", "--scene", "paper"], "drop --3d"),
        (
            ["--3d", "--length", "3", "--kappa", "1", "--scene", "post3d"],
            "no such scene (shape --3d reads a 3D scene file",
        ),
        (["--length", "3", "--kappa", "1", "--phi", "1"], "--phi: only with --3d"),
        (["--3d", "--length", "3", "--kappa", "1", "--phi", "nan"], "--phi: expected a finite"),
        (["--3d", "--length", "-3", "--kappa", "1"], "--length must be > 0"),
        (["--3d", "--length", "3", "--kappa", "1", "--segments", "0"], "--segments must be"),
        (["--3d", "--length", "3", "--kappa", "1", "--contact", "chords"], "contact must be"),
        (["--3d", "--length", "3", "--kappa", "1", "--scene", "no/such.yaml"], "cannot read"),
    ],
)
def test_bad_3d_shape_input_is_a_one_line_error_with_exit_code_2(capsys, args, word):
    code, err = cli(["shape", *args], capsys)
    assert code == 2
    assert word in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1 and err.startswith("vine-mujoco shape: error")


def test_a_3d_scene_in_planar_shape_is_refused_naming_the_fix(capsys, post_scene):
    code, err = cli(["shape", "--length", "3", "--kappa", "1", "--scene", post_scene], capsys)
    assert code == 2 and "a 3D scene file" in err and "run shape --3d" in err
    assert len(err.strip().splitlines()) == 1


def test_a_bad_3d_scene_entry_is_a_one_line_error(capsys, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("dimension: 3\nobstacles:\n  - circle: [1, 2, 0.5]\n")
    code, err = cli(["shape", "--3d", "--length", "3", "--kappa", "1", "--scene", bad], capsys)
    assert code == 2 and "write a vertical cylinder" in err
    assert len(err.strip().splitlines()) == 1


def keyframe_tip(path):
    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("current").id)
    mujoco.mj_kinematics(model, data)
    return model, data, data.site_xpos[model.site("tip").id].copy()


def test_export_model_3d_writes_a_loadable_named_model_at_the_shape(capsys, tmp_path, post_scene):
    out = tmp_path / "vine3d.xml"
    args = ["--length", "3", "--kappa", "1", "--phi", "0.3", "--scene", str(post_scene)]
    assert main(["export-model", "--3d", *args, "--out", str(out)]) == 0
    assert capsys.readouterr().out.strip() == str(out)
    model, data, tip = keyframe_tip(out)
    n = 38  # ceil(3 / 0.08): the pool holds the active segments only
    assert model.nq == 2 * n and model.ntendon == 2 * (n - 1)
    joints = {model.joint(j).name for j in range(model.njnt)}
    assert joints == {f"joint_{i}_{a}" for i in range(n) for a in (1, 2)}
    tendons = {model.tendon(t).name for t in range(model.ntendon)}
    assert tendons == {f"bend{a}_{i}" for i in range(n - 1) for a in (1, 2)}
    assert model.geom("obstacle_0").type == mujoco.mjtGeom.mjGEOM_CAPSULE
    # the keyframe is the settled shape that shape --3d prints (to the file's six digits)
    doc = shape3d(capsys, *args)
    np.testing.assert_allclose(tip, doc["tip"], atol=1e-5)
    mujoco.mj_forward(model, data)
    assert data.ncon >= 1  # resting on the post


def test_the_exported_vine_in_contact_holds_its_pose_when_stepped(tmp_path, post_scene):
    out = tmp_path / "vine3d.xml"
    args = ["--length", "3", "--kappa", "1", "--phi", "0.3", "--scene", str(post_scene)]
    assert main(["export-model", "--3d", *args, "--out", str(out)]) == 0
    model, data, _ = keyframe_tip(out)
    assert model.opt.timestep == 0.01
    start = data.xpos.copy()
    for _ in range(300):  # 3 s in a viewer
        mujoco.mj_step(model, data)
    assert np.abs(data.xpos - start).max() < 1e-3
    assert data.ncon >= 1 and min(data.contact[i].dist for i in range(data.ncon)) > -1e-3


def test_a_grown_vine_exports_its_partial_tip_segment(tmp_path):
    from vine_mujoco.physics.sim3d import VineSim3D

    sim = VineSim3D([POST], length=2.0)
    sim.step(0.95, (0.9, 0.3))  # 2.95 m: the last of 37 segments is 0.07 m
    model, _, tip = keyframe_tip(sim.export(tmp_path / "grown.xml"))
    assert model.nq == 2 * sim.n_segments == 74
    np.testing.assert_allclose(tip, sim.tip(), atol=1e-5)
    i = sim.model.jnt_qposadr[sim.model.joint("joint_36_1").id]
    assert model.qpos_spring[model.jnt_qposadr[model.joint("joint_36_1").id]] == pytest.approx(
        sim.model.qpos_spring[i], abs=1e-6
    )


@pytest.mark.parametrize(
    "args, word",
    [
        (["--3d"], "--out: required with --3d"),
        (["--3d", "--out", "m.txt"], "--out must end in one of ('.xml',)"),
        (["--3d", "--out", "m.xml", "--out-dir", "d"], "--out-dir is not allowed"),
        (["--out", "m.xml"], "--out: only with --3d"),
        (["--phi", "1"], "--phi: only with --3d"),
        (["--3d", "--out", "m.xml", "--scene", "paper"], "drop --3d"),
    ],
)
def test_bad_export_model_3d_input_is_a_one_line_error(capsys, tmp_path, monkeypatch, args, word):
    monkeypatch.chdir(tmp_path)
    code, err = cli(["export-model", *args], capsys)
    assert code == 2 and word in err and len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []
