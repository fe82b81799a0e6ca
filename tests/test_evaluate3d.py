"""``evaluate --scenario 3d-...``: the 3D scenarios beside the 3D planner, and their errors."""

import json

import numpy as np
import pytest

from tests.helpers import cli
from vine_mujoco.config.task3d import PAPER_SPHERE, SCENARIOS3D
from vine_mujoco.rl.evaluate3d import evaluate3d, read_goal_lines3d, sample_goals3d


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("VINE_MUJOCO_CACHE", str(tmp_path / "cache"))
    return tmp_path


def test_scenarios_are_the_issues():
    free, ball = SCENARIOS3D["3d-varying-goal"], SCENARIOS3D["3d-obstacle"]
    for sc in (free, ball):
        assert (sc.goal_x_range, sc.goal_y_range, sc.goal_z_range) == ((0, 4), (-4, 4), (-4, 4))
    assert free.obstacles == () and ball.obstacles == (PAPER_SPHERE,)
    assert (PAPER_SPHERE.x, PAPER_SPHERE.y, PAPER_SPHERE.z, PAPER_SPHERE.r) == (1, 2, 0, 0.5)


def test_sampled_goals_are_uniform_in_range_and_clear_of_the_sphere():
    from vine_mujoco.config.task3d import Nav3DConfig

    sc = SCENARIOS3D["3d-obstacle"]
    c = Nav3DConfig(goal_z_range=sc.goal_z_range)
    goals = sample_goals3d(c, 400, 5, sc.obstacles)
    assert goals.shape == (400, 3)
    assert goals[:, 0].min() >= 0 and goals[:, 0].max() <= 4
    assert np.abs(goals[:, 1:]).max() <= 4 and np.abs(goals[:, 2]).max() > 2  # z to 4 m
    assert np.all(np.linalg.norm(goals - [1, 2, 0], axis=1) > 0.55)
    np.testing.assert_array_equal(goals, sample_goals3d(c, 400, 5, sc.obstacles))


def test_goals_near_the_sphere_fill_its_shell_and_bad_distances_are_refused(capsys):
    from vine_mujoco.config.task3d import Nav3DConfig

    sc = SCENARIOS3D["3d-obstacle"]
    c = Nav3DConfig(goal_z_range=sc.goal_z_range)
    goals = sample_goals3d(c, 600, 5, sc.obstacles, near=0.4)
    d = np.linalg.norm(goals - [1, 2, 0], axis=1) - 0.5
    assert goals.shape == (600, 3) and d.min() > 0.05 and d.max() <= 0.4
    assert d.max() > 0.38 and d.min() < 0.07  # the whole shell
    assert 0.4 < np.mean(goals[:, 1] > 2) < 0.6  # in front of and behind the sphere alike
    assert goals[:, 0].min() >= 0  # inside the goal ranges (the shell pokes out below x = 0)
    np.testing.assert_array_equal(goals, sample_goals3d(c, 600, 5, sc.obstacles, near=0.4))
    with pytest.raises(ValueError, match=r"near must be a distance \(m\) > r_r = 0.05"):
        sample_goals3d(c, 5, 0, sc.obstacles, near=0.05)
    with pytest.raises(ValueError, match="near: goals near obstacles need"):
        sample_goals3d(c, 5, 0, (), near=0.3)
    for args, message in (
        (["--scenario", "obstacle", "--near", "0.3"], "--near: with a 3d- scenario only"),
        (["--scenario", "3d-obstacle", "--near", "0.3", "--goal", "1", "2", "1"], "not allowed"),
        (["--scenario", "3d-varying-goal", "--near", "0.3"], "near: goals near obstacles need"),
    ):
        code, err = cli(["evaluate", "--policy", "planner", *args], capsys)
        assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err


def test_planner_reaches_a_straight_goal_in_six_steps_and_greedy_is_compared(cache):
    # straight on: the tip at s = 1.5 m is 0.1006 m short of x = 1.6, so six steps
    doc = evaluate3d("greedy", "3d-obstacle", goal=(1.6, 0.0, 0.0), max_steps=6, progress=False)
    assert {"policy", "planner", "episodes", "planner_episodes"} <= doc.keys()
    plan = doc["planner_episodes"][0]
    assert plan["success"] and plan["steps"] == 6 and plan["planner_steps"] == 6
    assert doc["planner"]["success_rate_reachable"] == 1.0
    assert doc["reachable_goals"] == 1
    assert doc["obstacles"] == [{"sphere": [1.0, 2.0, 0.0, 0.5]}]
    ratio = doc["policy"]["step_ratio_to_planner"]
    assert doc["episodes"][0]["success"] == (ratio is not None)


