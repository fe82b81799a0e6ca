description: 'Stage 2 of 3 of the shipped clutter agent: clutter-1 continued (init_model, its shipped
  best model) with potential-based shaping of the distance term (distance_reward potential: the step''s
  decrease of the tip-goal distance, discounted by 0.99, weight 1 per metre; the goal reward x 0.01),
  learning rate 1e-4 decaying linearly to 1e-5, epsilon 0.2 -> 0.05 over the first 10% of 400,000 steps,
  seed 2, the best of periodic evaluations on 150 episodes kept; clutter-1 otherwise. Its best model ships
  as stages/clutter-2.zip.'
scenario: varying-goal
scene: random
random_scene: {circles: [1, 4], walls: [0, 2], passage: 0.2, every: 1}
seed: 2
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
    learning_rate: {initial: 0.0001, final: 1.0e-05}
    buffer_size: 200000
    batch_size: 128
    gamma: 0.99
    train_freq: 4
    target_update_interval: 2000
  mirror_transitions: true
  init_model: stages/clutter-1
exploration: {initial: 0.2, fraction: 0.1, final: 0.05, learning_starts_episodes: 20}
eval: {episodes: 150, max_steps: 200, reachable_goals: true, frequency: 25000}
