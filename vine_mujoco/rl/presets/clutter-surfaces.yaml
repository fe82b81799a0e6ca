description: 'The clutter-1 preset with the other scene observation, for the measured choice between
  them: the paper''s 9-D state and the 4 obstacle surfaces nearest the tip (gap and bearing each, up to 2
  m) instead of 16 range readings; everything else as in clutter-1.'
scenario: varying-goal
scene: random
random_scene: {circles: [1, 4], walls: [0, 2], passage: 0.2, every: 1}
seed: 0
timesteps: 600000
n_envs: 1
max_episode_steps: 200
env: {backend: mujoco, observation: surfaces, goal_change_prob: 0.0, reachable_goals_only: true, goal_weight: 0.01, distance_weight: 0.01}
curriculum: {near_base_goals: 0.15}
algorithm:
  name: DQN
  features: arc
  net_arch: [256, 256]
  kwargs:
    learning_rate: {initial: 0.0003, final: 1.0e-05}
    buffer_size: 200000
    batch_size: 128
    gamma: 0.99
    train_freq: 4
    target_update_interval: 2000
  mirror_transitions: true
  init_model: varying-goal
exploration: {initial: 0.3, fraction: 0.1, final: 0.05, learning_starts_episodes: 20}
eval: {episodes: 100, max_steps: 200, reachable_goals: true, frequency: 25000}
