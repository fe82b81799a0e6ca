"""Learning on the envs: presets, training, sweeps, evaluation, the optimal planner, policies.

:mod:`~vine_mujoco.rl.train` trains SB3 agents from the YAML presets in ``presets/``
(the preset resolved by :mod:`~vine_mujoco.rl.resolve`, the run folder in
:mod:`~vine_mujoco.rl.rundir`, envs and model by :mod:`~vine_mujoco.rl.build`, the
callbacks in :mod:`~vine_mujoco.rl.callbacks`, :mod:`~vine_mujoco.rl.schedules` and
:mod:`~vine_mujoco.rl.checkpoints`); :mod:`~vine_mujoco.rl.tuning` runs Optuna studies
over a preset (search spaces in :mod:`~vine_mujoco.rl.spaces`, storages in
:mod:`~vine_mujoco.rl.storage`); :mod:`~vine_mujoco.rl.agents` loads saved agents;
:mod:`~vine_mujoco.rl.evaluate` runs a policy beside the planner
(:mod:`~vine_mujoco.rl.planning`, breadth-first search over the action lattice), and
:mod:`~vine_mujoco.rl.policies` holds the baselines and the SB3 model wrapper. In 3D:
:mod:`~vine_mujoco.rl.planning3d` (the lattice search, free nodes in closed form by
:mod:`~vine_mujoco.rl.lattice3d`), :mod:`~vine_mujoco.rl.evaluate3d` (the 3D scenarios
beside it) and :mod:`~vine_mujoco.rl.policies3d`.
"""
