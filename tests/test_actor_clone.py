"""The planner distilled into a continuous agent: the actor fit and scenario clone chains."""

import numpy as np
import pytest
import torch
import yaml

from vine_mujoco.config.clone import CloneChainConfig
from vine_mujoco.config.schema import parse
from vine_mujoco.config.task import NavConfig
from vine_mujoco.envs.actions import ACTIONS, action_deltas
from vine_mujoco.rl.actor_clone import CORNERS, corner_policy, fit_actor, nearest_corner
from vine_mujoco.rl.agents import agent_env_options, load_agent
from vine_mujoco.rl.set_shards import load_set_shards
from vine_mujoco.rl.train import train

SCENARIO = {
    "kind": "clone",
    "scenario": "varying-goal",
    "observation": "paper",
    "init": "continuous-varying-goal",
    "max_steps": 30,
    "epochs": 1,
    "threads": 1,
    "steps": [
        {"name": "base", "seed": 7, "scenes": 1, "goals": 40, "near": 2},
        {"name": "r0", "train": ["base"]},
        {
            "name": "d1",
            "seed": 8,
            "scenes": 1,
            "goals": 10,
            "model": "r0",
            "reuse": "base",
            "approach": True,
        },
        {"name": "r1", "train": ["base", "d1"], "epochs": 2, "learning_rate": 0.0001},
    ],
}
"""The paper's free scene: labels of 40 goals, the shipped TD3 actor fitted, DAgger, refit."""


def test_the_corners_are_the_discrete_actions_rates_exactly():
    c = NavConfig(action_space="continuous")
    for i, corner in enumerate(CORNERS):
        assert action_deltas(c, None, tuple(map(float, corner)), 1.0, 0.0) == action_deltas(
            NavConfig(), [(s * c.curvature_rate, g) for s, g in ACTIONS], i, 1.0, 0.0
        )
    assert nearest_corner(CORNERS + 0.3 * np.sign(-CORNERS)).tolist() == [0, 1, 2, 3, 4, 5]


def test_the_actor_fit_learns_the_sets_and_their_mirrors_and_the_target_follows():
    model = load_agent("continuous-varying-goal")
    rng = np.random.default_rng(0)
    obs = rng.uniform(model.observation_space.low, model.observation_space.high, (200, 9))
    obs[:, 1] = rng.uniform(-2, 2, 200)
    obs = obs.astype(np.float32)
    sets = np.zeros((200, 6), dtype=bool)
    sets[np.arange(200), np.where(obs[:, 5] > 0, 1, 5)] = True  # goal left: 1, right: 5
    sets[::4, 3] = True  # some labels allow growing straight too
    history = fit_actor(model, obs, sets, epochs=60, learning_rate=1e-3, seed=0, batch_size=64)
    assert history[-1]["accuracy"] > 0.97 and history[-1]["loss"] < history[0]["loss"]
    act = corner_policy(model)
    assert np.mean([sets[i, act(obs[i])] for i in range(200)]) > 0.97
    a, t = model.policy.actor.state_dict(), model.policy.actor_target.state_dict()
    assert all(torch.equal(a[k], t[k]) for k in a)


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"scenario": "clutter"}, "scenario must be one of"),
        ({"observation": "scene"}, "observation: a scenario chain's agent sees the paper's"),
        ({"init": ""}, "init: a scenario chain fits a continuous agent's actor"),
        ({"scenario": "", "observation": "scene"}, "init: only a scenario chain"),
        (
            {"steps": [{"name": "a", "seed": 1, "scenes": 2}, {"name": "r", "train": ["a"]}]},
            r"steps\[0\].scenes: a scenario chain labels its one scene",
        ),
        (
            {
                "steps": [
                    {"name": "a", "seed": 1, "scenes": 1},
                    {"name": "r", "train": ["a"], "net_arch": [32]},
                ]
            },
            r"steps\[1\].net_arch: an actor round fits init's network",
        ),
        (
            {
                "steps": [
                    {"name": "a", "seed": 1, "scenes": 1},
                    {"name": "r", "train": ["a"], "features": "arc"},
                ]
            },
            r"steps\[1\].features: an actor round",
        ),
        (
            {
                "steps": [
                    {"name": "a", "seed": 1, "scenes": 1},
                    {"name": "r", "train": ["a"], "goals": 5},
                ]
            },
            "goals: step 'r' is a round; goals are a stage's",
        ),
        (
            {"steps": [{"name": "a", "seed": 1, "scenes": 1, "epochs": 3}]},
            "epochs, learning_rate: step 'a' is a stage",
        ),
        (
            {
                "steps": [
                    {"name": "a", "seed": 1, "scenes": 1},
                    {"name": "r", "train": ["a"], "learning_rate": -1},
                ]
            },
            "learning_rate must be a number >= 0",
        ),
    ],
)
def test_a_bad_scenario_chain_is_refused_naming_its_key(changes, message):
    with pytest.raises(ValueError, match=message):
        parse(CloneChainConfig, {**SCENARIO, **changes})


