import json
import os
import signal
from pathlib import Path

import numpy as np
import pytest
import yaml
from helpers import cli, run_cli
from stable_baselines3 import DQN

import vine_mujoco
from vine_mujoco.cli import main
from vine_mujoco.config.task import GoalCurriculum
from vine_mujoco.envs.nav import VineNavEnv
from vine_mujoco.report import make_report
from vine_mujoco.rl.evaluate import evaluate, read_goals
from vine_mujoco.rl.presets import PRESET_DIR, list_presets, load_preset, preset_from_mapping
from vine_mujoco.rl.train import train

FIELDS = (
    "success_rate",
    "success_rate_reachable",
    "steps",
    "return",
    "final_distance_m",
    "step_ratio_to_planner",
)


def preset_mapping(base="varying-goal"):
    """The raw YAML mapping of a shipped preset."""
    return yaml.safe_load((PRESET_DIR / f"{base}.yaml").read_text())


def tiny_preset(tmp_path, base="varying-goal", name="tiny", **over):
    """A small, fast preset written to tmp_path; ``over`` keys replace top-level sections,
    ``algorithm__KEY`` sets a key of the algorithm section."""
    p = preset_mapping(base)
    p.update({"timesteps": 400, "eval": {"frequency": 200, "episodes": 2, "max_steps": 20}})
    p["env"]["backend"] = "analytic"
    p["algorithm"]["kwargs"]["buffer_size"] = 1000
    for key, value in over.items():
        if key.startswith("algorithm__"):
            p["algorithm"][key.removeprefix("algorithm__")] = value
        else:
            p[key] = value
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(p))
    return path


def test_shipped_presets_include_the_papers_three_and_ours():
    names = list_presets()
    for n in (
        "paper-fixed-goal",
        "paper-varying-goal",
        "paper-obstacle",
        "fixed-goal",
        "varying-goal",
        "obstacle",
    ):
        assert n in names
    paper = load_preset("paper-obstacle")
    kw = paper.algorithm.kwargs
    assert kw["buffer_size"] == 20000 and kw["batch_size"] == 64 and kw["gamma"] == 0.5
    ex = paper.exploration
    assert (ex.initial, ex.per_episode, ex.final, ex.fraction) == (1.0, 0.05, 0.0, None)
    assert ex.learning_starts_episodes == 20
    assert load_preset("paper-fixed-goal").algorithm.kwargs["learning_rate"] == 0.1
    assert paper.env.goal_weight == paper.env.distance_weight == 1.0  # the paper's reward


def test_smoke_training_in_a_subprocess_writes_logs_and_models(tmp_path, capsys):
    out = tmp_path / "run"
    res = run_cli(
        "train",
        "--preset",
        tiny_preset(tmp_path),
        "--out",
        out,
        "--seed",
        "3",
        "--no-progress",
        timeout=300,
    )
    assert res.returncode == 0, res.stderr
    summary = json.loads(res.stdout)
    assert summary["timesteps"] == 400 and summary["backend"] == "analytic"
    for f in (
        "monitor.csv",
        "progress.csv",
        "eval.csv",
        "best_model.zip",
        "final_model.zip",
        "config.json",
        "checkpoints/latest.zip",
        "checkpoints/latest_replay.pkl",
    ):
        assert (out / f).is_file(), f
    assert list(out.glob("events.out.tfevents.*"))
    # resume continues from the checkpoint to a larger budget (the same CLI, in this process)
    args = ["--out", out, "--resume", "--seed", "3", "--timesteps", "600", "--no-progress"]
    capsys.readouterr()
    assert main(["train", "--preset", str(tiny_preset(tmp_path)), *map(str, args)]) == 0
    assert json.loads(capsys.readouterr().out)["timesteps"] == 600


def test_paper_schedule_decays_epsilon_per_episode_and_learns_after_20_episodes(tmp_path):
    path = tiny_preset(tmp_path, base="paper-varying-goal", timesteps=2500)
    summary = train(str(path), out=tmp_path / "p", progress=False)
    model = DQN.load(tmp_path / "p" / "final_model.zip", device="cpu")
    assert summary["episodes"] >= 21  # 100-step episodes (or shorter on success)
    assert model.exploration_rate == 0.0  # 1.0 - 0.05 x 20 episodes
    lines = (tmp_path / "p" / "monitor.csv").read_text().splitlines()[2:]
    steps_before_learning = sum(int(float(r.split(",")[1])) for r in lines[:20])
    assert model.learning_starts == steps_before_learning
    assert model._n_updates == summary["timesteps"] - steps_before_learning  # train_freq 1


def test_saved_model_round_trip_gives_identical_actions(tmp_path):
    summary = train(str(tiny_preset(tmp_path)), out=tmp_path / "r", progress=False)
    a = DQN.load(summary["best_model"], device="cpu")
    a.save(tmp_path / "copy.zip")
    b = DQN.load(tmp_path / "copy.zip", device="cpu")
    env = VineNavEnv(backend="analytic")
    obs = np.array([env.reset(seed=s)[0] for s in range(50)])
    np.testing.assert_array_equal(
        a.predict(obs, deterministic=True)[0], b.predict(obs, deterministic=True)[0]
    )


