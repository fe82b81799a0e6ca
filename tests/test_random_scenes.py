"""Random scenes: the seeded generator, the env drawing a scene per episode, presets."""

import json

import numpy as np
import pytest

from tests.test_training import tiny_preset
from vine_mujoco.config import Obstacle, Wall
from vine_mujoco.config.obstacles import point_axis_distance
from vine_mujoco.config.scene import RandomScene
from vine_mujoco.core.geometry import segment_distance
from vine_mujoco.core.scenes import sample_scene
from vine_mujoco.envs import VineNavEnv
from vine_mujoco.rl.train import train

START = np.array([[0.0, 0.0], [1.0, 0.0]])
PARAMS = RandomScene(circles=(2, 5), walls=(1, 3), passage=0.2)


def _gap(a, b):
    """Least distance between the surfaces of two obstacles (m)."""
    d = segment_distance(np.array([a.axis[:2]]), np.array([a.axis[2:]]), np.array(b.axis))[0]
    return d - a.radius - b.radius


def test_a_random_scene_is_reproducible_and_keeps_its_clearances():
    for seed in range(20):
        scene = sample_scene(PARAMS, np.random.default_rng(seed), START, 0.05)
        again = sample_scene(PARAMS, np.random.default_rng(seed), START, 0.05)
        assert scene == again
        assert 2 <= len(scene.circles) <= 5 and 1 <= len(scene.walls) <= 3
        obs = scene.obstacles
        for k, o in enumerate(obs):
            start = float(np.min(segment_distance(START[:-1], START[1:], np.array(o.axis))))
            assert start - o.radius - 0.05 > 0.05  # clear of the base and the start vine
            assert all(_gap(o, p) >= 0.2 - 1e-12 for p in obs[k + 1 :])  # wide passages
            assert all(0.2 <= o.radius <= 0.5 for o in scene.circles)
            assert all(0.5 <= w.length <= 2.0 + 1e-12 for w in scene.walls)
    scenes = {sample_scene(PARAMS, np.random.default_rng(s), START, 0.05) for s in range(20)}
    assert len(scenes) == 20


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"circles": (3, 1)}, "circles must be"),
        ({"walls": (0, 13)}, "walls must be"),
        ({"radius": (0.0, 0.5)}, "radius must be"),
        ({"wall_length": (1.0, float("nan"))}, r"wall_length\[1\] must be a finite number"),
        ({"passage": -0.1}, "passage must be a finite number >= 0"),
        ({"every": 0}, "every must be an integer >= 1"),
        ({"x_range": (0.0, 12.0)}, "x_range must be"),
    ],
)
def test_bad_random_scene_parameters_are_refused_by_name(kwargs, message):
    with pytest.raises(ValueError, match=message):
        RandomScene(**kwargs)


def test_a_scene_that_cannot_be_placed_is_a_clear_error():
    crowded = RandomScene(circles=(12, 12), radius=(0.5, 0.5), x_range=(1.0, 2.0), y_range=(0, 1))
    with pytest.raises(ValueError, match="cannot place circle"):
        sample_scene(crowded, np.random.default_rng(0), START, 0.05)


def test_the_env_draws_a_scene_every_k_episodes_from_its_seed():
    env = VineNavEnv(random_scene=RandomScene(every=2), reachable_goals_only=True)
    env.reset(seed=5)
    scenes, goals = [env.unwrapped._obstacles], []
    for _ in range(5):
        obs, info = env.reset()
        scenes.append(env._obstacles)
        goals.append((info["goal"], env._obstacles))
    assert scenes[0] == scenes[1] and scenes[2] == scenes[3] and scenes[1] != scenes[2]
    for goal, obstacles in goals:  # reachable goals lie outside every safe zone
        assert all(point_axis_distance(*goal, o) > o.radius + 0.05 for o in obstacles)
    again = VineNavEnv(random_scene=RandomScene(every=2), reachable_goals_only=True)
    again.reset(seed=5)
    assert again._obstacles == scenes[0]
    # a fixed goal is kept clear of every drawn obstacle
    fixed = VineNavEnv(random_scene=RandomScene(circles=(6, 6)), goal=(2.0, 1.0))
    for seed in range(5):
        fixed.reset(seed=seed)
        assert all(point_axis_distance(2.0, 1.0, o) > o.radius + 0.05 for o in fixed._obstacles)
    with pytest.raises(ValueError, match="random_scene or obstacles"):
        VineNavEnv(random_scene=RandomScene(), obstacles=[Obstacle(1.0, 2.0, 0.5)])


