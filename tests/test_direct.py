"""The direct calls into libmujoco (vine_mujoco.physics.libmujoco): when they run, and that
they can be trusted when they do."""

import ctypes
import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import mujoco
import numpy as np
import pytest
from packaging.requirements import Requirement

from vine_mujoco.config import PAPER_OBSTACLE
from vine_mujoco.physics import libmujoco
from vine_mujoco.physics.sim import VineSim

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def fresh_probe(monkeypatch):
    """Rerun the checks of the direct path under this test's patches, warn afresh."""
    libmujoco._probe.cache_clear()
    monkeypatch.setattr(libmujoco, "_warned", False)
    monkeypatch.delenv(libmujoco.ENV_VAR, raising=False)
    yield
    libmujoco._probe.cache_clear()


def test_the_pin_admits_only_the_tested_mujoco_line_and_this_is_a_tested_version():
    (pin,) = map(
        Requirement, re.findall(r'"(mujoco[<>=!~ ].*)"', (ROOT / "pyproject.toml").read_text())
    )
    assert all(v in pin.specifier for v in libmujoco.TESTED_MUJOCO)
    assert "4.0.0" not in pin.specifier and "4.1.0" not in pin.specifier
    assert mujoco.__version__ in libmujoco.TESTED_MUJOCO


def test_the_compiled_settle_runs_here_and_says_why():
    status = libmujoco.status()
    assert status.loop == libmujoco.COMPILED and status.direct is not None
    for part in (mujoco.__version__, "tested", "verified", "error guard built"):
        assert part in status.reason
    sim = VineSim(obstacles=[PAPER_OBSTACLE], length=1.0)
    assert sim.settle_loop == (libmujoco.COMPILED, status.reason)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="/proc/self/maps")
def test_the_library_is_the_versioned_file_the_bindings_mapped():
    lib = libmujoco._library(mujoco.__version__)
    assert os.path.basename(lib._name) == f"libmujoco.so.{mujoco.__version__}"
    maps = Path("/proc/self/maps").read_text()
    assert os.path.realpath(lib._name) in maps
    # no other libmujoco is mapped: the bindings' is the only one in the process
    mapped = {line.split()[-1] for line in maps.splitlines() if "libmujoco" in line}
    assert mapped == {os.path.realpath(lib._name)}


@pytest.mark.skipif(shutil.which("cc") is None, reason="needs a C compiler")
def test_the_ncon_offset_is_offsetof_in_mujocos_headers(tmp_path):
    """mujoco.introspect's layout gives what the compiler makes of mjdata.h."""
    include = Path(mujoco.__file__).parent / "include"
    source = tmp_path / "offset.c"
    source.write_text(
        "#include <stddef.h>\n#include <stdio.h>\n#include <mujoco/mujoco.h>\n"
        'int main(void) { printf("%zu %zu", offsetof(mjData, ncon), sizeof(mjData)); }\n'
    )
    subprocess.run(["cc", f"-I{include}", str(source), "-o", str(tmp_path / "offset")], check=True)
    out = subprocess.run([str(tmp_path / "offset")], capture_output=True, text=True, check=True)
    offset, size = map(int, out.stdout.split())
    assert libmujoco.direct().ncon_offset == offset
    assert ctypes.sizeof(libmujoco._struct("mjData", {})) == size


def test_an_untested_mujoco_runs_the_python_loop_and_warns_once(fresh_probe, monkeypatch):
    monkeypatch.setattr(mujoco, "__version__", "4.1.0")
    with pytest.warns(libmujoco.PythonSettleWarning, match="MuJoCo 4.1.0 is untested"):
        sim = VineSim(obstacles=[PAPER_OBSTACLE], length=1.0, kappa=0.7)
    assert sim.settle_loop[0] == libmujoco.PYTHON and sim._stage.direct is None
    with warnings.catch_warnings():
        warnings.simplefilter("error", libmujoco.PythonSettleWarning)
        for _ in range(3):
            sim.step(ds=0.1, dkappa=0.02)
        VineSim(length=1.0).step(ds=0.1)


def test_a_missing_error_guard_runs_the_python_loop(fresh_probe, monkeypatch):
    find_spec = importlib.util.find_spec

    def without_guard(name, *args):
        return None if name == "vine_mujoco.physics._guard" else find_spec(name, *args)

    monkeypatch.setattr(importlib.util, "find_spec", without_guard)
    with pytest.warns(libmujoco.PythonSettleWarning, match="guard .* is not built"):
        sim = VineSim(length=1.0)
    assert sim.settle_loop[0] == libmujoco.PYTHON


