"""VineNav3D-v0 on the analytic backend: checkers, agreement with MuJoCo per step, golden run."""

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from tests.test_env3d import BALL, GOLDEN_ACTIONS, POST
from vine_mujoco.config.obstacles3d import Box, Sphere
from vine_mujoco.config.scene3d import RandomScene3D
from vine_mujoco.envs import VineNav3DEnv
from vine_mujoco.reference.vine3d import AnalyticVine3D

GOLDEN_TIPS = [
    (1.099977816801, 0.006049938996, 0.000000000000),  # 9, 0 contacts
    (1.199971200207, 0.007199913600, 0.000000000000),  # 9, 0 contacts
    (1.299963383643, 0.008449880997, 0.000000000000),  # 9, 0 contacts
    (1.399954267115, 0.009799839934, 0.000000000000),  # 9, 0 contacts
    (1.499493801255, 0.033744305072, 0.000000000000),  # 3, 0 contacts
    (1.598293879383, 0.063965873948, 0.000000000000),  # 3, 0 contacts
    (1.695990556606, 0.101030690901, 0.000000000000),  # 3, 0 contacts
    (1.792137124760, 0.145481414212, 0.000000000000),  # 3, 0 contacts
    (1.886197862404, 0.197828312965, 0.000000000000),  # 3, 0 contacts
    (1.982518880904, 0.225593457390, 0.000000000000),  # 3, 1 contacts
    (2.077560693243, 0.254556622367, -0.043574143440),  # 5, 1 contacts
    (2.169724103571, 0.287889675075, -0.095177194258),  # 5, 1 contacts
    (2.258075488385, 0.326046544499, -0.155182130537),  # 5, 1 contacts
    (2.341526823611, 0.369443471881, -0.223889564269),  # 5, 1 contacts
    (2.418828609648, 0.418447069815, -0.301504297339),  # 5, 1 contacts
    (2.488566189116, 0.473360130062, -0.388107909668),  # 5, 1 contacts
    (2.579313960906, 0.502182023010, -0.419539387100),  # 15, 1 contacts
    (2.670814206345, 0.527767698041, -0.452365827209),  # 15, 1 contacts
    (2.763209687518, 0.549539574110, -0.486608430750),  # 15, 1 contacts
    (2.856607160930, 0.566906199135, -0.522280616426),  # 15, 1 contacts
]
"""Recorded by the analytic backend (issue 34's AnalyticVine3D) on test_env3d's golden run."""

CONTACT_RUNS = {
    "post and ball": ((POST, BALL), GOLDEN_ACTIONS),  # 0.26 mm at most (measured)
    "sphere": ((Sphere(1.8, 0.15, 0.1, 0.25),), [9] * 5 + [9, 3] * 5 + [15] * 8 + [8, 2] * 3),
    "box": ((Box(2.0, 0.3, 0.0, 0.2, 0.2, 0.5, 0.3),), [9] * 6 + [3] * 8 + [1] * 6),
}
"""Fixed action sequences into contact; the measured worst tip distances between the
backends are 0.26, 0.25 and 0.49 mm (the box run stalls for 10 steps, then slides off)."""


def rollout(backend: str, actions, **kwargs) -> list[tuple]:
    env = VineNav3DEnv(backend=backend, goal=(3.0, 0.0, 1.0), **kwargs)
    env.reset(seed=0)
    rows = []
    for a in actions:
        obs, _, _, _, info = env.step(a)
        rows.append((obs, info["tip"].copy(), len(info["contacts"]), info["blocked"]))
        assert info["settled"]
    return rows


@pytest.mark.parametrize("kwargs", [{"obstacles": (POST, BALL)}, {"action_space": "continuous"}])
def test_both_checkers_pass_on_the_analytic_backend(kwargs):
    check_env(VineNav3DEnv(backend="analytic", **kwargs), skip_render_check=True)
    sb3_check_env(VineNav3DEnv(backend="analytic", **kwargs), warn=True)


def test_the_env_builds_the_analytic_vine_and_takes_the_alias():
    assert isinstance(VineNav3DEnv(backend="analytic").sim, AnalyticVine3D)
    assert VineNav3DEnv(backend="reference").config.backend == "analytic"


def test_the_backends_agree_step_by_step_without_obstacles():
    actions = [int(a) for a in np.random.default_rng(5).integers(18, size=40)]
    mujoco, analytic = rollout("mujoco", actions), rollout("analytic", actions)
    for (om, tm, _, _), (oa, ta, _, _) in zip(mujoco, analytic, strict=True):
        np.testing.assert_allclose(om[:6], oa[:6], rtol=0, atol=1e-6)  # s, k, rates
        assert np.linalg.norm(tm - ta) < 1e-3  # MuJoCo's chords: O(delta^2)


@pytest.mark.parametrize("name", list(CONTACT_RUNS))
def test_the_backends_agree_step_by_step_in_contact(name):
    obstacles, actions = CONTACT_RUNS[name]
    mujoco = rollout("mujoco", actions, obstacles=obstacles)
    analytic = rollout("analytic", actions, obstacles=obstacles)
    assert any(c for _, _, c, _ in analytic)
    for (_, tm, cm, bm), (_, ta, ca, ba) in zip(mujoco, analytic, strict=True):
        assert (cm, bm) == (ca, ba)  # the same contacts' count, the same stalls
        assert np.linalg.norm(tm - ta) < 1e-3


def test_a_fixed_action_sequence_gives_the_recorded_analytic_tips():
    rows = rollout("analytic", GOLDEN_ACTIONS, obstacles=(POST, BALL))
    for (_, tip, _, _), golden in zip(rows, GOLDEN_TIPS, strict=True):
        np.testing.assert_allclose(tip, golden, rtol=0, atol=1e-9)
    assert [c for _, _, c, _ in rows] == [0] * 9 + [1] * 11


def test_random_scenes_run_on_the_analytic_backend():
    spec = RandomScene3D(spheres=(2, 2), posts=(1, 1), boxes=(1, 1))
    env = VineNav3DEnv(backend="analytic", random_scene=spec)
    env.reset(seed=4)
    assert isinstance(env.sim, AnalyticVine3D) and len(env.sim.obstacles) == 4
    for a in [9, 3, 3, 15, 9]:
        info = env.step(a)[4]
        assert info["settled"] and env.sim.penetration() <= 5e-4
