"""A workflow that never loses a run: refused outputs, overwrite, Ctrl-C, resume, caches."""

import json
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest
import yaml
from helpers import cli
from stable_baselines3 import DQN

from vine_mujoco.config.outputs import atomic_path, check_output_dir, check_output_file, write_text
from vine_mujoco.rl.presets import PRESET_DIR
from vine_mujoco.rl.train import train

SCRIPT = Path(sys.executable).parent / "vine-mujoco"


def paper_preset(tmp_path, timesteps=3000, per_episode=0.01):
    """The paper's varying-goal preset, small: 100-step episodes on the analytic backend."""
    p = yaml.safe_load((PRESET_DIR / "paper-varying-goal.yaml").read_text())
    p["timesteps"] = timesteps
    p["exploration"]["per_episode"] = per_episode
    p["eval"] = {"frequency": 1000, "episodes": 2, "max_steps": 20}
    path = tmp_path / "small.yaml"
    path.write_text(yaml.safe_dump(p))
    return path


def test_train_refuses_an_out_that_holds_a_run_unless_resume_or_overwrite(tmp_path, monkeypatch):
    preset = paper_preset(tmp_path, timesteps=300)
    out = tmp_path / "run"
    train(str(preset), out=out, progress=False)
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    with pytest.raises(ValueError, match="holds a run .* --resume .* --overwrite"):
        train(str(preset), out=out, progress=False)
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before  # untouched
    # the default --out, runs/PRESET, is guarded the same way
    monkeypatch.chdir(tmp_path)
    train(str(preset), progress=False)
    with pytest.raises(ValueError, match="holds a run"):
        train(str(preset), progress=False)
    # --overwrite replaces the run's own files and keeps anything else
    (out / "notes.txt").write_text("mine")
    (out / "checkpoints" / "mine.txt").write_text("mine too")
    train(str(preset), out=out, overwrite=True, progress=False)
    assert (out / "notes.txt").read_text() == "mine"
    assert (out / "checkpoints" / "mine.txt").read_text() == "mine too"
    rows = [r.split(",")[0] for r in _rows(out / "eval.csv")[1:]]
    assert len(rows) == len(set(rows))  # one evaluation per timestep
    lines = (out / "monitor.csv").read_text().splitlines()
    assert lines[1] == "r,l,t,is_success" and len(lines) == 2 + 3  # 3 episodes, not 6
    with pytest.raises(ValueError, match="at most one"):
        train(str(preset), out=out, overwrite=True, resume=True, progress=False)


def test_a_folder_a_live_run_is_writing_is_refused_and_a_dead_runs_lock_replaced(tmp_path):
    preset = paper_preset(tmp_path, timesteps=300)
    out = tmp_path / "run"
    out.mkdir()
    live = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        (out / ".running").write_text(f"{live.pid}\n")
        with pytest.raises(ValueError, match=rf"is in use by another run \(process {live.pid}\)"):
            train(str(preset), out=out, progress=False)
        with pytest.raises(ValueError, match="is in use by another run"):
            train("3d-obstacle", out=out, resume=True, progress=False)
        assert (out / ".running").read_text() == f"{live.pid}\n" and not (
            out / "config.json"
        ).exists()
    finally:
        live.kill()
        live.wait()
    train(str(preset), out=out, progress=False)  # the dead process's lock is replaced
    assert (out / "summary.json").is_file() and not (out / ".running").exists()
    with pytest.raises(ValueError, match="holds a run"):  # a refused start leaves no lock
        train(str(preset), out=tmp_path / "run", progress=False)
    assert not (out / ".running").exists()


def _rows(path):
    return path.read_text().splitlines()


def _csv(path):
    import csv

    with path.open() as f:
        return list(csv.DictReader(f))


