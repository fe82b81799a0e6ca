"""The paper's analytic models, the validation reference.

:mod:`~vine_mujoco.reference.kinematics` is the constant-curvature kinematics (Eq. 1-2),
:mod:`~vine_mujoco.reference.interaction` the strain-energy interaction model with
circular obstacles (Eq. 3-4) solved with SLSQP. Nothing here imports MuJoCo or the
MuJoCo model (:mod:`vine_mujoco.physics`): the two meet in the envs, the validation
and the tests.
"""
