"""The compiled 3D settle loop (vine_mujoco.physics.settle3d_loop): when it runs, and that it
gives the Python loop's trajectory to the bit."""

import numpy as np
import pytest

from vine_mujoco.config.obstacles3d import Box, Cylinder, Sphere
from vine_mujoco.envs.nav3d import VineNav3DEnv
from vine_mujoco.physics import libmujoco, settle3d
from vine_mujoco.physics.sim3d import VineSim3D

SCENE = (
    Sphere(1.6, 0.5, 0.2, 0.4),
    Cylinder(2.4, -0.6, -1.0, 2.4, -0.6, 1.0, 0.3),
    Box(3.0, 0.6, -0.3, 0.3, 0.4, 0.3, 0.6),
)


def _python_loop(monkeypatch) -> None:
    """Sims built from now on settle in Python (no warning: the test asks for it)."""
    monkeypatch.setenv(libmujoco.ENV_VAR, "0")
    monkeypatch.setattr(libmujoco, "_warned", True)


def _episode(seed: int, steps: int = 60) -> list[np.ndarray]:
    """Joint angles and observation after every step of a random-action episode in SCENE."""
    env = VineNav3DEnv(obstacles=SCENE, goal=(4.0, 0.0, 0.0))
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    out = []
    for a in rng.integers(18, size=steps):
        obs, _, term, trunc, info = env.step(int(a))
        out += [env.sim.data.qpos.copy(), obs.copy(), np.array([info["substeps"]])]
        if term or trunc:
            break
    return out


def test_the_compiled_3d_settle_runs_here_and_says_why():
    status = libmujoco.status()
    sim = VineSim3D(SCENE, length=1.0)
    assert sim.settle_loop == (libmujoco.COMPILED, status.reason)
    assert VineSim3D(length=1.0, self_contact=True).settle_loop[0] == libmujoco.PYTHON


def test_the_env_var_forces_the_python_3d_loop_and_it_warns(monkeypatch):
    monkeypatch.setenv(libmujoco.ENV_VAR, "0")
    monkeypatch.setattr(libmujoco, "_warned", False)
    with pytest.warns(libmujoco.PythonSettleWarning, match="VINE_MUJOCO_DIRECT=0"):
        sim = VineSim3D(SCENE, length=1.0)
    assert sim.settle_loop[0] == libmujoco.PYTHON


def test_compiled_and_python_3d_loops_take_the_same_trajectory_to_the_bit(monkeypatch):
    compiled = _episode(3)
    cut, creep = [], []
    real_cut, real_extrapolate = settle3d._cut_back, settle3d._extrapolate
    monkeypatch.setattr(settle3d, "_cut_back", lambda *a: cut.append(1) or real_cut(*a))
    monkeypatch.setattr(
        settle3d, "_extrapolate", lambda c: creep.append(len(c)) or real_extrapolate(c)
    )
    _python_loop(monkeypatch)
    python = _episode(3)
    assert len(compiled) == len(python) > 100
    for a, b in zip(compiled, python, strict=True):
        assert np.array_equal(a, b)
    assert len(cut) > 10 and creep  # the episode cut substeps back and looked for creeps


def test_a_logged_settle_runs_the_python_loop_and_lands_where_the_compiled_one_does():
    sim = VineSim3D(SCENE, length=1.0)
    plain = VineSim3D(SCENE, length=1.0)
    sim.substep_log = []
    for _ in range(12):
        a, b = sim.step(0.1, (0.04, 0.0)), plain.step(0.1, (0.04, 0.0))
        assert a == b
        assert np.array_equal(sim.data.qpos, plain.data.qpos)
    assert sim.contacts() and sim.substep_log  # in contact, every substep logged
