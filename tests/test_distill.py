"""Planner labels at scale: label_scene, the run folder and its resume, DAgger aggregation."""

import json
from dataclasses import fields

import numpy as np
import pytest

from tests.helpers import cli
from vine_mujoco.config.scene import RandomScene
from vine_mujoco.config.task import NavConfig
from vine_mujoco.envs.make import make_env
from vine_mujoco.envs.states import pack_state
from vine_mujoco.reference.kinematics import planar_tip
from vine_mujoco.rl import distill, distill_run
from vine_mujoco.rl.dagger import aggregate, label_episode
from vine_mujoco.rl.distill import DISTILL_SCENES, DistillSpec, draw_scene, label_scene
from vine_mujoco.rl.distill_run import run_distill
from vine_mujoco.rl.labels import LabelSet, label_observations, load_labels
from vine_mujoco.rl.planning import search
from vine_mujoco.rl.scene_eval import clear_goals, preset_scenes
from vine_mujoco.rl.state_search import StatePlanner

DEPTH = 22
SCENE = 2  # 6 obstacles; 693 of the 1035 nodes of its 22-step search touch one


@pytest.fixture(scope="module")
def labelled():
    scene = draw_scene(DISTILL_SCENES, SCENE)
    table = search(NavConfig(obstacles=scene.obstacles), DEPTH)
    free = planar_tip(table.s, table.kappa)  # Eq. 1-2: the tip without obstacles
    touching = np.flatnonzero(np.linalg.norm(table.tip - free, axis=1) > 1e-3)
    goals = np.concatenate([table.tip[touching[::140]], clear_goals(scene.obstacles, 3, SCENE)])
    return scene, table, goals, label_scene(scene, goals, DEPTH, SCENE, "test")


def test_planner_labels_replay_exactly_in_the_simulator(labelled):
    scene, table, goals, labels = labelled
    entry = labels.scenes[SCENE]
    assert entry["replay_failures"] == [] and entry["nodes"] == table.n_nodes == 1035
    assert entry["goal_steps"] == [5, 3, 13, 13, 19, -1, -1, 22]  # golden: the lattice's
    env = make_env(NavConfig(obstacles=scene.obstacles))
    for k, steps in enumerate(entry["goal_steps"]):
        mine = np.flatnonzero(np.all(labels.goal == goals[k], axis=1))
        assert labels.reachable[mine].all() == (steps >= 0)
        last = mine[np.argmin(labels.steps_left[mine])]
        actions = [*labels.history(int(labels.label_state[last])), int(labels.action[last])]
        env.reset(seed=0, options={"goal": tuple(goals[k])})
        for t, a in enumerate(actions):
            _, _, terminated, _, info = env.step(a)
            assert terminated == (steps >= 0 and t == len(actions) - 1)
        if steps >= 0:  # reached at the stored step, the planner's fewest
            assert len(actions) == labels.step[last] + 1 == steps
            np.testing.assert_array_equal(labels.step[mine] + labels.steps_left[mine], steps)
        else:  # the closest approach: the tip of the tree's node nearest the goal
            near = table.nearest_nodes(goals[k : k + 1])[0]
            np.testing.assert_allclose(info["tip"], table.tip[near], atol=1e-9)


def test_every_state_is_kept_once_and_its_history_replays_to_it(labelled):
    scene, _, _, labels = labelled
    assert len(set(labels.state_keys())) == labels.n_states < labels.n_labels
    env = make_env(NavConfig(obstacles=scene.obstacles))
    for i in range(0, labels.n_states, 7):
        env.reset(seed=0, options={"goal": (3.0, 0.0)})
        for a in labels.history(i):
            env.step(a)
        row = pack_state(env.save_state())
        # to 1e-9, not to the bit: the chain's constants are cached per length rounded to
        # 1e-9 m, so the last bits depend on the env's earlier episodes
        np.testing.assert_allclose(labels.states[i, : row.size], row, rtol=0, atol=1e-9)
        assert labels.state_step[i] == len(labels.history(i))