def test_evaluation_json_has_every_field_and_the_same_seed_gives_the_same_json(tmp_path):
    kw = dict(
        scenario="varying-goal",
        episodes=6,
        seed=5,
        backend="analytic",
        cache_dir=tmp_path,
        progress=False,
        max_steps=60,
    )
    a = evaluate("greedy", **kw)
    b = evaluate("greedy", **kw)
    assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)
    for who in ("policy", "planner"):
        for f in FIELDS:
            assert f in a[who], (who, f)
        assert set(a[who]["steps"]) >= {"median", "p90"}
    assert a["planner"]["success_rate_reachable"] == 1.0
    # the greedy policy never beats the optimal planner
    for p, q in zip(a["episodes"], a["planner_episodes"], strict=True):
        if p["success"]:
            assert q["success"] and q["steps"] <= p["steps"]


def test_planner_policy_evaluates_exactly_as_its_table_predicts(tmp_path):
    res = evaluate(
        "planner",
        scenario="varying-goal",
        episodes=8,
        seed=1,
        backend="analytic",
        cache_dir=tmp_path,
        progress=False,
    )
    assert res["policy"] == res["planner"]


def test_read_goals_accepts_a_header_and_rejects_malformed_lines(tmp_path):
    f = tmp_path / "g.csv"
    f.write_text("x,y\n1,3\n2.5,-1\n")
    np.testing.assert_array_equal(read_goals(f), [[1, 3], [2.5, -1]])
    f.write_text("1,3\n2\n")
    with pytest.raises(ValueError, match="expected 'x,y'"):
        read_goals(f)
    f.write_text("1,3\nfoo,2\n")
    with pytest.raises(ValueError, match="expected numbers"):
        read_goals(f)
    f.write_text("y,x\n0.3,2.5\n")  # a header in another order would swap the columns
    with pytest.raises(ValueError, match="the header must be 'x,y'"):
        read_goals(f)
    f.write_text(" X , Y \n1,3\n")
    np.testing.assert_array_equal(read_goals(f), [[1, 3]])


def test_report_writes_the_papers_figures(tmp_path):
    summary = train(str(tiny_preset(tmp_path)), out=tmp_path / "r", progress=False)
    ev = evaluate(
        summary["best_model"],
        scenario="fixed-goal",
        episodes=2,
        backend="analytic",
        cache_dir=tmp_path,
        progress=False,
        max_steps=40,
    )
    (tmp_path / "ev.json").write_text(json.dumps(ev))
    written = make_report(
        runs=[tmp_path / "r"],
        fixed_goal=tmp_path / "ev.json",
        heatmap=tmp_path / "ev.json",
        histogram=tmp_path / "ev.json",
        out_dir=tmp_path / "media",
    )
    assert {p.name for p in written} == {
        "learning_curves.png",
        "fixed_goal.png",
        "heatmap.png",
        "histograms.png",
    }
    assert all(p.stat().st_size > 10_000 for p in written)


def bad_preset(tmp_path, edit):
    """A copy of the tiny preset with ``edit(mapping)`` applied."""
    p = yaml.safe_load(tiny_preset(tmp_path).read_text())
    edit(p)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(p))
    return path


def _set(*keys_value):
    *keys, value = keys_value

    def edit(p):
        node = p
        for k in keys[:-1]:
            node = node.setdefault(k, {})
        node[keys[-1]] = value

    return edit


BAD_PRESETS = [
    (_set("eval", "frequency", 0), "eval.frequency must be an integer >= 1, got 0"),
    (_set("eval", "freq", 5000), "eval.freq: unknown key"),
    (_set("algorithm", "net_arch", [-4]), "algorithm.net_arch[0] must be an integer in [1, 65536]"),
    (_set("env", "goal_x_range", 5), "env.goal_x_range must be a list"),
    (_set("env", "goal_weight", float("inf")), "env.goal_weight must be a finite number"),
    (
        _set("algorithm", "kwargs", "learning_rate", float("inf")),
        "algorithm.kwargs.learning_rate must be a finite number",
    ),
    (_set("algorithm", "kwargs", "gamma", 7), "algorithm.kwargs.gamma must be in (0, 1]"),
    (_set("algorithm", "kwargs", "foo", 1), "algorithm.kwargs.foo: DQN takes no keyword 'foo'"),
    (
        _set("algorithm", "name", "PPO"),
        "algorithm.name must be one of ['DQN', 'SAC', 'TD3', 'DDPG', 'TQC'], got 'PPO'",
    ),
    (_set("algorithm", "kwargs", "learning_starts", 5), "algorithm.kwargs.learning_starts: set by"),
    (_set("timesteps", "many"), "timesteps must be an integer"),
    (_set("env", "backend", "bullet"), "env.backend must be one of"),
    (_set("scenario", "maze"), "scenario must be one of"),
    (_set("exploration", "initial", 0.01), "exploration.final must be <= initial"),
    (
        _set("algorithm", "policy", "CnnPolicy"),
        "algorithm.policy must be one of ['MlpPolicy', 'MultiInputPolicy']",
    ),
    (_set("env", "success_reward", -5), "env.success_reward must be > 0"),
    (_set("env", "vine", {"segment_length": 0.001}), "env.vine.segment_length must be >="),
    (_set("eval", "max_steps", 100000), "eval.max_steps must be an integer in [1, 10000]"),
    (_set("algorithm", "kwargs", "buffer_size", 10**11), "algorithm.kwargs.buffer_size: a replay"),
    (_set("scene", "maze"), "scene: scene must be one of ['clutter', 'paper'] or a YAML file"),
    (_set("scene", "nowhere.yaml"), "scene: nowhere.yaml: cannot read the scene file"),
    (_set("scene", 3), "scene must be a string"),
]


