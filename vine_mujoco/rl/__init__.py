"""Learning on the envs: presets, training, evaluation, the optimal planner, policies.

:mod:`~vine_mujoco.rl.train` trains SB3 agents from the YAML presets in ``presets/``,
:mod:`~vine_mujoco.rl.evaluate` runs a policy beside the planner
(:mod:`~vine_mujoco.rl.planning`, breadth-first search over the action lattice), and
:mod:`~vine_mujoco.rl.policies` holds the baselines and the SB3 model wrapper.
"""