@pytest.mark.parametrize("observation", ["paper", "scene", "surfaces"])
def test_stored_states_give_the_observations_the_episodes_gave(labelled, observation):
    scene, _, _, labels = labelled
    picked = np.arange(0, labels.n_labels, 5)
    obs = label_observations(labels, picked, observation=observation)
    env = make_env(NavConfig(obstacles=scene.obstacles, observation=observation))
    for row, j in zip(obs, picked, strict=True):
        o, _ = env.reset(seed=0, options={"goal": tuple(labels.goal[j])})
        for a in labels.history(int(labels.label_state[j])):
            o, *_ = env.step(a)
        np.testing.assert_array_equal(row, o)
    with pytest.raises(ValueError, match="obstacles"):
        label_observations(labels, picked, obstacles=())


def test_aggregation_keeps_every_labelled_state_once(labelled):
    scene, table, goals, labels = labelled
    task = NavConfig(obstacles=scene.obstacles)
    planner, env = StatePlanner(task), make_env(task)
    goal = tuple(goals[2])
    env.reset(seed=0, options={"goal": goal})
    states, actions = [env.save_state()], []
    for a in [*table.actions_to(int(table.goal_nodes(goals[2:3])[0]))[:4], 0, 0, 4]:
        env.step(a)  # the planner's first steps (labelled already), then the learner's own
        states.append(env.save_state())
        actions.append(a)
    new = label_episode(planner, SCENE, states, actions, goal, DEPTH)
    assert new.reachable.all() and new.steps_left[0] == 13
    merged, added = aggregate(labels, new)
    assert added == 3  # the reset and the four planner states are labelled for this goal
    keys = merged.label_keys()
    assert len(set(keys)) == len(keys) == labels.n_labels + 3
    assert set(keys) == set(labels.label_keys()) | set(new.label_keys())
    assert len(set(merged.state_keys())) == merged.n_states == labels.n_states + 3
    np.testing.assert_array_equal(merged.goal[: labels.n_labels], labels.goal)
    assert merged.history(merged.n_states - 1) == actions  # parents mapped onto the dataset's
    again, none = aggregate(merged, new)
    assert none == 0 and again.n_labels == merged.n_labels and again.n_states == merged.n_states
    planner.close()


def test_the_scenes_are_the_package_sampler_s_and_evaluate_s():
    from vine_mujoco.rl.presets import load_preset

    gen = load_preset("clutter").random_scene
    ours = [draw_scene(gen, 9000 + i).obstacles for i in range(3)]
    assert ours == [o for _, o in preset_scenes("clutter", 3, 9000)]
    spec = DistillSpec(scenes=3, generator=DISTILL_SCENES)
    counts = [len(draw_scene(spec.generator, i).obstacles) for i in range(30)]
    assert min(counts) >= 2 and max(counts) <= 8


def _small(scenes=3):
    return DistillSpec(scenes=scenes, seed=40, goals_per_scene=3, max_steps=8)


def _arrays(ls: LabelSet) -> dict:
    out = {f.name: getattr(ls, f.name) for f in fields(ls) if f.name != "scenes"}
    out["scenes"] = {
        k: {n: v for n, v in e.items() if not n.endswith("seconds")} for k, e in ls.scenes.items()
    }
    return out


def _same(a: LabelSet, b: LabelSet) -> None:
    x, y = _arrays(a), _arrays(b)
    assert x.pop("scenes") == y.pop("scenes")
    for k in x:
        np.testing.assert_array_equal(x[k], y[k], err_msg=k)


