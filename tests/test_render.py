import json

import imageio.v2 as imageio
import numpy as np
import pytest
from helpers import cli, cli_out

from vine_mujoco.cli import main
from vine_mujoco.config import PAPER_OBSTACLE
from vine_mujoco.envs import VineNavEnv
from vine_mujoco.rl.policies import greedy_policy, make_policy


def red_pixels(frame):
    r, g, b = (frame[..., i].astype(int) for i in range(3))
    return int(np.sum((r > 150) & (g < 110) & (b < 110)))


@pytest.mark.parametrize("backend", ["mujoco", "analytic"])
def test_rgb_frames_have_the_requested_size_and_show_the_vine(backend):
    env = VineNavEnv(
        render_mode="rgb_array",
        width=320,
        height=240,
        backend=backend,
        obstacles=(PAPER_OBSTACLE,),
        goal=(2.0, 2.5),
    )
    env.reset(seed=0)
    first = env.render()
    assert first.shape == (240, 320, 3) and first.dtype == np.uint8
    for _ in range(15):
        env.step(1)
    frame = env.render()
    env.close()
    # The vine is red: a 2.5 m vine is clearly visible, and longer than the 1 m one.
    assert red_pixels(first) > 30
    assert red_pixels(frame) > 1.5 * red_pixels(first)


def test_both_backends_draw_the_same_free_vine():
    frames = []
    for backend in ("mujoco", "analytic"):
        env = VineNavEnv(
            render_mode="rgb_array", width=320, height=240, backend=backend, goal=(3.0, 1.0)
        )
        env.reset(seed=0)
        for a in [1, 1, 3, 3, 1, 5]:
            env.step(a)
        frames.append(env.render().astype(int))
        env.close()
    assert np.mean(np.abs(frames[0] - frames[1])) < 1.0


def test_peek_distance_looks_ahead_without_changing_the_state():
    env = VineNavEnv(backend="mujoco", obstacles=(PAPER_OBSTACLE,), goal=(1.6, 2.3))
    env.reset(seed=0)
    for _ in range(20):
        env.step(1)
    before = env._backend.tip.copy()
    peeks = [env.peek_distance(a) for a in range(6)]
    np.testing.assert_array_equal(env._backend.tip, before)
    a = greedy_policy()(None, env)
    assert a == int(np.argmin(peeks))
    _, _, _, _, info = env.step(a)
    assert info["distance"] == pytest.approx(peeks[a], abs=1e-9)


def test_bad_policies_are_clear_errors(tmp_path):
    with pytest.raises(ValueError, match="policy must be"):
        make_policy("smart")
    with pytest.raises(ValueError, match="does not exist"):
        make_policy(str(tmp_path / "missing.zip"))
    (tmp_path / "bad.zip").write_text("not a model")
    with pytest.raises(ValueError, match="not a loadable"):
        make_policy(str(tmp_path / "bad.zip"))


@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
def test_render_cli_writes_a_readable_video(tmp_path, suffix, capsys):
    out = tmp_path / f"v{suffix}"
    code, stdout, stderr = cli_out(
        [
            "render",
            "--policy",
            "greedy",
            "--goal",
            2,
            1,
            "--obstacle",
            1,
            2,
            0.5,
            "--max-steps",
            6,
            "--width",
            160,
            "--height",
            128,
            "--out",
            out,
            "--no-progress",
        ],
        capsys,
    )
    assert code == 0, stderr
    summary = json.loads(stdout)
    assert summary["episodes"][0]["steps"] == 6
    frames = (
        imageio.mimread(out)
        if suffix == ".gif"
        else [f for f in imageio.get_reader(out, format="FFMPEG")]
    )
    assert len(frames) >= 7
    assert frames[0].shape[:2] == (128, 160)