def test_a_random_scene_episode_steps_on_both_backends_alike():
    tips = []
    for backend in ("mujoco", "analytic"):
        env = VineNavEnv(backend=backend, random_scene=RandomScene(circles=(3, 3), walls=(2, 2)))
        env.reset(seed=2)
        assert sum(isinstance(o, Wall) for o in env._obstacles) == 2
        for a in [3] * 10 + [1] * 10:
            info = env.step(a)[4]
            assert info["settled"]
        tips.append(info["tip"])
    assert np.hypot(*(tips[0] - tips[1])) < 5e-3


def test_a_preset_trains_on_random_scenes(tmp_path):
    path = tiny_preset(
        tmp_path, scene="random", random_scene={"circles": [1, 3], "walls": [0, 1]}, timesteps=300
    )
    summary = train(str(path), out=tmp_path / "run", progress=False)
    assert summary["timesteps"] == 300
    preset = json.loads((tmp_path / "run" / "config.json").read_text())["preset"]
    assert preset["scene"] == "random" and preset["random_scene"]["circles"] == [1, 3]
    with pytest.raises(ValueError, match="random_scene: set scene: random"):
        train(str(tiny_preset(tmp_path, name="bad", random_scene={"every": 3})), progress=False)


def test_the_scene_observation_reads_ranges_to_walls_and_circles_on_both_backends():
    scene = [Wall(2.5, -1.0, 2.5, 1.0, 0.05), Obstacle(1.0, -1.5, 0.3)]
    views = []
    for backend in ("mujoco", "analytic"):
        env = VineNavEnv(backend=backend, obstacles=scene, observation="scene", kappa0=0.0)
        obs = env.reset(seed=0)[0]
        assert env.observation_space.shape == (25,) and env.observation_space.contains(obs)
        views.append(obs)
    np.testing.assert_allclose(views[0], views[1], atol=1e-4)
    rays = views[0][9:]
    # the two rays straddling the heading (+-11.25 degrees) meet the wall's safe zone
    assert rays[7] == pytest.approx(1.4 / np.cos(np.pi / 16), abs=1e-4)
    assert rays[8] == pytest.approx(1.4 / np.cos(np.pi / 16), abs=1e-4)
    # ray 4 (-78.75 degrees) from (1, 0) enters the circle's safe zone (radius 0.35)
    u = np.array([np.cos(-0.4375 * np.pi), np.sin(-0.4375 * np.pi)])
    proj, c = np.array([0.0, 1.5]) @ u, 1.5**2 - 0.35**2
    assert rays[4] == pytest.approx(-proj - np.sqrt(proj * proj - c), abs=1e-4)
    assert rays[12] == pytest.approx(2.0)  # up (+78.75 degrees): nothing within range


@pytest.mark.parametrize(
    "kwargs",
    [
        {"observation": "scene", "rays": 8, "ray_range": 3.0},
        {"observation": "surfaces", "surfaces": 3, "ray_range": 3.0},
    ],
    ids=["scene", "surfaces"],
)
def test_a_scene_observation_passes_both_checkers_and_round_trips_an_agent(tmp_path, kwargs):
    from gymnasium.utils.env_checker import check_env as gym_check
    from stable_baselines3 import DQN
    from stable_baselines3.common.env_checker import check_env as sb3_check

    from vine_mujoco.rl.agents import agent_env_options

    def make():
        return VineNavEnv(random_scene=RandomScene(), **kwargs)

    gym_check(make(), skip_render_check=True)
    sb3_check(make())
    model = DQN("MlpPolicy", make(), learning_starts=0, seed=0, device="cpu")
    model.save(tmp_path / "m.zip")
    assert agent_env_options(tmp_path / "m.zip") == {"action_space": "discrete", **kwargs}


@pytest.mark.parametrize("observation", ["scene", "surfaces"])
def test_a_mirrored_scene_observation_is_the_observation_of_the_mirrored_scene(observation):
    from gymnasium import spaces

    from vine_mujoco.rl.buffers import MirroredReplayBuffer

    scene = [Wall(2.0, 0.3, 3.0, 1.5, 0.05), Obstacle(1.5, -1.0, 0.3)]
    mirrored = [Wall(2.0, -0.3, 3.0, -1.5, 0.05), Obstacle(1.5, 1.0, 0.3)]
    views = []
    for obstacles, goal, steer in ((scene, (3.0, 1.0), 1), (mirrored, (3.0, -1.0), 5)):
        env = VineNavEnv(obstacles=obstacles, observation=observation, kappa0=0.0, goal=goal)
        env.reset(seed=0)
        for _ in range(5):
            obs = env.step(steer)[0]  # bend towards +y (towards -y in the mirror) and grow
        views.append(obs)
    if observation == "surfaces":
        assert np.all(np.abs(views[0][11::3][:2]) > 0.1)  # both bearings off the heading
    space = VineNavEnv(observation=observation).observation_space
    buffer = MirroredReplayBuffer(10, space, spaces.Discrete(6), device="cpu")
    np.testing.assert_allclose(buffer.mirror_observation(views[0]), views[1], atol=1e-4)


