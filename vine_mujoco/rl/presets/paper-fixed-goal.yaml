description: 'The paper''s fixed-goal experiment (goal (1, 3), Section 4.1) with its DQN settings: replay
  20,000 FIFO, batch 64, learning after 20 episodes, epsilon 1.0 down by 0.05 per episode to 0, gamma
  0.5, Adam, learning rate 0.1. The paper gives no network size or target-network period: SB3''s 64x64
  MLP and a target update every 1,000 steps.'
scenario: fixed-goal
seed: 0
timesteps: 100000
n_envs: 1
max_episode_steps: 100
env: {backend: analytic, goal_change_prob: 0.0}
algorithm:
  name: DQN
  features: raw
  net_arch: [64, 64]
  kwargs: {learning_rate: 0.1, buffer_size: 20000, batch_size: 64, gamma: 0.5, train_freq: 1, target_update_interval: 1000}
exploration: {initial: 1.0, per_episode: 0.05, final: 0.0, learning_starts_episodes: 20}
eval: {episodes: 1, max_steps: 200, frequency: 10000}
