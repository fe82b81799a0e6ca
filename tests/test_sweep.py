"""Sweeps on Optuna: shared journal storage, interruption and resumption, bad input."""

import importlib.util
import json
import os
import re
import signal
import subprocess
import uuid

import optuna
import pytest
import yaml
from helpers import SCRIPT, cli, cli_out
from optuna.storages.journal import JournalFileBackend, JournalStorage

import vine_mujoco.rl.storage as storage_module
import vine_mujoco.rl.tuning as sweep_module
from vine_mujoco.rl.presets import PRESET_DIR
from vine_mujoco.rl.resolve import resolve_preset
from vine_mujoco.rl.spaces import load_space
from vine_mujoco.rl.storage import masked_url, open_storage
from vine_mujoco.rl.tuning import fail_stale_trials, sweep


def load(path, name):
    return optuna.load_study(study_name=name, storage=JournalStorage(JournalFileBackend(str(path))))


def small_preset(tmp_path, **eval_):
    """The fixed-goal preset with a small buffer, evaluated every 100 steps."""
    p = yaml.safe_load((PRESET_DIR / "fixed-goal.yaml").read_text())
    p["algorithm"]["kwargs"]["buffer_size"] = 2000
    p["exploration"]["learning_starts_episodes"] = 1
    p["eval"] = {"episodes": 1, "max_steps": 30, "frequency": 100, **eval_}
    p["max_episode_steps"] = 50
    path = tmp_path / "small.yaml"
    path.write_text(yaml.safe_dump(p))
    return path


def test_two_workers_at_once_on_one_journal_file_share_one_study(tmp_path):
    log = tmp_path / "study.log"
    args = [
        str(SCRIPT),
        "sweep",
        "--preset",
        "fixed-goal",
        "--study",
        "shared",
        "--storage",
        str(log),
        "--n-trials",
        "2",
        "--timesteps",
        "300",
        "--no-progress",
    ]
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    workers = [
        subprocess.Popen(
            [*args, "--out", str(tmp_path / f"w{k}")],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=env,
        )
        for k in range(2)
    ]
    for w in workers:
        _, err = w.communicate(timeout=300)
        assert w.returncode == 0, err
    study = load(log, "shared")
    states = [t.state.name for t in study.trials]
    assert states == ["COMPLETE"] * 4
    runs = sorted(p.name for k in range(2) for p in (tmp_path / f"w{k}").glob("trial_*"))
    assert runs == [f"trial_{n:04d}" for n in range(4)]  # one run per trial, none twice
    best = yaml.safe_load((tmp_path / "w0" / "best.yaml").read_text())
    assert best["algorithm"]["name"] == "DQN" and best["timesteps"] == 300


def test_an_interrupted_sweep_resumes_its_trial_and_loses_none(tmp_path, monkeypatch):
    preset = small_preset(tmp_path)
    real_train = sweep_module.train
    calls = []

    def interrupted_train(*args, on_eval=None, **kwargs):
        def hook(row):  # Ctrl-C at the first periodic evaluation of the first trial
            if not calls:
                calls.append(row["timesteps"])
                os.kill(os.getpid(), signal.SIGINT)
            return on_eval(row)

        return real_train(*args, on_eval=hook, **kwargs)

    monkeypatch.setattr(sweep_module, "train", interrupted_train)
    first = sweep(preset, "s", n_trials=2, timesteps=400, out=tmp_path / "out", progress=False)
    assert first["interrupted"] and [r["state"] for r in first["this_worker"]] == ["FAIL"]
    run = tmp_path / "out" / "trial_0000"
    state = json.loads((run / "checkpoints" / "latest_state.json").read_text())
    assert 100 <= state["timesteps"] < 400
    monkeypatch.setattr(sweep_module, "train", real_train)
    second = sweep(preset, "s", n_trials=2, timesteps=400, out=tmp_path / "out", progress=False)
    study = load(tmp_path / "out" / "optuna.log", "s")
    assert [t.state.name for t in study.trials] == ["FAIL", "COMPLETE", "COMPLETE"]
    retry = study.trials[1]
    assert retry.params == study.trials[0].params and retry.user_attrs["run"] == str(run)
    # the interrupted run went on from its checkpoint to the budget
    summary = json.loads((run / "summary.json").read_text())
    assert summary["timesteps"] >= 400 and summary["episodes"] > state["episodes"]
    assert not (tmp_path / "out" / "trial_0001").exists()
    assert second["best"]["number"] in (1, 2)


