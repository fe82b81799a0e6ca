"""The core: what both models of the vine share, below them both.

* :mod:`~vine_mujoco.core.geometry`: distances between points, segments and the centre
  lines of safe zones (compiled kernels and their array wrappers);
* :mod:`~vine_mujoco.core.geometry3d`: signed distances of points to 3D obstacles, their
  normals, and the Eq. 4 constraints with their gradients;
* :mod:`~vine_mujoco.core.zones`: obstacles as safe zones (paper Eq. 4), the entry of
  paths into them, range readings, the swept check, self-contact, the start check;
* :mod:`~vine_mujoco.core.sliding`: the tip sliding on zones, the stall and the slide path;
* :mod:`~vine_mujoco.core.growth`: the tip-growth rule (:func:`~vine_mujoco.core.growth.grow_step`)
  and what it asks of a model (:class:`~vine_mujoco.core.growth.GrowthModel`);
* :mod:`~vine_mujoco.core.growth3d`: the growth rule's 3D pieces (touches, the slide
  cone, first touches of spheres, cylinders and boxes);
* :mod:`~vine_mujoco.core.contacts`: the contact record, the same keys on both models;
* :mod:`~vine_mujoco.core.scenes`: drawing random scenes;
* :mod:`~vine_mujoco.core.compiled`: calling compiled kernels without their dispatcher;
* :mod:`~vine_mujoco.core.kernel_cache`: numba's caches of the package's kernels, dropped
  when a kernel source changes (checked here, on first import, before any kernel runs).

It imports only :mod:`vine_mujoco.config`. Lengths in metres.
"""

import os as _os
from pathlib import Path as _Path

from vine_mujoco.core.kernel_cache import refresh_stale_caches as _refresh

_refresh(_Path(__file__).resolve().parent.parent, _os.environ.get("NUMBA_CACHE_DIR"))
