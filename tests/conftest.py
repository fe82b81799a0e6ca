import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
# one torch (OpenMP) thread per test process and per CLI subprocess: the suite runs two
# workers on two cores, and small nets oversubscribed across them train several times slower
os.environ.setdefault("OMP_NUM_THREADS", "1")
# planner searches are cached inside the clone (git-ignored), not in the user's cache
os.environ.setdefault(
    "VINE_MUJOCO_CACHE", str(Path(__file__).resolve().parents[1] / ".pytest_cache" / "vine_mujoco")
)