def test_a_trial_whose_worker_died_is_failed_and_queued_again(tmp_path):
    storage, _ = open_storage(None, tmp_path)
    study = optuna.create_study(study_name="x", storage=storage, direction="maximize")
    trial = study.ask()
    trial.suggest_float("algorithm.kwargs.learning_rate", 1e-5, 1e-3, log=True)
    trial.set_user_attr("heartbeat", 1000.0)
    assert fail_stale_trials(study, now=1000.0 + sweep_module.STALE_SECONDS / 2) == []
    assert fail_stale_trials(study, now=1000.0 + 2 * sweep_module.STALE_SECONDS) == [0]
    states = [t.state.name for t in study.get_trials()]
    assert states == ["FAIL", "WAITING"]
    queued = study.get_trials()[1]
    assert queued.system_attrs["fixed_params"] == trial.params


def test_a_seed_study_reports_mean_min_and_max(tmp_path):
    doc = sweep(
        small_preset(tmp_path), "seeds", seeds=2, timesteps=200, out=tmp_path / "o", progress=False
    )
    seeds = sorted(t["params"]["seed"] for t in doc["trials"])
    assert seeds == [0, 1] and doc["seeds"]["n"] == 2 and doc["seeds"]["unfinished"] == []
    values = [t["value"] for t in doc["trials"]]
    assert doc["seeds"]["min"] == min(values) and doc["seeds"]["max"] == max(values)
    again = sweep(
        small_preset(tmp_path), "seeds", seeds=2, timesteps=200, out=tmp_path / "o", progress=False
    )
    assert again["this_worker"] == []  # every seed is done: none runs twice


def test_shipped_search_spaces_fit_their_presets():
    for name in (
        "fixed-goal",
        "varying-goal",
        "obstacle",
        "sac-varying-goal",
        "td3-varying-goal",
        "ddpg-varying-goal",
        "tqc-varying-goal",
    ):
        assert load_space(resolve_preset(name))


def bad_space(tmp_path, text):
    path = tmp_path / "space.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "space, message",
    [
        ("algorithm.kwargs.bogus: {low: 1, high: 2}", "DQN takes no keyword 'bogus'"),
        ("nonsense.key: {choices: [1, 2]}", "nonsense"),
        ("algorithm.kwargs.gamma: {low: 0.99, high: 0.99}", "empty range"),
        ("algorithm.kwargs.gamma: {choices: []}", "non-empty list"),
        ("algorithm.kwargs.gamma: {low: 0.5, high: 1.5}", "gamma must be in (0, 1]"),
        ("algorithm.kwargs.learning_rate: {low: 0, high: 1, log: true}", "needs low > 0"),
    ],
)
def test_bad_search_spaces_are_one_line_errors(tmp_path, capsys, space, message):
    space_file = bad_space(tmp_path, space)
    code, err = cli(
        [
            "sweep",
            "--preset",
            "fixed-goal",
            "--study",
            "b",
            "--n-trials",
            "1",
            "--space",
            space_file,
            "--out",
            tmp_path / "o",
        ],
        capsys,
    )
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err
    assert err.count(space.split(":")[0] + ":") == 1, err  # the key named once
    assert not (tmp_path / "o" / "optuna.log").exists()


@pytest.mark.parametrize(
    "args, message",
    [
        (["--n-trials", "0"], "--n-trials: expected an integer >= 1"),
        (
            ["--n-trials", "1", "--storage", "sqlite:////nonexistent/dir/x.db"],
            "storage: cannot open",
        ),
        # no server there (or, where psycopg is not installed, no driver): one line either way
        (["--n-trials", "1", "--storage", "postgresql://u@127.0.0.1:1/db"], "storage: "),
        (["--n-trials", "1", "--storage", "study.db"], "storage must be an Optuna RDB URL"),
        (["--n-trials", "1", "--preset", "nope"], "preset must be one of"),
        (["--n-trials", "1", "--seeds", "2"], "not allowed with argument"),
        (["--seeds", "2", "--space", "s.yaml"], "space: a seed study reruns the preset"),
    ],
)
def test_bad_sweep_arguments_are_one_line_errors(tmp_path, capsys, args, message):
    base = ["sweep", "--study", "b", "--out", tmp_path / "o"]
    if "--preset" not in args:
        base += ["--preset", "fixed-goal"]
    code, err = cli([*base, *args], capsys)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err


