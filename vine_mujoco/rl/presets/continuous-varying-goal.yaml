description: 'Ours, the shipped continuous agent (continuous-varying-goal.zip), stage 2 of
  2: continuous-varying-goal-1 continued (init_model, its shipped best model) at a learning rate of 5e-5
  for 150,000 steps (13 minutes on 2 cores; 44 with the first stage), 30% of episodes replaying missed
  goals besides 15% near the base, evaluated every 10,000 steps on 200 reachable goals and the best kept;
  seed 0, TD3 and the analytic backend as stage 1.'
scenario: varying-goal
seed: 0
timesteps: 150000
n_envs: 1
max_episode_steps: 200
env: {backend: analytic, action_space: continuous, reachable_goals_only: true, goal_weight: 0.01, distance_weight: 0.01}
curriculum: {near_base_goals: 0.15, failed_goal_replay: 0.3}
algorithm:
  name: TD3
  features: arc
  net_arch: [256, 256]
  mirror_transitions: true
  action_noise: 0.1
  init_model: stages/continuous-varying-goal-1
  kwargs:
    learning_rate: 0.00005
    buffer_size: 300000
    batch_size: 256
    gamma: 0.99
    train_freq: 4
    gradient_steps: 1
exploration: {learning_starts_episodes: 20}
eval: {episodes: 200, max_steps: 200, reachable_goals: true, frequency: 10000}
