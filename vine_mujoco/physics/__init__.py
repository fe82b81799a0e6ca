"""The MuJoCo model of the growing vine.

:mod:`~vine_mujoco.physics.mjcf` builds the MJCF with ``MjSpec`` on the hand-written base
scene (``assets/base.xml``) and :mod:`~vine_mujoco.physics.stage` compiles it into pool
stages. :mod:`~vine_mujoco.physics.sim` owns the model and grows and settles it
(:class:`~vine_mujoco.physics.sim.VineSim`, made of :mod:`~vine_mujoco.physics.pool`,
:mod:`~vine_mujoco.physics.settling` and :mod:`~vine_mujoco.physics.queries`), with a
growth round in one compiled call each (:mod:`~vine_mujoco.physics.rounds`).
:mod:`~vine_mujoco.physics.settle_loop` is the settle loop, compiled and in Python,
:mod:`~vine_mujoco.physics.substep` the checks between its substeps (on the path depths
of :mod:`~vine_mujoco.physics.depths`), :mod:`~vine_mujoco.physics.contacts` reads the
contacts, and :mod:`~vine_mujoco.physics.libmujoco` finds the direct calls into MuJoCo's
C library that the compiled code makes. The spatial vine:
:class:`~vine_mujoco.physics.sim3d.VineSim3D` (:mod:`~vine_mujoco.physics.mjcf3d` builds
it, :mod:`~vine_mujoco.physics.hinges3d` gives its rest angles and curvature vectors,
:mod:`~vine_mujoco.physics.pool3d` its growth writes and read-outs,
:mod:`~vine_mujoco.physics.settle3d` its settle and :mod:`~vine_mujoco.physics.tip3d` its
answers to the growth rule). Nothing here imports the analytic reference
(:mod:`vine_mujoco.reference`).
"""