def test_a_scene_agent_fine_tuned_from_a_paper_agent_starts_acting_as_it(tmp_path):
    import torch

    from vine_mujoco.rl.agents import load_agent

    path = tiny_preset(
        tmp_path,
        scene="random",
        timesteps=50,
        env={"backend": "analytic", "observation": "scene", "reachable_goals_only": True},
        algorithm__init_model="models/agents/varying-goal.zip",
        algorithm__net_arch=[256, 256],
        algorithm__features="arc",
        exploration={"learning_starts_episodes": 20},
    )
    train(str(path), out=tmp_path / "run", progress=False)
    new = load_agent(tmp_path / "run" / "final_model.zip")
    old = load_agent("models/agents/varying-goal.zip")
    rng = np.random.default_rng(0)
    paper = rng.uniform(-1, 1, (32, 9)).astype(np.float32) * np.array(
        [5, 2, 1, 0.2, 4, 4, 0, 0, 5], dtype=np.float32
    )
    rays = rng.uniform(0, 2, (32, 16)).astype(np.float32)
    with torch.no_grad():
        q_old = old.q_net(torch.as_tensor(paper))
        q_new = new.q_net(torch.as_tensor(np.concatenate([paper, rays], axis=1)))
    np.testing.assert_allclose(q_new.numpy(), q_old.numpy(), rtol=1e-5, atol=1e-5)


def test_the_surfaces_observation_reads_the_nearest_surfaces_on_both_backends():
    scene = [Wall(2.5, -1.0, 2.5, 1.0, 0.05), Obstacle(1.0, -1.5, 0.3)]
    views = []
    for backend in ("mujoco", "analytic"):
        env = VineNavEnv(backend=backend, obstacles=scene, observation="surfaces", kappa0=0.0)
        obs = env.reset(seed=0)[0]
        assert env.observation_space.shape == (21,) and env.observation_space.contains(obs)
        views.append(obs)
    np.testing.assert_allclose(views[0], views[1], atol=1e-4)
    near = views[0][9:].reshape(4, 3)
    # the tip at (1, 0) heading +x: nearest, the circle's safe zone (radius 0.35) 1.5 -
    # 0.35 below it (bearing -90 degrees), then the wall's 1.5 - 0.1 ahead, straight on
    np.testing.assert_allclose(near[0], [1.15, 0.0, -1.0], atol=1e-4)
    np.testing.assert_allclose(near[1], [1.4, 1.0, 0.0], atol=1e-4)
    np.testing.assert_allclose(near[2:], [[2.0, 0.0, 0.0]] * 2)  # no more obstacles
    far = VineNavEnv(obstacles=scene, observation="surfaces", kappa0=0.0, ray_range=1.2)
    seen = far.reset(seed=0)[0][9:15]  # the wall lies beyond the range
    np.testing.assert_allclose(seen, [1.15, 0.0, -1.0, 1.2, 0.0, 0.0], atol=1e-4)
    with pytest.raises(ValueError, match="surfaces"):
        VineNavEnv(observation="surfaces", surfaces=0)


# The shipped generalist's deterministic episodes in the shipped clutter scene (recorded
# when it shipped, vine_mujoco 0.8, the three-stage agent): any change to the physics, the
# scene observation or the agent that alters them fails here and must say why.
CLUTTER_AGENT_EPISODES = {
    (3.0, 1.5): [1] * 10 + [5, 1, 1, 1, 1, 1, 4, 5, 5, 3, 1, 1, 1, 3, 3, 4],
    (2.5, -2.0): [5] * 4 + [4, 4] + [5] * 6 + [4] + [5] * 12 + [3, 0, 1, 0, 0],
}


def test_the_shipped_clutter_agent_takes_the_recorded_actions_in_the_clutter_scene():
    from vine_mujoco.envs.episodes import run_episode
    from vine_mujoco.rl.policies import make_policy, policy_env_options

    options = policy_env_options("models/agents/clutter.zip")
    assert options["observation"] == "scene" and options["rays"] == 16
    for goal, actions in CLUTTER_AGENT_EPISODES.items():
        env = VineNavEnv(scene="clutter", goal=goal, **options)
        episode = run_episode(env, make_policy("models/agents/clutter.zip", env=env), None, 0, 60)
        assert episode["actions"] == actions, goal
        assert episode["success"]
        assert any(c for c in env.unwrapped.config.obstacles if isinstance(c, Wall))
