description: 'Stage 1 of 2 of the shipped continuous varying-goal agent: TD3 on the continuous actions
  (env.action_space: continuous, Box(-1, 1, (2,)): steering and growth rates within the discrete actions''
  limits), varying goal without obstacles; the td3-varying-goal comparison preset as it is (Gaussian action
  noise 0.1, one gradient step every 4 environment steps, 300,000 steps: 31 minutes on 2 cores), seed 0,
  the best of periodic evaluations on 200 reachable goals kept. Trained on the analytic backend. Its best
  model ships as stages/continuous-varying-goal-1.zip (until 0.10 the shipped agent).'
scenario: varying-goal
seed: 0
timesteps: 300000
n_envs: 1
max_episode_steps: 200
env: {backend: analytic, action_space: continuous, reachable_goals_only: true, goal_weight: 0.01, distance_weight: 0.01}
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
