"""VineNav3D-v0: the spaces, the checkers, the actions' rates, the reward, goals, a golden run."""

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import vine_mujoco  # noqa: F401  (registers the ids)
from vine_mujoco.config.obstacles3d import BasePose3D, Box, Cylinder, Sphere
from vine_mujoco.config.scene3d import RandomScene3D, Scene3D, write_scene3d
from vine_mujoco.config.task3d import Nav3DConfig
from vine_mujoco.envs import ENV3D_ID, VineNav3DEnv
from vine_mujoco.envs.spaces3d import ACTIONS3D, action_deltas3d
from vine_mujoco.reference.kinematics3d import arc_points

POST = Cylinder(1.6, 0.5, -1.0, 1.6, 0.5, 1.0, 0.3)
BALL = Sphere(2.2, -0.6, 0.4, 0.3)
GOLDEN_ACTIONS = [9] * 4 + [3] * 6 + [5] * 6 + [15] * 4
"""Straight on, then +k1 while growing, then +k1 -k2, then -k2: onto the post and along it."""
GOLDEN_TIPS = [
    (1.099977845436, 0.006049938892, 0.000000000000),  # 9, 0 contacts
    (1.199971232208, 0.007199913678, 0.000000000000),  # 9, 0 contacts
    (1.299963417808, 0.008449881215, 0.000000000000),  # 9, 0 contacts
    (1.399954303659, 0.009799838900, 0.000000000000),  # 9, 0 contacts
    (1.499494164332, 0.033743983450, 0.000000000000),  # 3, 0 contacts
    (1.598294964669, 0.063965529769, 0.000000000000),  # 3, 0 contacts
    (1.695992781966, 0.101030376564, 0.000000000000),  # 3, 0 contacts
    (1.792140983453, 0.145481216276, 0.000000000000),  # 3, 0 contacts
    (1.886203937861, 0.197828388490, 0.000000000000),  # 3, 0 contacts
    (1.982523022540, 0.225605877694, 0.000000000000),  # 3, 1 contacts
    (2.077560572179, 0.254589282625, -0.043574965694),  # 5, 1 contacts
    (2.169717625159, 0.287950142318, -0.095179928652),  # 5, 1 contacts
    (2.258059856853, 0.326142600912, -0.155188226978),  # 5, 1 contacts
    (2.341498589446, 0.369582626244, -0.223900852692),  # 5, 1 contacts
    (2.418782491659, 0.418636016027, -0.301522711354),  # 5, 1 contacts
    (2.488497083767, 0.473605027023, -0.388131819458),  # 5, 1 contacts
    (2.579250400814, 0.502415677856, -0.419563417637),  # 15, 1 contacts
    (2.670760110460, 0.527982647049, -0.452386289932),  # 15, 1 contacts
    (2.763167252176, 0.549727502844, -0.486625127274),  # 15, 1 contacts
    (2.856578573054, 0.567060235588, -0.522293710390),  # 15, 1 contacts
]
"""Recorded by this env (vine_mujoco 0.15 + issue 34's env) with POST and BALL, goal (3, 0, 1)."""


@pytest.mark.parametrize(
    "kwargs", [{}, {"action_space": "continuous"}, {"obstacles": (POST, BALL)}]
)
def test_both_checkers_pass(kwargs):
    check_env(VineNav3DEnv(**kwargs), skip_render_check=True)
    sb3_check_env(VineNav3DEnv(**kwargs), warn=True)


def test_the_registered_id_is_the_3d_env_with_100_steps():
    env = gym.make(ENV3D_ID)
    assert isinstance(env.unwrapped, VineNav3DEnv) and env.spec.max_episode_steps == 100
    assert env.action_space == gym.spaces.Discrete(26)
    assert env.observation_space.shape == (32,)
    cont = gym.make(ENV3D_ID, action_space="continuous", surfaces=2)
    assert cont.action_space == gym.spaces.Box(-1, 1, (3,), np.float32)
    assert cont.observation_space.shape == (24,)