@pytest.mark.parametrize("edit, message", BAD_PRESETS)
def test_bad_preset_values_are_one_line_errors_naming_the_key_path(tmp_path, capsys, edit, message):
    path = bad_preset(tmp_path, edit)
    code, err = cli(["train", "--preset", path, "--out", tmp_path / "run"], capsys)
    assert code == 2 and message in err, err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "run").exists()  # refused before any work


def test_malformed_yaml_preset_is_a_one_line_error(tmp_path, capsys):
    path = tmp_path / "broken.yaml"
    path.write_text("scenario: fixed-goal\nenv: {backend: analytic\n")
    code, err = cli(["train", "--preset", path], capsys)
    assert code == 2 and "malformed YAML" in err and len(err.strip().splitlines()) == 1
    path.write_text("scenario: fixed-goal\nseed: 3\nseed: 4\n")  # YAML would keep the last
    code, err = cli(["train", "--preset", path], capsys)
    assert code == 2 and "key 'seed' given twice" in err


def _three_action_model(path):
    import gymnasium as gym

    class Three(gym.Env):
        observation_space = gym.spaces.Box(-10, 10, (9,), np.float32)
        action_space = gym.spaces.Discrete(3)

        def reset(self, *, seed=None, options=None):
            return np.zeros(9, np.float32), {}

        def step(self, action):
            return np.zeros(9, np.float32), 0.0, True, False, {}

    DQN("MlpPolicy", Three(), device="cpu").save(path)


@pytest.mark.parametrize(
    "args, message",
    [
        (["train", "--preset", "nope"], "preset must be one of"),
        (["train", "--preset", "fixed-goal", "--timesteps", "0"], "--timesteps"),
        (["train", "--preset", "fixed-goal", "--num-threads", "0"], "--num-threads"),
        (
            [
                "sweep",
                "--preset",
                "fixed-goal",
                "--study",
                "s",
                "--seeds",
                "2",
                "--num-threads",
                "-1",
            ],
            "--num-threads",
        ),
        (["evaluate", "--model", "missing.zip"], "does not exist"),
        (["evaluate", "--policy", "greedy", "--goals", "BAD"], "expected 'x,y'"),
        (["evaluate", "--policy", "greedy", "--episodes", "0"], "--episodes"),
        (["evaluate", "--policy", "greedy", "--seed", "-1"], "--seed: expected an integer >= 0"),
        (["render", "--policy", "greedy", "--seed", "-1"], "--seed: expected an integer >= 0"),
        (["evaluate", "--policy", "greedy", "--goal", "1", "3", "--goals", "BAD"], "not allowed"),
        (
            ["evaluate", "--policy", "greedy", "--scenario", "obstacle", "--goal", "1", "2.2"],
            "inside obstacles[0]",
        ),
        (["evaluate", "--model", "THREE"], "acts in Discrete(3)"),
        (["evaluate", "--policy", "greedy", "--json", "FILE/out.json"], "is a file"),
        (["render", "--policy", "greedy", "--out", "FILE/v.mp4"], "is a file"),
        (["report", "--fixed-goal", "OTHER"], "is not an evaluate JSON"),
        (["shape", "--length", "3", "--kappa", "1e308"], "kappa must be in"),
        (["shape", "--length", "50", "--kappa", "0.1"], "length must be <= 120 segments"),
        (["shape", "--length", "3", "--kappa", "1", "--segments", "1023"], "segments must be"),
        (["bench", "--steps", "10"], "--steps must be an integer >= 50"),
        (
            ["evaluate", "--policy", "greedy", "--goals", "INSIDE", "--episodes", "2"],
            "episodes and",
        ),
        (
            ["evaluate", "--policy", "greedy", "--scenario", "obstacle", "--goals", "INSIDE"],
            "inside.csv:3: goal (1.0, 2.0) lies inside obstacles[0]",
        ),
        (["evaluate", "--policy", "greedy", "--goals", "FILE/.."], "is a folder"),
        (["render", "--policy", "plannr"], "policy must be one of ['planner', 'greedy', 'random']"),
    ],
)
def test_bad_training_and_evaluation_input_is_a_one_line_error(tmp_path, capsys, args, message):
    bad = tmp_path / "bad.csv"
    bad.write_text("1,2,3\n")
    (tmp_path / "inside.csv").write_text("x,y\n3,-1\n1,2\n")
    (tmp_path / "FILE").write_text("a regular file\n")
    (tmp_path / "other.json").write_text(json.dumps({"env_steps_per_s": {}}))
    if "THREE" in args:
        _three_action_model(tmp_path / "three.zip")
    subst = {
        "BAD": bad,
        "FILE/out.json": tmp_path / "FILE" / "out.json",
        "FILE/v.mp4": tmp_path / "FILE" / "v.mp4",
        "OTHER": tmp_path / "other.json",
        "THREE": tmp_path / "three.zip",
        "INSIDE": tmp_path / "inside.csv",
        "FILE/..": tmp_path,
    }
    code, err = cli([subst.get(a, a) for a in args], capsys)
    assert code == 2, err
    assert message in err and len(err.strip().splitlines()) == 1, err
    assert "WARNING" not in err


