"""Validation of the MuJoCo model against the analytic reference, and its speed.

:mod:`~vine_mujoco.validation.shape` runs one quasi-static protocol on either model,
:mod:`~vine_mujoco.validation.fidelity` compares them over sweeps (``vine-mujoco
fidelity``), :mod:`~vine_mujoco.validation.fidelity3d` the spatial vine's (``vine-mujoco
fidelity --3d``), :mod:`~vine_mujoco.validation.bench` measures the env's throughput
(``vine-mujoco bench``), :mod:`~vine_mujoco.validation.trials` estimates a recorded
trial's lengths and records synthetic trials from the simulator.
"""
