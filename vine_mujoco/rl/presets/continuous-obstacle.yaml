description: 'Ours, the shipped continuous obstacle agent (continuous-obstacle.zip):
  ddpg-obstacle (DDPG on the continuous actions, varying goal with the obstacle (1, 2, 0.5),
  fine-tuned from stages/ddpg-varying-goal.zip at a learning rate of 1e-4,
  Gaussian action noise 0.1, one gradient step every 4 environment steps, 300,000 steps;
  reachable goals only, 15% near the base, 30% replaying missed goals, mirrored transitions)
  with the best model chosen from evaluations on 300 reachable goals every 10,000 steps, the
  starting model among them (eval.at_start): a run keeps the agent it starts from unless an
  evaluation beats it. Seed 0 (the best validation of seeds 0-2: 97.0%; its test: 69 of
  the 72 reachable goals, as seeds 1 and 2). 36 minutes of CPU time. Trained on the MuJoCo
  backend.'
scenario: obstacle
seed: 0
timesteps: 300000
n_envs: 1
max_episode_steps: 200
env: {backend: mujoco, action_space: continuous, goal_change_prob: 0.0, reachable_goals_only: true, goal_weight: 0.01, distance_weight: 0.01}
curriculum: {near_base_goals: 0.15, failed_goal_replay: 0.3}
algorithm:
  name: DDPG
  features: arc
  net_arch: [256, 256]
  mirror_transitions: true
  action_noise: 0.1
  init_model: stages/ddpg-varying-goal
  kwargs:
    learning_rate: 0.0001
    buffer_size: 300000
    batch_size: 256
    gamma: 0.99
    train_freq: 4
    gradient_steps: 1
exploration: {learning_starts_episodes: 20}
eval: {episodes: 300, max_steps: 200, reachable_goals: true, frequency: 10000, at_start: true}