def test_the_discrete_actions_are_the_rate_table_and_the_box_corners_give_them():
    c = Nav3DConfig()
    steer = {0: 0.02, 1: 0.0, 2: -0.02}  # curvature_rate * dt per component
    for a, (s1, s2, g) in enumerate(ACTIONS3D[:18]):
        i, j, grow = a // 6, (a // 2) % 3, a % 2
        assert (s1, s2, g) == ((1, 0, -1)[i], (1, 0, -1)[j], grow)
        ds, dk = action_deltas3d(c, a, 1.0, (0.0, 0.0))
        assert ds == pytest.approx(0.1 * grow) and dk == pytest.approx((steer[i], steer[j]))
        assert action_deltas3d(c, (s1, s2, 2.0 * g - 1.0), 1.0, (0.0, 0.0)) == (ds, dk)
    # the planar env's six actions, in its order, are j = 1
    planar = [(1, 0), (1, 1), (0, 0), (0, 1), (-1, 0), (-1, 1)]
    assert [ACTIONS3D[a][::2] for a in (2, 3, 8, 9, 14, 15)] == planar


def test_a_fine_action_steers_one_component_by_half_the_rate():
    c = Nav3DConfig()
    half = 0.5 * c.curvature_rate * c.dt  # 0.01 1/m
    fine = [(half, 0.0), (-half, 0.0), (0.0, half), (0.0, -half)]
    assert len(ACTIONS3D) == 26
    k = (0.37, -0.21)
    for a in range(18, 26):
        m, grow = (a - 18) // 2, a % 2
        s1, s2, g = ACTIONS3D[a]
        assert g == grow and (s1 * c.curvature_rate * c.dt, s2 * c.curvature_rate * c.dt) == fine[m]
        ds, dk = action_deltas3d(c, a, 1.0, k)
        assert ds == pytest.approx(0.1 * grow)
        assert dk == pytest.approx(fine[m], abs=1e-15)
        # the continuous point with one component at +-0.5, the other 0, gives it
        assert action_deltas3d(c, (s1, s2, 2.0 * g - 1.0), 1.0, k) == (ds, dk)
    env = VineNav3DEnv()
    env.reset(seed=0)
    env.step(18)
    env.step(22)
    np.testing.assert_allclose(env.target_curvature, (0.01 + half, half), atol=1e-15)
    assert env.length == 1.0


def test_the_target_stays_in_the_curvature_disk_and_growth_stops_at_s_max():
    c = Nav3DConfig()
    k = (math.sqrt(2.0) - 1e-3, math.sqrt(2.0) - 1e-3)  # just inside the rim
    ds, dk = action_deltas3d(c, 1, 4.95, k)  # +k1, +k2, grow
    assert ds == pytest.approx(0.05)
    new = (k[0] + dk[0], k[1] + dk[1])
    assert math.hypot(*new) == pytest.approx(2.0, abs=1e-12)
    assert new[0] / new[1] == pytest.approx(1.0)  # along the same direction from 0


def test_a_free_vine_is_the_arc_of_its_length_and_target_after_any_actions():
    env = VineNav3DEnv(goal=(3.0, 1.0, 1.0))
    obs, _ = env.reset(seed=1)
    rng = np.random.default_rng(0)
    for _ in range(25):
        obs, reward, _, _, info = env.step(int(rng.integers(18)))
        s, k = float(obs[0]), (float(obs[1]), float(obs[2]))
        np.testing.assert_allclose(info["tip"], arc_points(s, k), atol=1e-3)
        np.testing.assert_allclose(obs[9:12], info["tip"], atol=1e-6)
        np.testing.assert_allclose(obs[6:9], np.subtract(info["goal"], info["tip"]), atol=1e-6)
        assert obs[15] == pytest.approx(np.linalg.norm(obs[6:9]), abs=1e-5)
        assert np.linalg.norm(obs[12:15]) == pytest.approx(1.0, abs=1e-6)
        assert np.all(obs[16::4] == 2.0)  # no obstacle: every surface reads ray_range
        assert reward == info["reward_goal"] + info["reward_distance"]  # exactly
        d = info["distance"]
        assert info["reward_distance"] == pytest.approx(1.0 - math.log1p(d) / math.log1p(0.1))