def test_an_interrupted_run_resumes_to_the_shards_of_one_uninterrupted_run(tmp_path, monkeypatch):
    whole = run_distill(_small(), tmp_path / "whole", workers=2, progress=False)
    assert not whole["interrupted"] and whole["shards"] == 3 and whole["replay_failures"] == 0
    real, calls = distill_run.label_scene, []

    def flaky(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt  # Ctrl-C while the second scene is labelled
        return real(*args, **kwargs)

    monkeypatch.setattr(distill_run, "label_scene", flaky)
    cut = run_distill(_small(), tmp_path / "cut", workers=1, progress=False)
    assert cut["interrupted"] and cut["shards"] == 1
    assert sorted(p.name for p in (tmp_path / "cut").iterdir()) == [
        "distill.json",
        "scene-0000040.npz",
    ]
    monkeypatch.setattr(distill_run, "label_scene", real)
    done = run_distill(_small(), tmp_path / "cut", workers=1, resume=True, progress=False)
    assert done["shards"] == 3 and done["labelled_now"] == 2 and not done["interrupted"]
    for name in ("scene-0000040.npz", "scene-0000041.npz", "scene-0000042.npz"):
        _same(LabelSet.read(tmp_path / "cut" / name), LabelSet.read(tmp_path / "whole" / name))
    _same(load_labels(tmp_path / "cut"), load_labels(tmp_path / "whole"))
    assert done["labels"] == whole["labels"] == load_labels(tmp_path / "whole").n_labels
    summary = json.loads((tmp_path / "cut" / "summary.json").read_text())
    assert summary["shards"] == 3 and {r["count"] for r in summary["by_circles"]} <= set(
        range(2, 7)
    )


def test_a_run_folder_is_never_overwritten_unless_asked(tmp_path):
    run_distill(_small(1), tmp_path / "r", workers=1, progress=False)
    with pytest.raises(ValueError, match="holds a distill run"):
        run_distill(_small(1), tmp_path / "r", workers=1, progress=False)
    with pytest.raises(ValueError, match="other settings"):
        run_distill(_small(2), tmp_path / "r", workers=1, resume=True, progress=False)
    again = run_distill(_small(1), tmp_path / "r", workers=1, resume=True, progress=False)
    assert again["labelled_now"] == 0 and again["shards"] == 1
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "notes.txt").write_text("mine")
    with pytest.raises(ValueError, match="not empty"):
        run_distill(_small(1), tmp_path / "other", workers=1, overwrite=True, progress=False)


def test_the_command_writes_its_shards_and_prints_the_summary(tmp_path, capsys):
    out = tmp_path / "d"
    code, err = cli(
        [
            "distill",
            "--scenes",
            1,
            "--seed",
            40,
            "--goals-per-scene",
            3,
            "--max-steps",
            12,
            "--circles",
            2,
            "--walls",
            0,
            "--workers",
            1,
            "--out",
            out,
            "--no-progress",
        ],
        capsys,
    )
    assert code == 0, err
    doc = json.loads((out / "summary.json").read_text())
    assert doc["by_circles"][0]["count"] == 2 and doc["by_obstacles"][0]["count"] == 2
    assert doc["settings"]["generator"]["circles"] == [2, 2] and doc["labels"] > 0


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--scenes", "0"], "--scenes: expected an integer >= 1"),
        (["--scenes", "1", "--circles", "5-2"], "--circles: must be an integer K or a range"),
        (["--scenes", "1", "--workers", "0"], "--workers: expected an integer >= 1"),
        (["--scenes", "1", "--resume", "--overwrite"], "not allowed with argument"),
        (["--scenes", "1", "--scene-preset", "obstacle"], "--scene-preset: 'obstacle' draws no"),
        (["--scenes", "1", "--scene-preset", "nope"], "nope"),
        (["--scenes", "1", "--json", "x.txt"], "--json must end in one of"),
        (["--scenes", "1", "--resume"], "--resume: "),
    ],
)
def test_bad_input_is_one_line_and_exit_code_2(tmp_path, capsys, args, message):
    code, err = cli(["distill", "--out", tmp_path / "o", "--no-progress", *args], capsys)
    assert code == 2 and message in err and err.count("\n") == 1, err
    assert not (tmp_path / "o" / "scene-0000000.npz").exists()


def test_an_out_that_is_a_file_is_refused_before_any_work(tmp_path, capsys):
    (tmp_path / "f").write_text("")
    code, err = cli(["distill", "--scenes", "1", "--out", tmp_path / "f"], capsys)
    assert code == 2 and err.startswith("vine-mujoco distill: error: --out: ")


def test_a_generator_that_cannot_place_its_obstacles_is_refused_before_any_file(tmp_path):
    tight = RandomScene(circles=(3, 3), walls=(0, 0), x_range=(2.0, 2.1), y_range=(0.0, 0.1))
    with pytest.raises(ValueError, match="cannot place circle 2"):
        run_distill(DistillSpec(scenes=2, generator=tight), tmp_path / "r", progress=False)
    assert not (tmp_path / "r").exists()


def test_distill_spec_refuses_bad_counts():
    with pytest.raises(ValueError, match="goals_per_scene"):
        DistillSpec(scenes=1, goals_per_scene=0)
    with pytest.raises(ValueError, match="generator"):
        DistillSpec(scenes=1, generator=None)
    assert distill.DISTILL_SCENES.circles == (2, 6) and distill.DISTILL_SCENES.walls == (0, 2)