@pytest.mark.parametrize(
    "type_name, wrong, reason",
    [
        ("mjtSize", ctypes.c_int32, "does not read the probe"),  # mjData's offsets shift
        ("char", ctypes.c_int16, "mjLogMessage is not this MuJoCo's"),  # the guard's check
    ],
)
def test_a_struct_layout_that_does_not_check_out_gives_no_direct_path(
    fresh_probe, monkeypatch, type_name, wrong, reason
):
    monkeypatch.setitem(libmujoco._SCALARS, type_name, wrong)
    status = libmujoco.status()
    assert status.direct is None and reason in status.reason
    with pytest.warns(libmujoco.PythonSettleWarning, match=reason):
        VineSim(length=1.0)


def test_the_env_var_forces_the_python_loop_read_when_a_model_is_built(fresh_probe, monkeypatch):
    monkeypatch.setenv(libmujoco.ENV_VAR, "0")
    assert libmujoco.direct() is None
    with pytest.warns(libmujoco.PythonSettleWarning, match="VINE_MUJOCO_DIRECT=0"):
        slow = VineSim(length=1.0)
    monkeypatch.setenv(libmujoco.ENV_VAR, "1")
    fast = VineSim(length=1.0)
    assert slow.settle_loop[0] == libmujoco.PYTHON and fast.settle_loop[0] == libmujoco.COMPILED


def test_mujoco_warnings_inside_the_guard_still_reach_mujocos_handler():
    """The guard catches errors only: warnings go on to the handler they went to before."""
    lib = libmujoco.direct()
    model = mujoco.MjModel.from_xml_string(
        """<mujoco><size memory="2K"/><worldbody><geom type="plane" size="5 5 0.1"/>
        <body pos="0 0 0.05"><freejoint/><geom type="box" size="0.1 0.1 0.1"/></body>
        </worldbody></mujoco>"""
    )
    data = mujoco.MjData(model)
    seen = []
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(seen.append)
    try:
        assert lib.guard(lib.mj_step, model._address, data._address) == 0
    finally:
        mujoco.set_mju_user_warning(previous)
    assert seen and "arena memory" in seen[0]
    assert data.warning[mujoco.mjtWarning.mjWARN_CONTACTFULL].number == 1


_PROVOKE = """
import ctypes, json, os, sys
import mujoco
import vine_mujoco.physics.mjcf as mjcf_module
import vine_mujoco.physics.sim as sim_module
import vine_mujoco.physics.stage as stage_module
from vine_mujoco.config import PAPER_OBSTACLE
from vine_mujoco.physics import libmujoco

build_spec = stage_module.build_spec
# MuJoCo's broadphase, not explicit pairs: its stack need in mj_step exceeds the compile's
mjcf_module.pairs_for = lambda *args: False


def small_stack(*args, **kwargs):  # compiles, but mj_step's stack allocation fails
    spec = build_spec(*args, **kwargs)
    spec.memory = 3072
    return spec


out = {}
stage_module.build_spec = small_stack
for loop in ("compiled", "python"):
    if loop == "python":
        os.environ[libmujoco.ENV_VAR] = "0"
    try:
        sim_module.VineSim(obstacles=[PAPER_OBSTACLE], length=1.0, kappa=0.7)
        out[loop] = None
    except mujoco.FatalError as exc:
        out[loop] = str(exc)
del os.environ[libmujoco.ENV_VAR]
stage_module.build_spec = build_spec
# the guard put the thread's log handler back (none: the bindings set theirs per call)
lib = libmujoco._library(mujoco.__version__)
set_tls = lib._mjPRIVATE_setTlsLogHandler
set_tls.argtypes, set_tls.restype = [ctypes.c_void_p], ctypes.c_void_p
out["tls_handler_after"] = set_tls(None)
# and the process goes on: a vine settles, compiled, in contact
sim = sim_module.VineSim(obstacles=[PAPER_OBSTACLE], length=1.0, kappa=0.7)
for _ in range(20):
    sim.step(ds=0.1, dkappa=0.02)
out["after"] = [sim.settle_loop[0], len(sim.contacts())]
print(json.dumps(out))
"""


def test_a_mujoco_error_in_the_compiled_settle_raises_fatal_error_and_the_process_lives_on():
    """Provoked: too small a stack for mj_step. Without the guard MuJoCo would exit()."""
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    env.pop(libmujoco.ENV_VAR, None)
    res = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(_PROVOKE)],
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
        check=False,
    )
    assert res.returncode == 0, res.stdout + res.stderr
    out = json.loads(res.stdout.strip().splitlines()[-1])
    # the compiled loop raised what mujoco.mj_step raises in the Python loop, word for word
    assert out["compiled"] is not None and out["compiled"].startswith(
        "mj_stackAlloc: out of memory"
    )
    assert out["compiled"] == out["python"]
    assert out["tls_handler_after"] is None
    assert out["after"][0] == "compiled" and out["after"][1] > 0


