description: The paper's obstacle experiment (obstacle (1, 2, 0.5), varying goals relocated with probability
  0.1, Section 4.3) with its DQN settings and its better learning rate, 0.001 (train the other with --learning-rate
  0.01). Trained on the MuJoCo backend.
scenario: obstacle
seed: 0
timesteps: 200000
n_envs: 1
max_episode_steps: 100
env: {backend: mujoco, goal_change_prob: 0.1}
algorithm:
  name: DQN
  features: raw
  net_arch: [64, 64]
  kwargs: {learning_rate: 0.001, buffer_size: 20000, batch_size: 64, gamma: 0.5, train_freq: 1, target_update_interval: 1000}
exploration: {initial: 1.0, per_episode: 0.05, final: 0.0, learning_starts_episodes: 20}
eval: {episodes: 50, max_steps: 200, frequency: 20000}