def test_sweep_help_names_the_storage_forms(capsys):
    code, out, _ = cli_out(["sweep", "--help"], capsys)
    assert code == 0 and ".log" in out and "postgresql+psycopg://" in out


def test_a_trial_that_crashes_is_failed_and_the_sweep_goes_on(tmp_path, monkeypatch):
    real_train = sweep_module.train
    calls = []

    def crashing_train(*args, **kwargs):
        calls.append(1)
        if len(calls) == 1:
            raise ZeroDivisionError("integer modulo by zero")
        return real_train(*args, **kwargs)

    monkeypatch.setattr(sweep_module, "train", crashing_train)
    doc = sweep(
        small_preset(tmp_path), "c", n_trials=2, timesteps=150, out=tmp_path / "o", progress=False
    )
    assert [r["state"] for r in doc["this_worker"]] == ["FAIL", "COMPLETE"]
    assert "ZeroDivisionError" in doc["trials"][0]["error"]
    study = load(tmp_path / "o" / "optuna.log", "c")
    assert [t.state.name for t in study.trials] == ["FAIL", "COMPLETE"]  # none left running


def test_ctrl_c_before_training_starts_queues_the_trial_again(tmp_path, monkeypatch):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(sweep_module, "train", interrupted)
    doc = sweep(
        small_preset(tmp_path), "k", n_trials=1, timesteps=150, out=tmp_path / "o", progress=False
    )
    assert doc["interrupted"]
    study = load(tmp_path / "o" / "optuna.log", "k")
    assert [t.state.name for t in study.trials] == ["FAIL", "WAITING"]
    assert "resume_from" not in study.trials[1].user_attrs  # nothing to resume: starts afresh
    assert doc["this_worker"][0]["kept"] is False  # and the CLI says so


@pytest.mark.parametrize(
    "second, message",
    [
        ({"timesteps": 200}, "its trials train for 150 timesteps, this sweep's for 200"),
        ({"seeds": 2, "n_trials": None}, "it is a search study, this sweep is a seeds"),
        ({"preset": "varying-goal"}, "it runs preset 'small', this sweep 'varying-goal'"),
    ],
)
def test_a_sweep_that_would_run_something_else_in_a_study_is_refused(tmp_path, second, message):
    kw = dict(n_trials=1, timesteps=150, out=tmp_path / "o", progress=False)
    sweep(small_preset(tmp_path), "same", **kw)
    preset = second.pop("preset", small_preset(tmp_path))
    with pytest.raises(ValueError, match=re.escape(message)):
        sweep(preset, "same", **{**kw, **second})
    assert len(load(tmp_path / "o" / "optuna.log", "same").trials) == 1  # nothing added


def test_two_storages_in_one_out_are_refused_without_a_running_trial(tmp_path):
    kw = dict(n_trials=1, timesteps=150, out=tmp_path / "o", progress=False)
    sweep(small_preset(tmp_path), "one", **kw)
    other = tmp_path / "other.log"
    with pytest.raises(ValueError, match="holds a run of another study or storage"):
        sweep(small_preset(tmp_path), "one", storage=other, **kw)
    states = [t.state.name for t in load(other, "one").trials]
    assert states == ["FAIL"]