def test_the_guard_reports_the_message_and_a_good_call_after_an_error():
    lib = libmujoco.direct()
    bodies = "".join(
        '<body pos="0.2 0 0"><joint type="hinge"/>'
        '<geom type="capsule" size="0.02" fromto="0 0 0 0.2 0 0"/>'
        for _ in range(20)
    )
    bad = mujoco.MjModel.from_xml_string(
        f'<mujoco><size memory="3K"/><worldbody>{bodies}{"</body>" * 20}</worldbody></mujoco>'
    )
    good = mujoco.MjModel.from_xml_string(
        f"<mujoco><worldbody>{bodies}{'</body>' * 20}</worldbody></mujoco>"
    )
    with pytest.raises(mujoco.FatalError) as expected:
        mujoco.mj_step(bad, mujoco.MjData(bad))
    data = mujoco.MjData(bad)
    assert lib.guard(lib.mj_step, bad._address, data._address) == 1
    assert str(lib.error()) == str(expected.value)
    good_data = mujoco.MjData(good)
    ref = mujoco.MjData(good)
    assert lib.guard(lib.mj_step, good._address, good_data._address) == 0
    mujoco.mj_step(good, ref)
    np.testing.assert_array_equal(good_data.qpos, ref.qpos)


@pytest.mark.parametrize("forced", [False, True])
def test_the_bench_says_which_settle_loop_it_timed_and_why(fresh_probe, monkeypatch, forced):
    from vine_mujoco.validation import bench

    if forced:
        monkeypatch.setenv(libmujoco.ENV_VAR, "0")
    expected = libmujoco.status()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", libmujoco.PythonSettleWarning)
        out = bench._run("mujoco_obstacle", "mujoco", (PAPER_OBSTACLE,), 40, 0)
    assert out["steps_timed"] > 0
    assert (out["settle_loop"], out["settle_loop_reason"]) == (expected.loop, expected.reason)
    assert out["settle_loop"] == (libmujoco.PYTHON if forced else libmujoco.COMPILED)


def test_a_bench_too_short_to_time_a_step_in_contact_is_a_value_error():
    from vine_mujoco.validation.bench import run_bench

    with pytest.raises(ValueError, match="none of the 10 steps of analytic_obstacle"):
        run_bench(steps=10, progress=False)


def test_the_bench_times_steps_whose_growth_is_blocked():
    """A circle straight ahead stalls the tip head-on: the bench redoes such a step with
    the growth it asked for (not the less it grew) and times it like any other."""
    from vine_mujoco.config import Obstacle
    from vine_mujoco.envs import VineNavEnv
    from vine_mujoco.validation import bench

    circle = (Obstacle(2.0, 0.0, 0.3),)
    env = VineNavEnv(backend="mujoco", obstacles=circle, goal=(4.0, 4.0))
    blocked, step = [], env.step

    def noting(action):
        out = step(action)
        blocked.append(out[4]["blocked"])
        return out

    env.step = noting
    records = bench._steps(env, circle, 60, 0, env._backend.sim, seek=True)
    assert sum(blocked) >= 5 and all(r[3] > 0.0 for r in records)  # every step timed bare


@pytest.mark.parametrize("self_contact", [False, True])
def test_contacts_read_from_the_datas_memory_are_the_bindings_records(self_contact):
    """VineSim.contacts (one compiled read of mjData's contacts) against d.contact."""
    from vine_mujoco.config.scene import as_scene
    from vine_mujoco.core.contacts import contact_record

    scene = as_scene("clutter").obstacles
    sim = VineSim(obstacles=scene, length=1.0, kappa=0.3, self_contact=self_contact)
    assert sim._stage.contact_args is not None
    rng = np.random.default_rng(7)
    seen = 0
    for _ in range(150):
        if sim.length > 4.8:
            sim.reset(1.0, float(rng.uniform(-0.5, 0.5)))
        dkappa = 0.2 if self_contact else float(rng.choice([-0.04, 0.0, 0.04]))  # coils
        sim.step(ds=float(rng.choice([0.05, 0.1])), dkappa=dkappa)
        got = sim.contacts()
        st, d = sim._stage, sim.data
        want = []
        for (g1, g2), dist, pos, adr in zip(
            d.contact.geom, d.contact.dist, d.contact.pos, d.contact.efc_address, strict=True
        ):
            force = d.efc_force[adr] if adr >= 0 else 0.0
            seg, ob = st.seg_of_geom, st.obstacle_of_geom
            if g1 in seg and g2 in ob:
                want.append(contact_record(seg[g1], ob[g2], dist, pos, force))
            elif g2 in seg and g1 in ob:
                want.append(contact_record(seg[g2], ob[g1], dist, pos, force))
            elif g1 in seg and g2 in seg:
                a, b = sorted((seg[g1], seg[g2]))
                want.append(contact_record(a, None, dist, pos, force, with_segment=b))
        assert got == want
        seen += len(got)
    assert seen > 30
