"""A non-editable install works from any folder: a wheel of the package, unpacked alone.

The wheel is built from this checkout (no dependencies, no build isolation) and unpacked
into a folder that comes first on ``PYTHONPATH``; the commands then run in another empty
folder, so nothing can come from the clone: shipped agents, presets and scenes must be
package data. (The analytic backend keeps it short: a fresh install compiles its numba
kernels on first use, the MuJoCo settle's alone in about 25 s.)
"""

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]

SCRIPT = """
import json, sys
import vine_mujoco
from vine_mujoco import *  # noqa: F403
from vine_mujoco.cli import main

assert vine_mujoco.__file__.startswith(sys.argv[1]), vine_mujoco.__file__
assert ENV_ID and VineNavEnv and Obstacle and Wall and Scene and VineConfig  # noqa: F405
codes = [
    main(["evaluate", "--model", "varying-goal", "--goal", "1", "3", "--episodes", "1",
          "--backend", "analytic", "--json", "runs/eval.json", "--no-progress"]),
    main(["train", "--preset", sys.argv[2], "--out", "runs/stage", "--no-progress"]),
    main(["shape", "--length", "2", "--kappa", "0.5", "--scene", "paper", "--backend",
          "analytic", "--json"]),
]
print(json.dumps(codes))
"""


def test_a_wheel_installed_alone_finds_its_agents_presets_and_scenes(tmp_path):
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", str(ROOT), "--no-deps", "--no-build-isolation"]
        + ["-q", "-w", str(tmp_path / "dist")],
        check=True,
        capture_output=True,
    )
    (wheel,) = (tmp_path / "dist").glob("vine_mujoco-*.whl")
    site = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(site)
    assert (site / "vine_mujoco" / "agents" / "stages" / "clutter-1.zip").is_file()
    # a small run of the obstacle recipe: its init_model is a shipped agent's name
    preset = yaml.safe_load((ROOT / "vine_mujoco/rl/presets/obstacle.yaml").read_text())
    assert preset["algorithm"]["init_model"] == "varying-goal"
    preset.update({"timesteps": 60, "eval": {"frequency": 60, "episodes": 1, "max_steps": 5}})
    preset["env"]["backend"] = "analytic"
    preset["algorithm"]["kwargs"]["buffer_size"] = 1000
    work = tmp_path / "elsewhere"
    work.mkdir()
    (work / "stage.yaml").write_text(yaml.safe_dump(preset))
    env = {**os.environ, "PYTHONPATH": str(site)}
    res = subprocess.run(
        [sys.executable, "-c", SCRIPT, str(site), "stage.yaml"],
        cwd=work,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout.strip().splitlines()[-1]) == [0, 0, 0]
    assert json.loads((work / "runs" / "eval.json").read_text())["policy"]["success_rate"] == 1.0
    assert (work / "runs" / "stage" / "final_model.zip").is_file()