def test_render_cli_rejects_bad_input_with_exit_code_2(tmp_path, capsys):
    for args in (
        ["--policy", str(tmp_path / "none.zip")],
        ["--out", "x.avi"],
        ["--obstacle", "0.1", "0", "0.5"],
        ["--episodes", "0"],
    ):
        code, err = cli(["render", "--no-progress", *args], capsys)
        assert code == 2 and len(err.strip().splitlines()) == 1, (args, err)


def test_bench_cli_reports_every_field(tmp_path, capsys):
    out = tmp_path / "b.json"
    code, stdout, stderr = cli_out(
        ["bench", "--steps", "60", "--scene", "clutter", "--json", str(out), "--no-progress"],
        capsys,
    )
    assert code == 0, stderr
    doc = json.loads(out.read_text())
    assert set(doc["env_steps_per_s"]) == {
        "analytic_free",
        "analytic_obstacle",
        "mujoco_free",
        "mujoco_obstacle",
        "mujoco_scene",
        "mujoco_3d",
    }
    spatial = doc["details"]["mujoco_3d"]  # in contact with a post, its steps and ratio
    assert spatial["steps_per_s_in_contact"] == doc["env_steps_per_s"]["mujoco_3d"] > 0
    assert spatial["overhead_ratio"] > 1.0 and spatial["settle_loop"] == "compiled"
    assert spatial["vs_planar_in_contact"] == pytest.approx(
        spatial["steps_per_s"] / doc["env_steps_per_s"]["mujoco_obstacle"]
    )
    scene = doc["details"]["mujoco_scene"]  # every step timed, most of them in contact
    assert scene["steps_timed"] == 60 and scene["contact_fraction"] >= 0.5
    assert scene["overhead_ratio"] > 1.0 and scene["steps_per_s_in_contact"] > 0
    assert all(v > 0 for v in doc["env_steps_per_s"].values())
    assert doc["mj_step_us"] > 0 and doc["substeps_per_env_step"] >= 1
    assert doc["overhead_ratio"] > 0
    mj = doc["details"]["mujoco_obstacle"]
    assert mj["overhead_ratio_all_steps"] >= mj["overhead_ratio"] * (1 - 1e-12)
    assert mj["steps_stalled"] >= 0
    assert doc["details"]["compiled_settle"] is True  # the settle this bench times


def test_render_cli_runs_a_saved_sb3_model(tmp_path, capsys):
    from stable_baselines3 import DQN

    env = VineNavEnv(backend="analytic", goal=(2.0, 1.0))
    model = DQN("MlpPolicy", env, learning_starts=0, seed=0, device="cpu")
    zip_path = tmp_path / "dqn.zip"
    model.save(zip_path)
    out = tmp_path / "dqn.gif"
    code, stdout, stderr = cli_out(
        [
            "render",
            "--policy",
            str(zip_path),
            "--backend",
            "analytic",
            "--goal",
            "2",
            "1",
            "--max-steps",
            "4",
            "--width",
            "96",
            "--height",
            "64",
            "--out",
            str(out),
            "--no-progress",
        ],
        capsys,
    )
    assert code == 0, stderr
    assert json.loads(stdout)["episodes"][0]["steps"] == 4
    assert len(imageio.mimread(out)) >= 5


def _monitor(folder, returns):
    folder.mkdir()
    rows = ['#{"t_start": 0}', "r,l,t"] + [f"{r},{50 + i % 5},{i}" for i, r in enumerate(returns)]
    (folder / "monitor.csv").write_text("\n".join(rows) + "\n")
    return folder


@pytest.mark.parametrize("spread", [1e-5, 2000.0])
def test_learning_curves_label_returns_with_plain_numbers(tmp_path, spread):
    from vine_mujoco.report.figures import learning_curves_figure

    returns = 9.11696 + spread * (np.arange(300) % 7) / 7 - (spread > 1) * 1500
    fig = learning_curves_figure([_monitor(tmp_path / "run", returns)])
    fig.canvas.draw()
    for ax in fig.axes:
        labels = [t.get_text() for t in ax.get_yticklabels() if t.get_text()]
        assert labels and not any("times" in t or "e+" in t for t in labels), labels
        assert ax.yaxis.get_offset_text().get_text() == ""
    if spread > 1:  # returns over decades keep the symmetric log scale
        assert fig.axes[1].get_yscale() == "symlog"