def test_a_scenario_chain_with_a_discrete_init_is_refused_before_any_work(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump({**SCENARIO, "init": "obstacle"}))
    with pytest.raises(ValueError, match="init: 'obstacle' acts discretely"):
        train(path, out=tmp_path / "run", n_envs=1, progress=False)
    assert not (tmp_path / "run").exists()


def test_a_scenario_chain_fits_the_agent_s_actor_and_its_dagger_drives_the_scene(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(SCENARIO))
    s = train(path, out=tmp_path / "run", n_envs=1, progress=False)
    base, r0, d1, r1 = s["steps"]
    assert base["scenes"] == 1 and base["labels"] > 40 and base["rollout_labels"] == 0
    assert d1["labels"] == d1["rollout_labels"] > 0  # reuse with other goals: the actor's states
    assert 0 < d1["approach_labels"] < d1["labels"]  # goals out of the 30-step search's reach
    assert r0["start"] == "continuous-varying-goal" and r1["start"].endswith("rounds/r0.zip")
    assert len(r1["history"]) == 2 and r1["labels"] == base["labels"] + d1["labels"]
    out = tmp_path / "run"
    assert agent_env_options(out / "model.zip") == {
        "action_space": "continuous",
        "observation": "paper",
    }
    model = load_agent(out / "model.zip")
    assert type(model).__name__ == "TD3"
    lost = load_set_shards([out / "stages" / "d1"])["cost"] < 0
    assert lost.sum() == d1["approach_labels"]
    d = load_set_shards([out / "stages" / "base"])
    act = corner_policy(model)
    hits = np.mean([d["sets"][i, act(d["obs"][i])] for i in range(len(d["obs"]))])
    assert hits > 0.9  # the fitted actor picks an optimal action at the labelled states
    again = train(path, out=out, n_envs=1, progress=False, resume=True)
    assert [r["labels"] for r in again["steps"]] == [r["labels"] for r in s["steps"]]


def test_the_actor_fit_refuses_bad_weights_and_sets_before_any_step():
    model = load_agent("continuous-varying-goal")
    before = {k: v.clone() for k, v in model.policy.actor.state_dict().items()}
    obs, sets = np.zeros((3, 9), dtype=np.float32), np.eye(6, dtype=bool)[:3]
    with pytest.raises(ValueError, match="weights: give N finite non-negative"):
        fit_actor(model, obs, sets, 1, 1e-3, 0, weights=np.array([1.0, -1.0, 1.0]))
    with pytest.raises(ValueError, match="sets: every label needs"):
        fit_actor(model, obs, np.zeros((3, 6), dtype=bool), 1, 1e-3, 0)
    with pytest.raises(ValueError, match="learning_rate must be > 0"):
        fit_actor(model, obs, sets, 1, 0.0, 0)
    after = model.policy.actor.state_dict()
    assert all(torch.equal(before[k], after[k]) for k in before)