def test_reaching_the_goal_pays_the_success_term_and_ends_the_episode():
    goal = tuple(arc_points(1.5, (0.01, 0.0)) + [0.0, 0.0, 0.05])
    env = VineNav3DEnv(goal=goal)
    env.reset(seed=0)
    for _ in range(5):
        _, reward, terminated, _, info = env.step(9)  # grow straight on
    assert terminated and info["is_success"] and info["distance"] < 0.1
    assert info["reward_goal"] == 1000.0 and info["reward_distance"] == 0.0 and reward == 1000.0


def test_the_nearest_surfaces_are_observed_in_the_base_frame():
    ball = Sphere(1.0, 0.0, 1.0, 0.3)  # above the start tip (1, 0.005, 0)
    env = VineNav3DEnv(obstacles=(ball, Box(1.0, -1.5, 0.0, 0.2, 0.2, 0.2)), surfaces=2)
    obs, _ = env.reset(seed=0)
    tip = np.asarray(obs[9:12], dtype=float)
    to_centre = np.array(ball.axis[:3]) - tip
    gap = np.linalg.norm(to_centre) - 0.3 - 0.05
    assert obs[16] == pytest.approx(gap, abs=1e-6)
    np.testing.assert_allclose(obs[17:20], to_centre / np.linalg.norm(to_centre), atol=1e-6)
    assert obs[20] == pytest.approx(tip[1] + 1.5 - 0.2 - 0.05, abs=1e-6)  # the box, beside
    np.testing.assert_allclose(obs[21:24], [0.0, -1.0, 0.0], atol=1e-6)
    # the same scene turned and moved with the base observes the same
    base = BasePose3D(0.5, -0.2, 0.3, heading=(0.0, 1.0, 0.0))  # heading +y: x -> y, y -> -x
    moved = (Sphere(0.5, -0.2 + 1.0, 0.3 + 1.0, 0.3), Box(0.5 + 1.5, 0.8, 0.3, 0.2, 0.2, 0.2))
    turned = VineNav3DEnv(obstacles=moved, base=base, surfaces=2, goal=(0.5, 1.8, 1.3))
    again, _ = turned.reset(seed=0)
    same = VineNav3DEnv(obstacles=(ball, Box(1.0, -1.5, 0.0, 0.2, 0.2, 0.2)), surfaces=2)
    first, _ = same.reset(options={"goal": (2.0, 0.0, 1.0)})
    np.testing.assert_allclose(again, first, atol=1e-5)


def test_drawn_goals_lie_in_their_ranges_outside_every_safe_zone_and_follow_the_seed():
    big = Sphere(3.0, 0.0, 0.0, 1.0)
    env = VineNav3DEnv(obstacles=(big,), goal_x_range=(1.0, 3.0), goal_y_range=(-1.0, 1.0))
    goals = []
    for seed in range(30):
        _, info = env.reset(seed=seed)
        g = info["goal"]
        assert 1.0 <= g[0] <= 3.0 and -1.0 <= g[1] <= 1.0 and -2.0 <= g[2] <= 2.0
        assert big.surface_distance(g) > 0.05
        goals.append(tuple(g))
    _, info = VineNav3DEnv(
        obstacles=(big,), goal_x_range=(1.0, 3.0), goal_y_range=(-1.0, 1.0)
    ).reset(seed=29)
    assert tuple(info["goal"]) == goals[-1] and len(set(goals)) == 30


