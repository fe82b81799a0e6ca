description: 'Ours, the shipped generalist of random cluttered scenes (clutter.zip), stage
  3 of 3: clutter-2 continued (init_model, its shipped best model) at a learning rate of 5e-5 decaying
  linearly to 1e-5 with epsilon 0.05, seed 3, 400,000 steps; clutter-2 otherwise (potential-based shaping,
  the scene observation: the paper''s 9-D state and 16 range readings from the tip, a new random scene of
  1-4 circles and 0-2 walls every episode, reachable goals only, mirrored transitions, the MuJoCo backend).
  The stages: clutter-1 (from varying-goal.zip), clutter-2, clutter.'
scenario: varying-goal
scene: random
random_scene: {circles: [1, 4], walls: [0, 2], passage: 0.2, every: 1}
seed: 3
timesteps: 400000
n_envs: 1
max_episode_steps: 200
env: {backend: mujoco, observation: scene, goal_change_prob: 0.0, reachable_goals_only: true, goal_weight: 0.01, distance_weight: 1.0, distance_reward: potential, potential_discount: 0.99}
curriculum: {near_base_goals: 0.15}
algorithm:
  name: DQN
  features: arc
  net_arch: [256, 256]
  kwargs:
    learning_rate: {initial: 5.0e-05, final: 1.0e-05}
    buffer_size: 200000
    batch_size: 128
    gamma: 0.99
    train_freq: 4
    target_update_interval: 2000
  mirror_transitions: true
  init_model: stages/clutter-2
exploration: {initial: 0.05, fraction: 0.1, final: 0.05, learning_starts_episodes: 20}
eval: {episodes: 150, max_steps: 200, reachable_goals: true, frequency: 25000}