@pytest.mark.parametrize("command", ["train", "sweep"])
def test_num_threads_reaches_torch_before_training(monkeypatch, capsys, command):
    import torch

    from vine_mujoco.rl import train as train_module
    from vine_mujoco.rl import tuning

    seen = []

    def record(*args, **kwargs):  # the CLI's collaborator: only its thread count matters here
        seen.append(torch.get_num_threads())
        return {"interrupted": False, "this_worker": [], "trials": []}

    monkeypatch.setattr(train_module, "train", record)
    monkeypatch.setattr(tuning, "sweep", record)
    threads = torch.get_num_threads()
    extra = ["--study", "s", "--seeds", "2"] if command == "sweep" else []
    try:
        for n in (3, None):
            n_args = [] if n is None else ["--num-threads", str(n)]
            code, err = cli([command, "--preset", "fixed-goal", *extra, *n_args], capsys)
            assert code == 0, err
    finally:
        torch.set_num_threads(threads)
    assert seen == [3, 1]  # default: one thread


def test_the_installed_script_prints_one_line_and_exits_2():
    res = run_cli("evaluate", "--policy", "greedy", "--seed", "-1")
    assert res.returncode == 2 and len(res.stderr.strip().splitlines()) == 1
    assert res.stderr.startswith("vine-mujoco evaluate: error:")


def test_a_bare_env_before_reset_raises_reset_needed():
    import gymnasium as gym

    env = VineNavEnv(backend="analytic")
    for call in (lambda: env.step(0), lambda: env.peek_distance(0), lambda: env.goal):
        with pytest.raises(gym.error.ResetNeeded, match="reset"):
            call()


def test_a_fixed_goal_inside_an_obstacle_is_refused():
    with pytest.raises(ValueError, match="inside obstacles"):
        VineNavEnv(goal=(1.0, 2.3), obstacles=[(1.0, 2.0, 0.5)])


def test_env_parameters_are_numbers_not_strings():
    with pytest.raises(ValueError, match="goal_weight must be a finite number, got '1'"):
        VineNavEnv(goal_weight="1")


def test_a_fixed_goal_is_evaluated_once_by_default(tmp_path):
    res = evaluate(
        "greedy", scenario="fixed-goal", backend="analytic", cache_dir=tmp_path, progress=False
    )
    assert res["policy"]["episodes"] == 1 and res["fixed_goal"] == [1.0, 3.0]


def test_arc_and_loop_features_match_the_closed_form_geometry():
    import torch

    from vine_mujoco.reference.kinematics import planar_tip
    from vine_mujoco.rl.features import ObservationFeatures

    env = VineNavEnv(backend="analytic")
    f = ObservationFeatures(env.observation_space, "loop")
    # goal on the free arc s = 2 m, kappa = 0.5; vine at s = 1.5 m, kappa = 0.3
    gx, gy = planar_tip(2.0, 0.5)
    # and a goal a quarter of the way round the kappa = +2 circle (centre (0, 0.5))
    obs = torch.tensor(
        [[1.5, 0.3, 0, 0, gx, gy, 0, 0, 1.0], [1.5, 0.3, 0, 0, 0.5, 0.5, 0, 0, 1.0]],
        dtype=torch.float32,
    )
    x = f(obs).double().numpy()
    tip = planar_tip(1.5, 0.3)
    np.testing.assert_allclose(x[0, 9:11] * 5, tip, atol=1e-5)
    np.testing.assert_allclose(x[0, 13] * 5, 2.0 - 1.5, atol=1e-5)  # s_goal - s
    np.testing.assert_allclose(x[0, 14] * 2, 0.5 - 0.3, atol=1e-5)  # kappa_goal - kappa
    # quarter circle = 0.25 x 2 pi x 0.5 m < s, so the next pass comes one loop later
    np.testing.assert_allclose(x[1, 15] * 5, 0.0, atol=1e-6)
    np.testing.assert_allclose(x[1, 16] * 5, np.pi / 4 + np.pi - 1.5, atol=1e-5)


