"""Clone chains (``kind: clone``): the preset, set-label shards, the run folder, resume, Ctrl-C."""

import json

import numpy as np
import pytest
import torch
import yaml

from tests.helpers import cli, cli_out
from vine_mujoco.config.clone import CloneChainConfig
from vine_mujoco.config.schema import parse
from vine_mujoco.rl import train_clone
from vine_mujoco.rl.agents import agent_env_options, load_agent
from vine_mujoco.rl.presets import load_clone_preset
from vine_mujoco.rl.set_shards import SET_FIELDS, load_set_shards
from vine_mujoco.rl.train import train

TINY = {
    "kind": "clone",
    "max_steps": 18,
    "epochs": 1,
    "steps": [
        {"name": "base", "seed": 2, "scenes": 2, "goals": 20, "near": 3},
        {"name": "r0", "train": ["base"], "features": "arc"},
        {"name": "d1", "seed": 2, "scenes": 2, "goals": 20, "model": "r0", "reuse": "base"},
        {"name": "r1", "train": ["base", "d1"]},
    ],
}
"""A chain of two small scenes: labels, a clone, its DAgger on the same searches, a clone."""


def _preset(tmp_path, **changes):
    path = tmp_path / "tiny.yaml"
    path.write_text(yaml.safe_dump({**TINY, **changes}))
    return path


def _same_weights(a, b):
    wa, wb = load_agent(a).q_net.state_dict(), load_agent(b).q_net.state_dict()
    return wa.keys() == wb.keys() and all(torch.equal(wa[k], wb[k]) for k in wa)


