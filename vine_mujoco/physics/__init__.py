"""The MuJoCo model of the growing vine.

:mod:`~vine_mujoco.physics.mjcf` builds the MJCF with ``MjSpec`` on the hand-written base
scene (``assets/base.xml``), :mod:`~vine_mujoco.physics.sim` owns the model and grows and
settles it (:class:`~vine_mujoco.physics.sim.VineSim`), :mod:`~vine_mujoco.physics.sweep`
is the compiled settle loop and :mod:`~vine_mujoco.physics.libmujoco` the direct calls
into MuJoCo's C library that loop makes. Nothing here imports the analytic reference
(:mod:`vine_mujoco.reference`).
"""
