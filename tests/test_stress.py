"""The stress test measures the physics' invariants, and its counters count."""

import json

from helpers import run_cli

from vine_mujoco.config import SimConfig
from vine_mujoco.envs import VineNavEnv
from vine_mujoco.validation.stress import random_obstacles, run_stress

KEYS = {
    "steps",
    "worst_penetration_m",
    "unconverged_settles",
    "nonfinite_steps",
    "mujoco_warnings",
    "jumps",
    "pass_throughs",
    "blocked_steps",
}


def test_a_small_stress_run_writes_the_documented_json(tmp_path):
    out = tmp_path / "stress.json"
    res = run_cli(
        "stress", "--episodes", "2", "--obstacles", "2", "--seed", "0", "--json", out,
        "--no-progress", timeout=300,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    doc = json.loads(out.read_text())
    for backend in ("mujoco", "analytic"):
        assert KEYS <= set(doc[backend]) and doc[backend]["steps"] > 0
    assert set(doc["tip_disagreement_m"]) == {"p50", "p99", "max"}
    assert doc["tip_disagreement_m"]["p50"] < 1e-3  # the same actions, the same vine


def test_the_counters_count_on_a_case_made_to_fail():
    ok = run_stress(episodes=3, obstacles=6, seed=7, backends=("mujoco",), progress=False)
    # one substep per settle, and no cut-back of a substep that tunnels into an obstacle
    bad = run_stress(
        episodes=3,
        obstacles=6,
        seed=7,
        backends=("mujoco",),
        progress=False,
        sim=SimConfig(max_substeps=1, max_penetration=1.0),
    )
    assert bad["mujoco"]["unconverged_settles"] > ok["mujoco"]["unconverged_settles"]
    # growth that does not settle is undone: the tip stalls instead of entering
    assert bad["mujoco"]["blocked_steps"] > ok["mujoco"]["blocked_steps"]
    assert bad["tip_disagreement_m"] is None  # one backend only


def test_random_obstacles_are_clear_of_the_base_and_the_start_vine():
    import numpy as np

    rng = np.random.default_rng(0)
    for _ in range(200):
        for o in random_obstacles(rng, 6, 1.0, 0.05):
            nearest_x = min(max(o.x, 0.0), 1.0)  # the start vine: x in [0, 1], y = 0
            assert np.hypot(o.x - nearest_x, o.y) > o.radius + 0.05
            assert 0.2 <= o.radius <= 0.5 and 0.6 <= o.x <= 4.0 and abs(o.y) <= 3.5
    env = VineNavEnv(backend="mujoco", obstacles=random_obstacles(rng, 6, 1.0, 0.05))
    env.reset(seed=0)  # MuJoCo refuses a start vine through an obstacle


def test_a_range_of_obstacle_counts_is_drawn_per_episode_and_bad_ranges_are_refused(tmp_path):
    doc = run_stress(episodes=2, obstacles=(1, 2), seed=3, backends=("mujoco",), progress=False)
    assert doc["obstacles"] == [1, 2] and doc["mujoco"]["steps"] > 0
    for bad in ("7-3", "1-13", "x", "1-2-3"):
        res = run_cli("stress", "--obstacles", bad, "--json", tmp_path / "s.json")
        assert res.returncode == 2 and len(res.stderr.strip().splitlines()) == 1, bad
        assert "--obstacles" in res.stderr
    assert not (tmp_path / "s.json").exists()