def test_near_base_goal_oversampling_draws_goals_in_the_box():
    from vine_mujoco.envs.goals import goal_reachable

    def env(p, **kw):
        cur = GoalCurriculum(near_base_goals=p, seed=0)
        return VineNavEnv(backend="analytic", curriculum=cur, **kw)

    near = env(1.0)
    goals = np.array([near.reset(seed=i)[0][4:6] for i in range(30)])
    assert goals[:, 0].min() >= 0 and goals[:, 0].max() <= 1
    assert np.abs(goals[:, 1]).max() <= 1
    plain = env(0.0)
    goals = np.array([plain.reset(seed=i)[0][4:6] for i in range(30)])
    assert np.abs(goals[:, 1]).max() > 1  # the env's own uniform goals
    # with reachable_goals_only the near-base goals are reachable ones too
    near = env(1.0, reachable_goals_only=True)
    goals = [near.reset(seed=i)[0][4:6] for i in range(30)]
    assert all(goal_reachable(float(x), float(y), near.config) for x, y in goals)


def test_curriculum_and_reward_weights_reproduce_the_01_training_wrappers():
    """Goals and returns of the env's curriculum and weights are those of vine_mujoco 0.1's
    wrapper stack (NearBaseGoals, HardGoals, TimeLimit, FailedGoalReplay, ScaleReward),
    recorded on c14d6e3 in tests/golden/curriculum.json: the shipped agents' training
    streams are unchanged."""
    from gymnasium.wrappers import TimeLimit

    golden = json.loads((Path(__file__).parent / "golden" / "curriculum.json").read_text())
    pool = [(0.3, 0.6), (0.5, -0.7), (3.5, 3.0), (0.2, -0.4)]
    for key, want in golden.items():
        seed, potential = int(key.split("-")[0]), key.endswith("True")
        cur = GoalCurriculum(
            near_base_goals=0.15,
            failed_goal_replay=0.3,
            hard_goals=0.2,
            hard_goal_pool=pool,
            seed=seed,
        )
        env = VineNavEnv(
            backend="analytic",
            obstacles=((1.0, 2.0, 0.5),),
            reachable_goals_only=True,
            curriculum=cur,
            goal_weight=0.01,
            distance_weight=0.005,
            distance_reward="potential" if potential else "paper",
            potential_discount=0.9,
        )
        env = TimeLimit(env, max_episode_steps=12)
        env.reset(seed=seed)
        rng = np.random.default_rng(seed + 7)
        goals, returns = [], []
        for _ in range(len(want["goals"])):
            _, info = env.reset()
            goals.append([float(v) for v in info["goal"]])
            done, total = False, 0.0
            while not done:
                _, r, term, trunc, info = env.step(int(rng.integers(6)))
                total += r
                assert r == info["reward_goal"] + info["reward_distance"]
                done = term or trunc
            returns.append(total)
        assert goals == want["goals"], key
        # the returns to 1e-9: the optimiser's answers in contact moved when its arcs were
        # laid as MuJoCo's segments (0.11), the returns by less than 1e-9
        assert returns == pytest.approx(want["returns"], rel=0, abs=1e-9), key


def test_reachable_evaluation_goals_are_reachable_and_seeded():
    from vine_mujoco.config.task import NavConfig
    from vine_mujoco.envs.goals import goal_reachable, sample_goals

    cfg = NavConfig(obstacles=((1.0, 2.0, 0.5),))
    goals = sample_goals(cfg, 40, 12345, reachable_only=True)
    assert goals.shape == (40, 2)
    assert all(goal_reachable(x, y, cfg) for x, y in goals)
    np.testing.assert_array_equal(goals, sample_goals(cfg, 40, 12345, reachable_only=True))
    uniform = sample_goals(cfg, 400, 12345)
    share = np.mean([goal_reachable(x, y, cfg) for x, y in uniform])
    assert 0.6 < share < 0.85  # about 72% of uniform goals are reachable


def test_preset_eval_reachable_goals_must_be_a_boolean(tmp_path):
    path = tiny_preset(tmp_path)
    p = yaml.safe_load(path.read_text())
    p["eval"]["reachable_goals"] = "yes"
    path.write_text(yaml.safe_dump(p))
    with pytest.raises(ValueError, match="eval.reachable_goals must be true or false"):
        load_preset(str(path))


def test_reward_weights_scale_the_papers_two_terms_separately():
    plain = VineNavEnv(backend="analytic")
    weighted = VineNavEnv(backend="analytic", goal_weight=0.01, distance_weight=0.005)
    plain.reset(seed=2, options={"goal": (1.0, 1.2)})
    weighted.reset(seed=2, options={"goal": (1.0, 1.2)})
    for action in [1, 1, 1, 1, 5, 5, 5]:
        _, r, *_, info = plain.step(action)
        _, r_w, *_, info_w = weighted.step(action)
        assert r == info["reward_goal"] + info["reward_distance"]
        assert r_w == info_w["reward_goal"] + info_w["reward_distance"]
        assert info_w["reward_distance"] == 0.005 * info["reward_distance"]
        assert info_w["reward_goal"] == 0.01 * info["reward_goal"]