@pytest.mark.parametrize(
    "space, message",
    [
        ("algorithm.kwargs.batch_size: {low: 16, high: 64, log: true, step: 2}", "step is 1"),
        ("algorithm.kwargs.batch_size: {low: 16, high: 64, step: 0}", "step > 0"),
        ("timesteps: {low: 100, high: 1000}", "budget is --timesteps"),
        ("seed: {choices: [0, 1]}", "seeds are studied with --seeds"),
    ],
)
def test_spaces_optuna_or_the_budget_refuse_are_refused_up_front(tmp_path, space, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        load_space(resolve_preset("fixed-goal"), bad_space(tmp_path, space))


def test_a_storage_in_a_missing_folder_is_refused(tmp_path):
    with pytest.raises(ValueError, match="does not exist .* unmounted"):
        open_storage(tmp_path / "missing" / "s.log", tmp_path)


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_during_a_trials_final_evaluation_stops_the_worker(
    tmp_path, monkeypatch, capsys, signum
):
    preset = small_preset(tmp_path)  # evaluations at 100 and the final one (150 or past it)
    real_train = sweep_module.train

    def late_signal_train(*args, on_eval=None, **kwargs):
        def hook(row):
            if row["timesteps"] >= 150:  # the final evaluation: training has ended
                os.kill(os.getpid(), signum)
            return on_eval(row)

        return real_train(*args, on_eval=hook, **kwargs)

    args = ["sweep", "--preset", preset, "--study", "late", "--n-trials", "2"]
    args += ["--timesteps", "150", "--out", tmp_path / "o", "--no-progress"]
    monkeypatch.setattr(sweep_module, "train", late_signal_train)
    before = signal.getsignal(signal.SIGINT)
    try:
        code, err = cli(args, capsys)
    finally:
        signal.signal(signal.SIGINT, before)  # the CLI ignores SIGINT after an interrupt
    assert code == 130 and "interrupted" in err, err
    study = load(tmp_path / "o" / "optuna.log", "late")
    assert [t.state.name for t in study.trials] == ["FAIL", "WAITING"]  # one run, queued again
    monkeypatch.setattr(sweep_module, "train", real_train)
    code, err = cli(args, capsys)
    assert code == 0, err
    study = load(tmp_path / "o" / "optuna.log", "late")
    assert [t.state.name for t in study.trials] == ["FAIL", "COMPLETE", "COMPLETE"]
    run = tmp_path / "o" / "trial_0000"
    assert study.trials[1].user_attrs["run"] == str(run)  # the interrupted run completed
    rows = [r.split(",")[0] for r in (run / "eval.csv").read_text().splitlines()[1:]]
    assert rows[0] == "100" and len(rows) == 2 and int(rows[1]) >= 150  # not repeated
    assert not (tmp_path / "o" / "trial_0001").exists()


URL = "postgresql+psycopg://vine:s3cret@db.example:5432/sweeps"
MASKED = "postgresql+psycopg://vine:***@db.example:5432/sweeps"


@pytest.mark.parametrize("sqlalchemy", [True, False])
@pytest.mark.parametrize(
    "text, shown",
    [
        (URL, MASKED),
        ("postgresql+psycopg://vine@db/sweeps", "postgresql+psycopg://vine@db/sweeps"),
        (
            "postgresql+psycopg://vine@db/s?password=s3cret&sslmode=require",
            "postgresql+psycopg://vine@db/s?password=***&sslmode=require",
        ),
        ("mysql+pymysql://u:p%40ss@h/db", "mysql+pymysql://u:***@h/db"),
        ("sqlite:////tmp/x.db", "sqlite:////tmp/x.db"),
        ("runs/sweeps/x/optuna.log", "runs/sweeps/x/optuna.log"),
    ],
)
def test_a_storage_url_is_shown_with_its_password_masked(monkeypatch, sqlalchemy, text, shown):
    if not sqlalchemy:  # the parse by hand, where SQLAlchemy is not there
        monkeypatch.setattr(storage_module, "make_url", None)
    assert masked_url(text) == shown


def test_a_database_password_is_written_and_shown_masked(tmp_path, monkeypatch, capsys):
    journal = JournalStorage(JournalFileBackend(str(tmp_path / "db.log")))
    opened = []

    def rdb_storage(url):  # a database that answers: the sweep gets the real URL
        opened.append(url)
        return journal

    monkeypatch.setattr(storage_module, "RDBStorage", rdb_storage)
    out = tmp_path / "o"
    kw = dict(storage=URL, n_trials=1, timesteps=150, out=out, progress=False)
    doc = sweep(small_preset(tmp_path), "m", **kw)
    assert opened == [URL] and doc["storage"] == MASKED
    assert json.loads((out / "sweep.json").read_text())["storage"] == MASKED
    assert not [p for p in out.rglob("*") if p.is_file() and b"s3cret" in p.read_bytes()]

    def refusing(url):
        raise RuntimeError(f"connection to {url} failed: password authentication failed")

    monkeypatch.setattr(storage_module, "RDBStorage", refusing)
    with pytest.raises(ValueError, match=re.escape(f"storage: cannot open '{MASKED}'")) as exc:
        open_storage(URL, tmp_path)
    assert "s3cret" not in str(exc.value)


def test_an_unreachable_database_is_one_line_with_the_password_masked(tmp_path, capsys):
    # no server there (or, where psycopg is not installed, no driver): masked either way
    url = "postgresql+psycopg://vine:s3cret@127.0.0.1:1/sweeps"
    args = ["sweep", "--preset", "fixed-goal", "--study", "b", "--n-trials", "1"]
    code, err = cli([*args, "--storage", url, "--out", tmp_path / "o"], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1, err
    assert "'postgresql+psycopg://vine:***@127.0.0.1:1/sweeps'" in err and "s3cret" not in err


@pytest.mark.parametrize(
    "url, driver, names",
    [
        ("postgresql+pg8000://u:s3cret@127.0.0.1:1/db", "pg8000", ["postgresql+psycopg://"]),
        (
            "postgresql+psycopg2://u:s3cret@127.0.0.1:1/db",
            "psycopg2",
            ["postgresql+psycopg://", "pip install psycopg2-binary"],
        ),
        ("mysql://u:s3cret@127.0.0.1:1/db", "MySQLdb", ["mysql+pymysql://", "mysql+mysqldb://"]),
    ],
)
def test_a_missing_database_driver_names_the_url_form_and_the_package(tmp_path, url, driver, names):
    if importlib.util.find_spec(driver) is not None:
        pytest.skip(f"{driver} is installed")
    with pytest.raises(ValueError, match="storage: no database driver for") as exc:
        open_storage(url, tmp_path)
    message = str(exc.value)
    assert f"{driver} is not installed" in message and "s3cret" not in message
    assert all(name in message for name in names), message
    if importlib.util.find_spec("psycopg") is None and "postgresql" in url:
        assert "pip install 'psycopg[binary]'" in message


POSTGRES = os.environ.get("VINE_MUJOCO_TEST_POSTGRES")
"""A PostgreSQL database URL with its password (postgresql+psycopg://USER:PASSWORD@HOST/DB)
for the test against a real server; without it that test is skipped."""


@pytest.mark.skipif(
    not POSTGRES or importlib.util.find_spec("psycopg") is None,
    reason="set VINE_MUJOCO_TEST_POSTGRES to a postgresql+psycopg:// URL (psycopg installed)",
)
def test_two_workers_on_postgresql_share_one_study_and_show_no_password(tmp_path):
    from sqlalchemy.engine import make_url

    password = make_url(POSTGRES).password
    study_name = f"test-{uuid.uuid4().hex[:8]}"
    args = [str(SCRIPT), "sweep", "--preset", "fixed-goal", "--study", study_name]
    args += ["--storage", POSTGRES, "--n-trials", "1", "--timesteps", "150", "--no-progress"]
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    workers = [
        subprocess.Popen(
            [*args, "--out", str(tmp_path / f"w{k}")],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=env,
        )
        for k in range(2)
    ]
    try:
        for w in workers:
            out, err = w.communicate(timeout=300)
            assert w.returncode == 0, err
            assert not password or (password not in out and password not in err)
        study = optuna.load_study(study_name=study_name, storage=POSTGRES)
        assert [t.state.name for t in study.trials] == ["COMPLETE"] * 2
        for k in range(2):
            doc = json.loads((tmp_path / f"w{k}" / "sweep.json").read_text())
            assert doc["storage"] == masked_url(POSTGRES)
            files = [p for p in (tmp_path / f"w{k}").rglob("*") if p.is_file()]
            assert not password or not [p for p in files if password.encode() in p.read_bytes()]
    finally:
        optuna.delete_study(study_name=study_name, storage=POSTGRES)


@pytest.mark.parametrize("study", ["../../etc", "/tmp/abs", "a/b", " ", ".hidden"])
def test_a_study_name_that_is_a_path_is_refused_before_any_file(
    tmp_path, capsys, study, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    args = ["sweep", "--study", study, "--preset", "fixed-goal", "--seeds", "1"]
    code, err = cli(args, capsys)
    assert code == 2 and "--study must be" in err and len(err.strip().splitlines()) == 1, err
    assert list(tmp_path.iterdir()) == []
