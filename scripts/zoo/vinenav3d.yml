# rl-zoo3 hyperparameters for vine_mujoco/VineNav3D-v0 (docs/env3d.md, "rl-zoo3"):
#   python -m rl_zoo3.train --algo dqn --env vine_mujoco/VineNav3D-v0 \
#       --gym-packages vine_mujoco --conf-file scripts/zoo/vinenav3d.yml -f runs/zoo \
#       --env-kwargs goal_weight:0.01 distance_weight:0.01
# The reward scaling goes on the command line: rl-zoo3 2.9.2 gives a config file's
# env_kwargs to the training env only, --env-kwargs to the evaluation env too. The
# settings follow the planar DQN presets (gamma 0.99, rewards x 0.01, a 256x256 MLP,
# lr 3e-4): a starting point, not a tuned agent (nothing here was trained to convergence).
vine_mujoco/VineNav3D-v0:
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  learning_rate: !!float 3e-4
  batch_size: 128
  buffer_size: 200000
  learning_starts: 2000
  gamma: 0.99
  target_update_interval: 2000
  train_freq: 4
  exploration_fraction: 0.1
  exploration_initial_eps: 0.3
  exploration_final_eps: 0.05
  policy_kwargs: "dict(net_arch=[256, 256])"