def test_failed_goal_replay_replays_missed_goals_until_they_succeed():
    from gymnasium.wrappers import TimeLimit

    cur = GoalCurriculum(failed_goal_replay=1.0, seed=0)
    env = TimeLimit(VineNavEnv(backend="analytic", curriculum=cur), 3)
    sampler = env.unwrapped._goals
    env.reset(seed=0, options={"goal": (3.0, -2.0)})  # out of reach in 3 steps
    for _ in range(3):
        *_, terminated, truncated, info = env.step(2)
    assert truncated and not info["is_success"]
    _, info = env.reset()
    assert sampler.failed == [(3.0, -2.0)]
    assert tuple(info["goal"]) == (3.0, -2.0)  # p = 1: the failed goal comes back
    sampler.failed[:] = [(1.05, 0.0)]  # next to the start tip (1, 0.005): reached at once
    env.reset()
    *_, terminated, truncated, info = env.step(2)
    assert terminated and info["is_success"]
    env.reset()  # the success removes it; an empty list gives the env's own goal
    assert sampler.failed == []


def test_init_model_starts_training_from_the_given_agents_weights(tmp_path):
    import torch

    first = train(str(tiny_preset(tmp_path)), out=tmp_path / "a", progress=False)
    source = DQN.load(first["best_model"], device="cpu")
    # 300 steps: fewer than the 20 episodes before learning starts, so no update (said)
    path = tiny_preset(tmp_path, timesteps=300, seed=1, algorithm__init_model=first["best_model"])
    with pytest.warns(UserWarning, match="no gradient step was taken in 300 steps"):
        assert train(str(path), out=tmp_path / "b", progress=False)["gradient_steps"] == 0
    tuned = DQN.load(tmp_path / "b" / "final_model.zip", device="cpu").policy.state_dict()
    for name, value in source.policy.state_dict().items():
        assert torch.equal(value, tuned[name]), name
    fresh = tiny_preset(tmp_path, timesteps=300, seed=1)  # the same run without init_model
    train(str(fresh), out=tmp_path / "c", progress=False)
    other = DQN.load(tmp_path / "c" / "final_model.zip", device="cpu").policy.state_dict()
    assert not torch.equal(other["q_net.q_net.0.weight"], tuned["q_net.q_net.0.weight"])
    bad = tiny_preset(tmp_path, algorithm__init_model=str(tmp_path / "missing.zip"))
    with pytest.raises(ValueError, match="missing.zip' does not exist"):
        train(str(bad), out=tmp_path / "d", progress=False)
    assert not (tmp_path / "d").exists()  # refused before any work


def test_a_run_past_its_last_evaluation_without_a_gradient_step_is_not_evaluated_again(
    tmp_path,
):
    # train_freq 4: SB3 ends on a whole rollout, at 304 for 302 steps; the evaluation at
    # 301 saw the final model (no update yet), so eval.csv holds it once
    path = tiny_preset(
        tmp_path, timesteps=302, eval={"frequency": 301, "episodes": 2, "max_steps": 20}
    )
    with pytest.warns(UserWarning, match="no gradient step"):
        summary = train(str(path), out=tmp_path / "run", progress=False)
    assert summary["timesteps"] == 304
    rows = (tmp_path / "run" / "eval.csv").read_text().splitlines()
    assert len(rows) == 2 and rows[1].startswith("301,"), rows


def test_potential_shaping_pays_the_drop_in_distance_and_keeps_the_success_reward():
    env = VineNavEnv(
        backend="analytic",
        goal_weight=0.01,
        distance_weight=2.0,
        distance_reward="potential",
        potential_discount=0.9,
    )
    _, info = env.reset(seed=0, options={"goal": (1.25, 0.0)})
    d_prev = info["distance"]
    for action in [2, 3, 3, 3]:  # hold, then grow towards the goal until it is reached
        _, r, terminated, _, info = env.step(action)
        d_next = 0.0 if terminated else info["distance"]
        assert r == pytest.approx(0.01 * 1000.0 * terminated + 2.0 * (d_prev - 0.9 * d_next))
        assert r == info["reward_goal"] + info["reward_distance"]
        d_prev = info["distance"]
        if terminated:
            break
    assert terminated and info["reward_goal"] == 0.01 * 1000.0
    with pytest.raises(ValueError, match="distance_reward"):
        VineNavEnv(distance_reward="linear")


def test_mirrored_transitions_are_the_env_run_on_the_mirrored_goal():
    """What the mirrored buffer stores is what the env does with goal and turns mirrored."""
    import gymnasium as gym

    from vine_mujoco.rl.buffers import MirroredReplayBuffer

    env = VineNavEnv(backend="analytic")
    twin = VineNavEnv(backend="analytic", kappa0=-env.config.kappa0)  # the mirrored start
    obs, _ = env.reset(seed=0, options={"goal": (0.8, 1.1)})
    twin_obs, _ = twin.reset(seed=0, options={"goal": (0.8, -1.1)})
    buf = MirroredReplayBuffer(
        100, env.observation_space, gym.spaces.Discrete(6), device="cpu", n_envs=1
    )
    for action in [1, 1, 3, 0, 5, 4, 2]:
        nxt, r, done, _, info = env.step(action)
        buf.add(obs[None], nxt[None], np.array([action]), np.array([r]), np.array([done]), [{}])
        twin_nxt, twin_r, *_ = twin.step(int(MirroredReplayBuffer.ACTION[action]))
        i = buf.pos - 1  # the mirrored copy, next to the original
        assert int(buf.actions[i, 0, 0]) == int(MirroredReplayBuffer.ACTION[action])
        np.testing.assert_allclose(buf.next_observations[i, 0], twin_nxt, atol=1e-6)
        np.testing.assert_allclose(buf.observations[i - 1, 0], obs, rtol=0, atol=0)
        assert buf.rewards[i, 0] == buf.rewards[i - 1, 0]
        obs = nxt
    bad = preset_mapping("varying-goal")
    bad["algorithm"]["mirror_transitions"] = "yes"
    with pytest.raises(ValueError, match="algorithm.mirror_transitions must be true or false"):
        preset_from_mapping(bad)


