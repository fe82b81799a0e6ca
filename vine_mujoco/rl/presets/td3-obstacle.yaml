description: 'Ours, the continuous obstacle agent shipped in 0.10-0.12 (as continuous-obstacle): TD3 on
  the continuous actions, varying goal with the obstacle (1, 2, 0.5), fine-tuned from the shipped continuous
  varying-goal agent''s first stage (init_model: stages/continuous-varying-goal-1)
  at a learning rate of 1e-4,
  Gaussian action noise 0.1, one gradient step every 4 environment steps, 300,000 steps (22 minutes on 2
  cores; 53 with the agent it starts from), seed 0; as the obstacle DQN preset otherwise: reachable goals
  only, 15% near the base, 30% replaying missed goals, mirrored transitions, the best of periodic
  evaluations on 200 reachable goals kept. Trained on the MuJoCo backend.'
scenario: obstacle
seed: 0
timesteps: 300000
n_envs: 1
max_episode_steps: 200
env: {backend: mujoco, action_space: continuous, goal_change_prob: 0.0, reachable_goals_only: true, goal_weight: 0.01, distance_weight: 0.01}
curriculum: {near_base_goals: 0.15, failed_goal_replay: 0.3}
algorithm:
  name: TD3
  features: arc
  net_arch: [256, 256]
  mirror_transitions: true
  action_noise: 0.1
  init_model: stages/continuous-varying-goal-1
  kwargs:
    learning_rate: 0.0001
    buffer_size: 300000
    batch_size: 256
    gamma: 0.99
    train_freq: 4
    gradient_steps: 1
exploration: {learning_starts_episodes: 20}
eval: {episodes: 200, max_steps: 200, reachable_goals: true, frequency: 25000}