def test_the_fidelity_legend_covers_no_panel():
    from types import SimpleNamespace

    from vine_mujoco.reference.arcs import free_arc_points
    from vine_mujoco.validation.fidelity import contact_cases, fidelity_figure, wall_cases

    pairs = []
    for case in contact_cases() + wall_cases():
        pts = free_arc_points(case.length, case.kappa, 30)
        shape = SimpleNamespace(points=pts, tip=pts[-1])
        pairs.append((case, shape, shape))
    stats = {"cases": 30, "tip_error_m": {"median": 1e-3, "max": 2e-3}}
    conv = [{"segments": n, "tip_error_m": 1.0 / n**2} for n in (10, 20, 40)]
    fig = fidelity_figure({"contact": stats, "walls": stats, "convergence": conv}, pairs)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    (legend,) = fig.legends
    box = legend.get_window_extent(renderer)
    assert [t.get_text() for t in legend.get_texts()] == ["optimiser", "MuJoCo"]
    assert len(fig.axes) == 7 and all(ax.get_legend() is None for ax in fig.axes[:6])
    assert not any(ax.get_tightbbox(renderer).overlaps(box) for ax in fig.axes)


def _summary(rate, ratio):
    return {
        "episodes": 4,
        "success_rate": rate,
        "success_rate_reachable": None if rate is None else min(1.0, rate * 1.25),
        "steps": {"median": 30.0, "p90": 41.0},
        "return": {"median": 612.4},
        "final_distance_m": {"median": 0.0931},
        "step_ratio_to_planner": ratio,
    }


def _evaluation(path, policy_name, rate, ratio):
    doc = {"policy_name": policy_name, "reachable_goals": 3, "policy": _summary(rate, ratio)}
    doc["planner"] = _summary(0.75, 1.0)
    path.write_text(json.dumps(doc))


def test_report_table_prints_and_writes_the_results_table(tmp_path, capsys):
    from vine_mujoco.report.tables import HEADER

    folder = tmp_path / "eval"
    folder.mkdir()
    for sc in ("fixed-goal", "varying-goal", "obstacle"):
        _evaluation(folder / f"{sc}.json", f"vine_mujoco/agents/{sc}.zip", 0.5, 1.04)
    _evaluation(folder / "greedy-obstacle.json", "greedy", 0.25, None)
    _evaluation(folder / "paper-obstacle-lr0.01.json", "runs/paper-lr0.01/best.zip", 0.0, None)
    out = tmp_path / "t.md"
    assert main(["report", "--table", str(folder), "--table-out", str(out)]) == 0
    stdout = capsys.readouterr().out
    assert stdout == out.read_text() and stdout.startswith(HEADER)
    lines = stdout.splitlines()
    assert lines[2] == "| **fixed-goal** (4 goals, 3 reachable) | | | | | | |"
    assert lines[3] == "| ours | 50% | 62% | 30 / 41 | 1.04 | 612 | 0.093 |"
    assert lines[4] == "| planner | 75% | 94% | 30 / 41 | 1.00 | 612 | 0.093 |"
    assert lines[-3:] == [
        "| paper's settings (`paper-lr0.01`) | 0% | 0% | 30 / 41 | - | 612 | 0.093 |",
        "| greedy | 25% | 31% | 30 / 41 | - | 612 | 0.093 |",
        "| planner | 75% | 94% | 30 / 41 | 1.00 | 612 | 0.093 |",
    ]
    (folder / "obstacle.json").unlink()
    code, err = cli(["report", "--table", folder], capsys)
    assert code == 2 and "holds no obstacle.json" in err