@pytest.fixture(scope="module")
def whole(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("chain")
    summary = train(_preset(tmp), out=tmp / "run", n_envs=1, progress=False)
    return tmp, summary


def test_the_generalist_preset_is_a_chain_whose_steps_name_earlier_ones():
    cfg = load_clone_preset("generalist")
    assert cfg.observation == "scene" and cfg.max_steps == 200 and cfg.steps[-1].is_round
    stages = [s for s in cfg.steps if not s.is_round]
    seeds = [range(s.seed, s.seed + s.scenes) for s in stages if not s.reuse]
    flat = [x for r in seeds for x in r]
    assert len(flat) == len(set(flat))  # every searched scene once
    assert min(flat) == 100000 and max(flat) < 200000  # training seeds only (validation 200000+)
    assert load_clone_preset("obstacle") is None
    listed = load_clone_preset("generalist-obstacles")  # the same chain on the obstacle list
    assert listed.observation == "obstacles" and listed.steps == cfg.steps


@pytest.mark.parametrize(
    "steps, message",
    [
        ([{"name": "a", "seed": 1, "scenes": 1}], "the last step must be a round"),
        ([{"name": "r", "train": ["x"]}], r"steps\[0\].train: 'x' is no earlier stage"),
        (
            [{"name": "a", "seed": 1, "scenes": 1, "model": "a"}, {"name": "r", "train": ["a"]}],
            r"steps\[0\].model: 'a' is no earlier round",
        ),
        (
            [
                {"name": "a", "seed": 1, "scenes": 2},
                {"name": "r", "train": ["a"]},
                {"name": "b", "seed": 1, "scenes": 1, "model": "r", "reuse": "a"},
                {"name": "q", "train": ["b"]},
            ],
            r"steps\[2\].reuse: 'a' labels seeds 1..2",
        ),
        ([{"name": "a", "seed": 1, "scenes": 1, "reuse": "a"}], "reuse: step 'a' drives"),
        ([{"name": "a", "seed": 1, "scenes": 1, "approach": True}], "approach: step 'a' labels"),
        ([{"name": "r", "train": ["a"], "scenes": 3}], "train: step 'r' is a round"),
        ([{"name": "a b", "seed": 1, "scenes": 1}], "name must be letters"),
        ([{"name": "a", "seed": 1, "scenes": 1, "features": "x"}], "features must be one of"),
        ([{"name": "a", "seed": 1, "scenes": 1, "color": 1}], "color: unknown key"),
        ([{"name": "r", "train": ["a"], "net_arch": [0]}], "net_arch must be integers >= 1"),
    ],
)
def test_a_bad_chain_is_refused_naming_its_key(steps, message):
    with pytest.raises(ValueError, match=message):
        parse(CloneChainConfig, {"kind": "clone", "steps": steps})


def test_a_chain_writes_its_stages_and_rounds_and_its_model_loads_like_a_shipped_agent(whole):
    tmp, s = whole
    assert not s["interrupted"] and [r["step"] for r in s["steps"]] == ["base", "r0", "d1", "r1"]
    base, r0, d1, r1 = s["steps"]
    assert base["scenes"] == 2 and base["rollout_labels"] == 0 and base["labels"] > 0
    assert d1["labels"] == d1["rollout_labels"] > 0  # reuse: the clone's states only
    assert r0["labels"] == base["labels"] and r1["labels"] == base["labels"] + d1["labels"]
    assert sum(r["scenes"] for r in base["by_obstacles"]) == 2
    out = tmp / "run"
    d = load_set_shards([out / "stages" / "d1"])
    assert (d["source"] == 1).all() and d["sets"][np.arange(len(d["obs"])), :].any(axis=1).all()
    assert agent_env_options(out / "model.zip")["observation"] == "scene"
    assert _same_weights(out / "model.zip", out / "rounds" / "r1.zip")
    assert json.loads((out / "summary.json").read_text())["model"] == str(out / "model.zip")


def test_an_interrupted_chain_keeps_its_shards_and_resumes_to_the_whole_run(whole, monkeypatch):
    tmp, _ = whole
    real, calls = train_clone.write_set_shard, []

    def flaky(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt  # Ctrl-C while the second scene is labelled
        return real(*args, **kwargs)

    monkeypatch.setattr(train_clone, "write_set_shard", flaky)
    cut = train(_preset(tmp), out=tmp / "cut", n_envs=1, progress=False)
    assert cut["interrupted"] and cut["steps"][0]["scenes"] == 1
    assert not (tmp / "cut" / "summary.json").exists()
    kept = sorted(p.name for p in (tmp / "cut" / "stages" / "base").iterdir())
    assert kept == ["scene-0000002.npz"]
    monkeypatch.setattr(train_clone, "write_set_shard", real)
    with pytest.raises(ValueError, match="holds a run"):
        train(_preset(tmp), out=tmp / "cut", n_envs=1, progress=False)
    with pytest.raises(ValueError, match=r"differs from the run's in \['epochs'\]"):
        train(_preset(tmp, epochs=2), out=tmp / "cut", n_envs=1, resume=True, progress=False)
    done = train(_preset(tmp), out=tmp / "cut", n_envs=1, resume=True, progress=False)
    assert not done["interrupted"] and done["steps"][0]["labelled_now"] == 1
    for stage in ("base", "d1"):
        a = load_set_shards([tmp / "cut" / "stages" / stage])
        b = load_set_shards([tmp / "run" / "stages" / stage])
        assert all(np.array_equal(a[k], b[k]) for k in ("obs", "sets", "action", "source"))
    assert _same_weights(tmp / "cut" / "model.zip", tmp / "run" / "model.zip")


def test_a_shard_holds_the_sets_and_the_search_a_later_stage_drives_on(whole):
    tmp, _ = whole
    z = np.load(tmp / "run" / "stages" / "base" / "scene-0000002.npz")
    assert set(SET_FIELDS) <= set(z.files) and {"succ", "table_s", "table_tip"} <= set(z.files)
    sets, action = z["sets"], z["action"]
    on = action >= 0  # the planner's own action lies in its optimal set
    assert sets[np.flatnonzero(on), action[on]].all()
    info = json.loads(str(z["info"]))
    assert info["seed"] == 2 and info["labels"] == len(action)
    assert info["nodes"] == len(z["table_s"])


def test_clone_overrides_other_than_seed_and_n_envs_are_refused(tmp_path, capsys):
    code, err = cli(
        ["train", "--preset", _preset(tmp_path), "--timesteps", "10", "--out", tmp_path / "x"],
        capsys,
    )
    assert code == 2 and "timesteps: not an option of a clone preset" in err
    assert not (tmp_path / "x").exists()
    code, out, err = cli_out(
        ["train", "--preset", _preset(tmp_path), "--n-envs", "0", "--out", tmp_path / "y"], capsys
    )
    assert code == 2


def test_ctrl_c_after_a_stage_s_last_shard_stops_before_the_next_step(whole, monkeypatch):
    tmp, _ = whole

    def stop_in_stage(self, step):  # the stage finished, then Ctrl-C before the round
        self._stopped = True
        return {"step": step.name, "interrupted": False}

    monkeypatch.setattr(train_clone.CloneChainRun, "_stage", stop_in_stage)
    cut = train(_preset(tmp), out=tmp / "stop", n_envs=1, progress=False)
    assert cut["interrupted"] and [r["step"] for r in cut["steps"]] == ["base"]
    assert cut["resume_from"] == "base"  # its shards are not on disk here


def test_a_renamed_copy_of_the_preset_resumes_and_a_kind_typo_is_named(whole, tmp_path, capsys):
    tmp, _ = whole
    copy = tmp_path / "renamed.yaml"
    copy.write_text(_preset(tmp).read_text())
    again = train(copy, out=tmp / "run", n_envs=1, resume=True, progress=False)
    assert not again["interrupted"] and all(r.get("labelled_now", 0) == 0 for r in again["steps"])
    code, err = cli(["train", "--preset", _preset(tmp_path, kind="clonee")], capsys)
    assert code == 2 and "kind must be 'clone'" in err and "known keys" not in err
    code, err = cli(
        ["train", "--preset", _preset(tmp_path), "--num-threads", "3", "--out", tmp_path / "t"],
        capsys,
    )
    assert code == 2 and "--num-threads: not an option of a clone preset" in err
    assert not (tmp_path / "t").exists()


def test_ctrl_c_during_the_kernels_warm_up_waits_for_them_and_then_stops():
    import os
    import signal

    from vine_mujoco.rl import distill

    done = []
    with pytest.raises(KeyboardInterrupt):
        with distill.deferred_interrupt():
            os.kill(os.getpid(), signal.SIGINT)  # delivered now, held until the block ends
            done.append(True)
    assert done == [True] and signal.getsignal(signal.SIGINT) is signal.default_int_handler
    with distill.deferred_interrupt():  # no signal: nothing raised
        pass


def test_a_chain_on_the_obstacle_list_labels_and_fits_the_set_encoder(tmp_path):
    steps = TINY["steps"][:2]
    summary = train(_preset(tmp_path, observation="obstacles", steps=steps), out=tmp_path / "run",
                    n_envs=1, progress=False)  # fmt: skip
    out = tmp_path / "run"
    d = load_set_shards([out / "stages" / "base"])
    assert d["obs"].shape[1] == 15 + 7 * 8  # the pose and 8 zones: the test scenes' most
    assert summary["steps"][1]["labels"] == len(d["obs"])
    model = load_agent(out / "model.zip")
    assert type(model.q_net.features_extractor).__name__ == "ObstacleSetFeatures"
    assert agent_env_options(out / "model.zip")["observation"] == "obstacles"
