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
* :mod:`~vine_mujoco.core.contacts`: the contact record, the same keys on both models;
* :mod:`~vine_mujoco.core.scenes`: drawing random scenes;
* :mod:`~vine_mujoco.core.compiled`: calling compiled kernels without their dispatcher.

It imports only :mod:`vine_mujoco.config`. Lengths in metres.
"""
