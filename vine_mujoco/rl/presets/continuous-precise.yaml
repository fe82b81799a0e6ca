description: 'Ours, the shipped precise continuous agent (continuous-precise.zip): the
  continuous-varying-goal preset trained for precision, its success radius d_max 0.02 m in training (the
  success reward only within 2 cm of the goal): TD3, Gaussian action noise 0.1, one gradient step every 4
  environment steps, 300,000 steps (22 minutes on 2 cores), seed 0, the best of periodic evaluations on 200
  reachable goals at 2 cm kept. Trained on the analytic backend.'
scenario: varying-goal
seed: 0
timesteps: 300000
n_envs: 1
max_episode_steps: 200
env: {backend: analytic, action_space: continuous, d_max: 0.02, reachable_goals_only: true, goal_weight: 0.01, distance_weight: 0.01}
curriculum: {near_base_goals: 0.15}
algorithm:
  name: TD3
  features: arc
  net_arch: [256, 256]
  mirror_transitions: true
  action_noise: 0.1
  kwargs:
    learning_rate: 0.0003
    buffer_size: 300000
    batch_size: 256
    gamma: 0.99
    train_freq: 4
    gradient_steps: 1
exploration: {learning_starts_episodes: 20}
eval: {episodes: 200, max_steps: 200, reachable_goals: true, frequency: 25000}
