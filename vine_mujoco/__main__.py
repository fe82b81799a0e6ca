"""``python -m vine_mujoco``: the ``vine-mujoco`` command line."""

import sys

from vine_mujoco.cli import main

sys.exit(main())