def test_hard_goals_are_the_goals_the_planner_needs_many_steps_for(tmp_path):
    from vine_mujoco.config.task import NavConfig
    from vine_mujoco.rl.planning import cached_search, hard_goal_pool

    config = NavConfig(backend="analytic")
    pool = hard_goal_pool(config, 30, max_steps=40, n_candidates=400, cache_dir=tmp_path)
    table = cached_search(config, 40, tmp_path)
    steps = [table.fewest_steps((float(x), float(y))) for x, y in pool]
    assert 0 < len(pool) < 400 and all(s is not None and 30 <= s <= 40 for s in steps)
    with pytest.raises(ValueError, match="hard_goal_steps"):
        hard_goal_pool(config, 41, max_steps=40, n_candidates=50, cache_dir=tmp_path)
    pool_t = tuple(map(tuple, pool))

    def env(p):
        cur = GoalCurriculum(hard_goals=p, hard_goal_pool=pool_t, seed=0)
        return VineNavEnv(backend="analytic", curriculum=cur)

    hard = env(1.0)
    goals = np.array([hard.reset(seed=i)[0][4:6] for i in range(20)], dtype=float)
    assert all(np.min(np.abs(pool - g).max(axis=1)) < 1e-6 for g in goals)
    plain = env(0.0)
    goals = np.array([plain.reset(seed=i)[0][4:6] for i in range(20)], dtype=float)
    assert not any(np.min(np.abs(pool - g).max(axis=1)) < 1e-6 for g in goals)
    bad = preset_mapping("obstacle")
    bad["curriculum"]["hard_goals"] = 1.5
    with pytest.raises(ValueError, match=r"curriculum.hard_goals must be in \[0, 1\]"):
        preset_from_mapping(bad)


def test_shipped_presets_find_their_starting_models_from_any_folder(tmp_path, monkeypatch):
    from vine_mujoco.rl.agents import shipped_agents
    from vine_mujoco.rl.build import init_model_path
    from vine_mujoco.rl.resolve import resolve_preset

    shipped = Path(vine_mujoco.__file__).parent / "agents"
    monkeypatch.chdir(tmp_path)
    for name in (
        "clutter",
        "clutter-2",
        "clutter-1",
        "obstacle",
        "continuous-obstacle",
        "td3-obstacle",
        "sac-obstacle",
        "ddpg-obstacle",
    ):
        given = resolve_preset(name).algorithm.init_model
        assert given in shipped_agents()
        assert Path(init_model_path(given)) == shipped / f"{given}.zip"
        assert (shipped / f"{given}.zip").is_file()
    # the 0.13 repository path still names the shipped agent
    assert Path(init_model_path("models/agents/obstacle.zip")) == shipped / "obstacle.zip"
    (tmp_path / "models" / "agents").mkdir(parents=True)
    (tmp_path / "models" / "agents" / "obstacle.zip").write_bytes(b"mine")
    assert (
        init_model_path("models/agents/obstacle.zip") == "models/agents/obstacle.zip"
    )  # here first
    assert init_model_path("nowhere.zip") == "nowhere.zip"  # reported as it was given


def test_sac_obstacle_starts_from_its_stage_agent_with_its_entropy_coefficient(tmp_path):
    import torch
    from stable_baselines3 import SAC

    from vine_mujoco.rl.agents import agent_path

    preset = yaml.safe_load((PRESET_DIR / "sac-obstacle.yaml").read_text())
    preset["eval"]["episodes"] = 2  # the run's closing evaluation: kept short
    with pytest.warns(UserWarning, match="no gradient step was taken"):
        summary = train(preset, out=tmp_path / "run", timesteps=50, progress=False)
    assert summary["gradient_steps"] == 0
    stage = SAC.load(agent_path("stages/sac-varying-goal"), device="cpu")
    run = SAC.load(tmp_path / "run" / "final_model.zip", device="cpu")
    for a, b in zip(
        stage.policy.state_dict().values(), run.policy.state_dict().values(), strict=True
    ):
        assert torch.equal(a, b)
    assert float(run.log_ent_coef.exp().detach()) == pytest.approx(0.014, rel=1e-6)


LEARNING = {"initial": 1.0, "final": 0.05, "fraction": 0.2, "learning_starts_episodes": 1}
"""An exploration section under which a tiny run takes gradient steps."""


def _eval_timesteps(out):
    return [r.split(",")[0] for r in (out / "eval.csv").read_text().splitlines()[1:]]


