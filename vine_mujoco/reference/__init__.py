"""The paper's analytic models, the validation reference.

:mod:`~vine_mujoco.reference.kinematics` is the constant-curvature kinematics (Eq. 1-2)
and :mod:`~vine_mujoco.reference.arcs` that of chains of such arcs (segment ends and
their Jacobian). :mod:`~vine_mujoco.reference.problem` is the strain-energy interaction
problem with obstacles (Eq. 3-4: objective and constraints with analytic gradients),
:mod:`~vine_mujoco.reference.interaction` solves it with SLSQP (and the paper's
quasi-static protocol), and :mod:`~vine_mujoco.reference.vine` grows and steers it step
by step (its settle, :mod:`~vine_mujoco.reference.continuation`, serves both
dimensions). Their spatial counterparts (docs/physics3d.md):
:mod:`~vine_mujoco.reference.kinematics3d` (Eq. 1-2 in full, the curvature vector),
:mod:`~vine_mujoco.reference.chain3d` (spatial chains and their Jacobian),
:mod:`~vine_mujoco.reference.problem3d` and :mod:`~vine_mujoco.reference.interaction3d`
(Eq. 3-4 with spheres, cylinders and boxes, and their solver),
:mod:`~vine_mujoco.reference.flow3d` (the settle flow through folds) and
:mod:`~vine_mujoco.reference.vine3d` (the spatial vine grown and steered). Nothing here
imports
MuJoCo or the MuJoCo model (:mod:`vine_mujoco.physics`): the two meet in the envs, the
validation and the tests.
"""