def test_random_scenes_are_drawn_each_reset_from_the_env_seed():
    spec = RandomScene3D(spheres=(2, 2), posts=(1, 1), boxes=(1, 1))
    env = VineNav3DEnv(random_scene=spec)
    env.reset(seed=4)
    first = env.sim.obstacles
    env.reset()
    assert env.sim.obstacles != first and len(first) == 4
    again = VineNav3DEnv(random_scene=spec)
    again.reset(seed=4)
    assert again.sim.obstacles == first


def test_a_fixed_action_sequence_gives_the_recorded_tips():
    env = VineNav3DEnv(obstacles=(POST, BALL), goal=(3.0, 0.0, 1.0))
    env.reset(seed=0)
    touched = []
    for a, golden in zip(GOLDEN_ACTIONS, GOLDEN_TIPS, strict=True):
        _, _, _, _, info = env.step(a)
        np.testing.assert_allclose(info["tip"], golden, rtol=0, atol=1e-9)
        touched.append(len(info["contacts"]))
        assert info["settled"]
    assert touched[:9] == [0] * 9 and all(n == 1 for n in touched[9:])  # on the post


def test_a_scene_file_sets_the_obstacles_and_the_base(tmp_path):
    base = BasePose3D(0.0, 0.0, 1.0)
    path = write_scene3d(tmp_path / "s.yaml", Scene3D((POST,), base))
    env = VineNav3DEnv(scene=path)
    assert env.config.obstacles == (POST,) and env.config.base == base


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"backend": "bullet"}, "backend must be one of"),
        ({"render_mode": "human"}, "VineNav3D has no human mode"),
        ({"render_mode": "ansi"}, r"render_mode must be one of \[.rgb_array.\] or None"),
        ({"width": 8}, r"width must be an integer in \[16, 1280\]"),
        ({"kappa0": 0.1}, "unknown VineNav3DEnv options"),
        ({"k0": (3.0, 0.0)}, "k0 must have"),
        ({"dt": -1.0}, "dt must be > 0"),
        ({"goal": (1.0, 2.0)}, r"goal must be \(x, y, z\)"),
        ({"goal": (1.6, 0.5, 0.0), "obstacles": (POST,)}, "safe zone"),
        ({"obstacles": ((1.0, 2.0, 0.5),)}, "must be a Sphere, a Cylinder or a Box"),
        ({"surfaces": 0}, "surfaces must be"),
    ],
)
def test_bad_options_are_one_line_errors(kwargs, message):
    with pytest.raises(ValueError, match=message) as exc:
        VineNav3DEnv(**kwargs)
    assert "\n" not in str(exc.value)


def test_bad_actions_and_steps_before_reset_are_refused():
    env = VineNav3DEnv()
    with pytest.raises(gym.error.ResetNeeded):
        env.step(9)
    env.reset(seed=0)
    for bad in (26, -1, 1.5, (0, 1)):
        with pytest.raises(ValueError, match="integer in 0..25"):
            env.step(bad)
    cont = VineNav3DEnv(action_space="continuous")
    cont.reset(seed=0)
    with pytest.raises(ValueError, match=r"\[-1, 1\]\^3"):
        cont.step(np.array([0.0, 1.5, 0.0]))
    with pytest.raises(ValueError, match="3 numbers"):
        cont.step(np.array([0.0, 1.0]))


def test_a_short_dqn_run_trains_on_the_3d_env():
    from stable_baselines3 import DQN

    env = gym.make(ENV3D_ID, goal=(3.0, 1.0, 1.0))
    model = DQN("MlpPolicy", env, learning_starts=100, train_freq=4, seed=0, verbose=0)
    model.learn(total_timesteps=300)
    assert model.num_timesteps == 300 and model._n_updates > 0
    action, _ = model.predict(env.reset(seed=0)[0], deterministic=True)
    assert env.action_space.contains(int(action))