def test_a_run_interrupted_at_its_budget_is_completed_by_resume_without_evaluating_twice(
    tmp_path,
):
    # Ctrl-C during the evaluation at the budget: every step is taken, the run interrupted;
    # a resume with the same budget finishes it, takes no step and adds no eval.csv row
    path = tiny_preset(
        tmp_path,
        timesteps=300,
        max_episode_steps=50,
        exploration=LEARNING,
        eval={"frequency": 100, "episodes": 2, "max_steps": 20},
    )
    out = tmp_path / "run"

    def ctrl_c_at_the_last_evaluation(row):
        if row["timesteps"] == 300:
            os.kill(os.getpid(), signal.SIGINT)
        return False

    first = train(str(path), out=out, progress=False, on_eval=ctrl_c_at_the_last_evaluation)
    assert first["interrupted"] and first["timesteps"] == 300 and first["gradient_steps"] > 0
    assert not (out / "final_model.zip").exists()
    monitor = (out / "monitor.csv").read_text()
    summary = train(str(path), out=out, resume=True, progress=False)
    assert not summary["interrupted"] and summary["timesteps"] == 300
    assert summary["gradient_steps"] == first["gradient_steps"]  # no step taken
    assert (out / "monitor.csv").read_text() == monitor and (out / "final_model.zip").is_file()
    assert _eval_timesteps(out) == ["100", "200", "300"]
    with pytest.raises(ValueError, match="already has 300 timesteps"):  # now it is finished
        train(str(path), out=out, resume=True, progress=False)


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_while_the_final_model_is_saved_interrupts_the_run(tmp_path, monkeypatch, signum):
    import vine_mujoco.rl.train as train_module

    real_save = train_module.save_model

    def save_model(model, path):
        if path.name == "final_model.zip":  # after training and its final evaluation
            os.kill(os.getpid(), signum)
        real_save(model, path)

    monkeypatch.setattr(train_module, "save_model", save_model)
    path = tiny_preset(
        tmp_path,
        timesteps=250,
        max_episode_steps=50,
        exploration=LEARNING,
        eval={"frequency": 100, "episodes": 2, "max_steps": 20},
    )
    out = tmp_path / "run"
    first = train(str(path), out=out, progress=False)
    assert first["interrupted"] and first["timesteps"] == 252  # SB3 ends on a whole rollout
    assert _eval_timesteps(out) == ["100", "200", "252"]  # the final evaluation was done
    monkeypatch.setattr(train_module, "save_model", real_save)
    summary = train(str(path), out=out, resume=True, progress=False)
    assert not summary["interrupted"] and summary["timesteps"] == 252
    assert _eval_timesteps(out) == ["100", "200", "252"]  # this model is not scored again


def test_a_signal_after_the_run_settled_is_passed_on_to_the_previous_handler():
    from vine_mujoco.rl.checkpoints import StopOnSignal

    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    seen = []
    before_term = signal.signal(signal.SIGTERM, lambda signum, frame: seen.append(signum))
    try:
        stop = StopOnSignal()
        with pytest.raises(KeyboardInterrupt):
            with stop.handling():
                assert stop.settle() is False  # the run's summary says "not interrupted"
                os.kill(os.getpid(), signal.SIGINT)  # held until the handlers are back
                assert not stop.requested()
        stop = StopOnSignal()
        with stop.handling():
            os.kill(os.getpid(), signal.SIGTERM)
            assert stop.requested() and stop.settle() is True  # acted on: not passed on
        assert seen == []
    finally:
        signal.signal(signal.SIGINT, before)
        signal.signal(signal.SIGTERM, before_term)


def test_train_prints_only_its_json_summary_on_stdout_with_the_progress_bar_on(tmp_path, capsys):
    from vine_mujoco.cli import main

    preset = tiny_preset(tmp_path, timesteps=200)
    assert main(["train", "--preset", str(preset), "--out", str(tmp_path / "run")]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)["timesteps"] == 200  # the bar went to stderr
    assert "train:" in err and "/200 " in err and "train:" not in out


def test_a_resumed_run_ending_a_step_past_its_budget_does_not_score_its_model_twice(tmp_path):
    # interrupted one step after an evaluation, the resumed run's rollouts end a step past
    # each multiple of train_freq: its last evaluation (at the budget) is its last row
    path = tiny_preset(
        tmp_path,
        timesteps=400,
        max_episode_steps=50,
        exploration=LEARNING,
        eval={"frequency": 100, "episodes": 2, "max_steps": 20},
    )
    out = tmp_path / "run"

    def ctrl_c_at_the_first_evaluation(row):
        if row["timesteps"] == 100:
            os.kill(os.getpid(), signal.SIGINT)
        return False

    first = train(str(path), out=out, progress=False, on_eval=ctrl_c_at_the_first_evaluation)
    assert first["interrupted"] and first["timesteps"] % 4 != 0
    summary = train(str(path), out=out, resume=True, progress=False)
    assert summary["timesteps"] > 400 and not summary["interrupted"]
    assert _eval_timesteps(out) == ["100", "200", "300", "400"]
