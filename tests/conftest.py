import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
# planner searches are cached inside the clone (git-ignored), not in the user's cache
os.environ.setdefault(
    "VINE_MUJOCO_CACHE", str(Path(__file__).resolve().parents[1] / ".pytest_cache" / "vine_mujoco")
)
