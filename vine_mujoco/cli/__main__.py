"""``python -m vine_mujoco.cli``: the ``vine-mujoco`` command."""

import sys

from vine_mujoco.cli import main

sys.exit(main())
