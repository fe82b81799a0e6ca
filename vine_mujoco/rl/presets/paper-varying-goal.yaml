description: The paper's varying-goal experiment (goals uniform in x in [0, 4], y in [-4, 4], relocated
  with probability 0.1 per step, Section 4.2) with its DQN settings (see paper-fixed-goal).
scenario: varying-goal
seed: 0
timesteps: 200000
n_envs: 1
max_episode_steps: 100
env: {backend: analytic, goal_change_prob: 0.1}
algorithm:
  name: DQN
  features: raw
  net_arch: [64, 64]
  kwargs: {learning_rate: 0.1, buffer_size: 20000, batch_size: 64, gamma: 0.5, train_freq: 1, target_update_interval: 1000}
exploration: {initial: 1.0, per_episode: 0.05, final: 0.0, learning_starts_episodes: 20}
eval: {episodes: 50, max_steps: 200, frequency: 20000}