def test_cli_evaluates_a_goal_file_and_writes_the_same_keys(cache, capsys):
    goals = cache / "goals.csv"
    goals.write_text("x,y,z\n1.6,0,0\n1.5,0.3,0.3\n")
    out = cache / "ev.json"
    code, err = cli(
        [
            "evaluate",
            "--policy",
            "planner",
            "--scenario",
            "3d-varying-goal",
            "--goals",
            goals,
            "--max-steps",
            6,
            "--json",
            out,
            "--no-progress",
        ],
        capsys,
    )
    assert code == 0, err
    doc = json.loads(out.read_text())
    assert doc["scenario"] == "3d-varying-goal" and doc["dimension"] == 3
    assert [e["goal"] for e in doc["episodes"]] == [[1.6, 0, 0], [1.5, 0.3, 0.3]]
    for key in ("success_rate_reachable", "step_ratio_to_planner"):
        assert key in doc["policy"] and key in doc["planner"]
    assert doc["planner_episodes"][0]["success"]
    np.testing.assert_array_equal(read_goal_lines3d(goals)[0], [[1.6, 0, 0], [1.5, 0.3, 0.3]])


def test_cli_refuses_planar_only_options_and_planar_goals_in_one_line(cache, capsys):
    planar = cache / "planar.csv"
    planar.write_text("1.0,2.0\n")
    inside = cache / "inside.csv"
    inside.write_text("x,y,z\n2.0,0.5,0.0\n1.0,2.0,0.0\n")
    base = ["evaluate", "--policy", "greedy", "--no-progress"]
    for args, message in (
        (["--scenario", "3d-obstacle", "--goal-grid", 0.5], "--goal-grid is not allowed"),
        (["--scenario", "3d-obstacle", "--obstacle", 1, 1, 0.3], "--obstacle is not allowed"),
        (["--scenario", "3d-obstacle", "--scene", "paper"], "--scene is not allowed"),
        (["--scenario", "3d-obstacle", "--scenes", 2], "--scenes is not allowed"),
        (["--scenario", "3d-obstacle", "--self-contact"], "--self-contact is not allowed"),
        (["--scenario", "3d-varying-goal", "--goal", 1, 2], "a 3D scenario takes X Y Z"),
        (["--scenario", "3d-varying-goal", "--goals", planar], "takes 'x,y,z' rows"),
        (["--scenario", "3d-obstacle", "--goal", 1, 2, 0], "safe zone"),
        (["--scenario", "3d-obstacle", "--goals", inside], f"goals: {inside}:3: goal [1.0"),
        (["--scenario", "varying-goal", "--goal", 1, 2, 3], "give X Y"),
        (["--scenario", "3d-varying-goal", "--model", "obstacle"], "is a planar shipped agent"),
    ):
        argv = ["evaluate", "--no-progress", *args] if "--model" in args else [*base, *args]
        code, err = cli(argv, capsys)
        assert code == 2 and len(err.strip().splitlines()) == 1, (args, err)
        assert message in err, (args, err)


def test_cli_evaluates_an_sb3_model_of_vinenav3d_beside_the_planner(cache, capsys):
    from stable_baselines3 import DQN

    from vine_mujoco.envs.nav3d import VineNav3DEnv

    model = DQN("MlpPolicy", VineNav3DEnv(surfaces=2), learning_starts=10_000, seed=0)
    model.save(cache / "m.zip")
    out = cache / "m.json"
    code, err = cli(
        [
            "evaluate",
            "--model",
            cache / "m.zip",
            "--scenario",
            "3d-varying-goal",
            "--goal",
            1.6,
            0,
            0,
            "--max-steps",
            6,
            "--json",
            out,
            "--no-progress",
        ],
        capsys,
    )
    assert code == 0, err
    doc = json.loads(out.read_text())
    assert doc["policy_name"] == str(cache / "m.zip")
    assert doc["planner_episodes"][0]["success"] and doc["planner_episodes"][0]["steps"] == 6
    assert len(doc["episodes"][0]["actions"]) == doc["episodes"][0]["steps"]
    assert doc["policy"]["success_rate_reachable"] in (0.0, 1.0)


def test_a_shipped_3d_agent_with_a_planar_task_is_refused_before_any_search(capsys, monkeypatch):
    import vine_mujoco.rl.evaluate as evaluate_module

    def no_search(*args, **kwargs):
        raise AssertionError("the planar planner searched before the model was checked")

    monkeypatch.setattr(evaluate_module, "cached_search", no_search)
    for extra in ([], ["--scenes", "2"]):
        code, err = cli(
            ["evaluate", "--model", "3d-obstacle", "--scenario", "obstacle", *extra], capsys
        )
        assert code == 2 and len(err.strip().splitlines()) == 1, err
        assert "'3d-obstacle' is a 3D shipped agent" in err and "3d-varying-goal" in err