def test_sigint_stops_with_a_checkpoint_and_resume_continues_the_whole_run(tmp_path):
    preset = paper_preset(tmp_path, timesteps=2500)
    out = tmp_path / "run"
    cmd = [str(SCRIPT), "train", "--preset", str(preset), "--out", str(out), "--no-progress"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    monitor = out / "monitor.csv"
    deadline = time.time() + 120
    while time.time() < deadline:  # wait for a few episodes (and a first checkpoint)
        if monitor.is_file() and len(_rows(monitor)) >= 2 + 12:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and "--resume" in stderr
    first = json.loads(stdout)
    assert first["interrupted"] and first["timesteps"] < 2500
    state = json.loads((out / "checkpoints" / "latest_state.json").read_text())
    assert state["timesteps"] == first["timesteps"]
    assert state["episodes"] == len(_rows(monitor)) - 2  # every finished episode counted
    monitor_before, progress_before = _rows(monitor), _csv(out / "progress.csv")
    assert progress_before

    summary = train(str(preset), out=out, resume=True, progress=False)  # the CLI's resume
    assert summary["timesteps"] == 2500 and not summary["interrupted"]
    monitor_after = _rows(monitor)
    assert monitor_after[: len(monitor_before)] == monitor_before  # history kept, appended
    assert summary["episodes"] == len(monitor_after) - 2  # the summary covers the whole run
    t = [float(r.split(",")[2]) for r in monitor_after[2:]]
    assert t == sorted(t)  # the monitor's clock goes on across the resume
    assert sum(int(r.split(",")[1]) for r in monitor_after[2:]) <= 2500
    progress_after = _csv(out / "progress.csv")
    assert len(progress_after) > len(progress_before)
    for old, new in zip(progress_before, progress_after, strict=False):  # rows kept, appended
        assert {k: v for k, v in new.items() if k in old} == old
    assert summary["train_seconds"] >= first["train_seconds"]
    # the exploration schedule went on from the checkpoint's episode count
    model = DQN.load(out / "final_model.zip", device="cpu")
    assert model.exploration_rate == pytest.approx(max(0.0, 1.0 - 0.01 * summary["episodes"]))


def test_sigint_during_the_start_evaluation_saves_a_checkpoint_and_resume_redoes_it(tmp_path):
    p = yaml.safe_load(paper_preset(tmp_path, timesteps=300).read_text())
    p["eval"] = {"frequency": 1000, "episodes": 60, "max_steps": 100, "at_start": True}
    preset = tmp_path / "start.yaml"
    preset.write_text(yaml.safe_dump(p))
    out = tmp_path / "run"
    cmd = [str(SCRIPT), "train", "--preset", str(preset), "--out", str(out), "--no-progress"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while time.time() < deadline and not (out / "config.json").is_file():
        time.sleep(0.05)
    time.sleep(1.0)  # inside the start's 60 episodes (seconds)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and "--resume" in stderr
    assert (out / "checkpoints" / "latest.zip").is_file() and not (out / "eval.csv").exists()
    summary = train(str(preset), out=out, resume=True, progress=False)
    rows = _csv(out / "eval.csv")
    assert int(rows[0]["timesteps"]) < 100  # the start's weights scored (no gradient step yet)
    assert len(rows) == 1 and summary["timesteps"] == 300  # no step learnt


def test_resume_refuses_a_run_without_a_checkpoint_or_with_another_preset(tmp_path):
    preset = paper_preset(tmp_path, timesteps=300)
    with pytest.raises(ValueError, match="no checkpoint"):
        train(str(preset), out=tmp_path / "none", resume=True, progress=False)
    train(str(preset), out=tmp_path / "r", progress=False)
    with pytest.raises(ValueError, match="already has 300 timesteps, the budget is 300"):
        train(str(preset), out=tmp_path / "r", resume=True, progress=False)
    with pytest.raises(ValueError, match="seed differs .* --seed 0"):
        train(str(preset), out=tmp_path / "r", resume=True, seed=4, timesteps=400, progress=False)
    with pytest.raises(ValueError, match="n_envs differs .* --n-envs 1"):
        train(str(preset), out=tmp_path / "r", resume=True, n_envs=2, timesteps=400, progress=False)
    with pytest.raises(
        ValueError, match=r"algorithm.kwargs.learning_rate differs .* \(0.1 there, 0.5 now\)"
    ):
        train(
            str(preset),
            out=tmp_path / "r",
            resume=True,
            learning_rate=0.5,
            timesteps=400,
            progress=False,
        )
    assert not list((tmp_path / "r").glob("env*.monitor.csv"))  # refused before any work


def test_a_truncated_planner_cache_is_searched_again(tmp_path):
    from vine_mujoco.config.task import NavConfig
    from vine_mujoco.rl.planning import cached_search, config_key

    config = NavConfig(backend="analytic")
    table = cached_search(config, 12, tmp_path)
    path = tmp_path / f"planner-{config_key(config, 12)}.npz"
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])  # a crash mid-write of an older version
    with pytest.raises(zipfile.BadZipFile):
        np.load(path)["s"]
    with pytest.warns(UserWarning, match="unreadable"):
        again = cached_search(config, 12, tmp_path)
    np.testing.assert_array_equal(again.tip, table.tip)
    assert path.read_bytes() == data or np.load(path)["s"].size == table.n_nodes


def test_the_planner_cache_key_names_the_package_and_mujoco_versions(monkeypatch):
    import mujoco

    from vine_mujoco.config.task import NavConfig
    from vine_mujoco.rl import planning, search_keys

    config = NavConfig(backend="analytic")
    key = planning.config_key(config, 20)
    monkeypatch.setattr(mujoco, "__version__", "9.9.9")
    assert planning.config_key(config, 20) != key
    monkeypatch.undo()
    monkeypatch.setattr(search_keys, "package_version", lambda: "0.0.0")
    assert planning.config_key(config, 20) != key


def test_atomic_writes_leave_the_old_file_when_writing_fails(tmp_path):
    path = tmp_path / "doc.json"
    write_text(path, "old")
    with pytest.raises(RuntimeError):
        with atomic_path(path) as tmp:
            tmp.write_text("half")
            raise RuntimeError("crash mid-write")
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["doc.json"]  # no temp file left


def test_output_paths_are_checked_before_the_work(tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(ValueError, match="is a file"):
        check_output_file(tmp_path / "file" / "out.json", "--json")
    with pytest.raises(ValueError, match="is a directory"):
        check_output_file(tmp_path, "--json")
    with pytest.raises(ValueError, match=r"must end in one of \('.mp4', '.gif'\)"):
        check_output_file(tmp_path / "v.avi", "--out", (".mp4", ".gif"))
    assert check_output_file(tmp_path / "new" / "deeper" / "out.json") == (
        tmp_path / "new" / "deeper" / "out.json"
    )
    assert not (tmp_path / "new").exists() and list(tmp_path.iterdir()) == [tmp_path / "file"]
    with pytest.raises(ValueError, match="must name a folder"):
        check_output_dir("", "out")
    if Path("/proc/self").is_dir():  # a folder where nothing can be created, root or not
        with pytest.raises(ValueError, match="cannot create '/proc/nope/run'"):
            check_output_dir("/proc/nope/run", "--out")
        with pytest.raises(ValueError, match="cannot create '/proc/nope'"):
            check_output_file("/proc/nope/e.json", "--json")


def test_an_empty_path_argument_is_a_one_line_error(tmp_path):
    res = subprocess.run(
        [str(SCRIPT), "train", "--preset", "fixed-goal", "--timesteps", "100", "--out", ""],
        capture_output=True, text=True, timeout=120, cwd=tmp_path,
    )  # fmt: skip
    assert res.returncode == 2 and "argument --out: must name a file or folder" in res.stderr
    assert list(tmp_path.iterdir()) == []  # nothing trained into the current folder


def test_evaluate_with_an_unwritable_json_fails_before_the_work(tmp_path, capsys, monkeypatch):
    import vine_mujoco.rl.evaluate as evaluate_module

    def no_search(*args, **kwargs):
        raise AssertionError("the planner searched before the output was checked")

    monkeypatch.setattr(evaluate_module, "cached_search", no_search)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "file").write_text("x")
    code, err = cli(
        ["evaluate", "--policy", "planner", "--scenario", "obstacle",
         "--json", tmp_path / "file" / "e.json", "--no-progress"], capsys,
    )  # fmt: skip
    assert code == 2 and "is a file" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "runs").exists()


def test_atomic_writes_keep_the_usual_file_permissions(tmp_path):
    import os
    import stat

    path = write_text(tmp_path / "new.txt", "x")
    mask = os.umask(0o022)
    os.umask(mask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~mask
    path.chmod(0o640)
    write_text(path, "y")
    assert stat.S_IMODE(path.stat().st_mode) == 0o640  # an existing file keeps its mode


@pytest.mark.parametrize("gap_s", [0.02, 0.3])
def test_a_second_ctrl_c_never_breaks_the_checkpoint(tmp_path, gap_s):
    preset = paper_preset(tmp_path, timesteps=2500)
    out = tmp_path / "run"
    cmd = [str(SCRIPT), "train", "--preset", str(preset), "--out", str(out), "--no-progress"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while time.time() < deadline:  # past the first checkpoint (1,000 steps)
        state = out / "checkpoints" / "latest_state.json"
        if state.is_file():
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    time.sleep(gap_s)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr
    summary = train(str(preset), out=out, resume=True, progress=False)
    assert summary["timesteps"] >= 2500  # the checkpoint left is whole


def test_a_run_stopped_before_its_first_evaluation_names_no_best_model(tmp_path):
    preset = paper_preset(tmp_path, timesteps=4000)
    p = yaml.safe_load(preset.read_text())
    p["eval"]["frequency"] = 100_000
    preset.write_text(yaml.safe_dump(p))
    out = tmp_path / "run"
    cmd = [str(SCRIPT), "train", "--preset", str(preset), "--out", str(out), "--no-progress"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    monitor = out / "monitor.csv"
    while time.time() < deadline and not (monitor.is_file() and len(_rows(monitor)) >= 3):
        time.sleep(0.05)  # training has started: an episode is done
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] and summary["best_eval"] is None and summary["best_model"] is None


def test_a_run_saved_before_a_preset_key_existed_resumes(tmp_path):
    preset = paper_preset(tmp_path, timesteps=300)
    out = tmp_path / "run"
    train(str(preset), out=out, progress=False)
    doc = json.loads((out / "config.json").read_text())
    del doc["preset"]["env"]["action_space"]  # a 0.3 run: no action_space yet
    del doc["preset"]["algorithm"]["action_noise"]
    (out / "config.json").write_text(json.dumps(doc))
    summary = train(str(preset), out=out, timesteps=500, resume=True, progress=False)
    assert summary["timesteps"] >= 500
    # a key that differs from the default is still a mismatch
    doc["preset"]["env"]["action_space"] = "continuous"
    (out / "config.json").write_text(json.dumps(doc))
    with pytest.raises(ValueError, match="env.action_space differs"):
        train(str(preset), out=out, timesteps=700, resume=True, progress=False)
