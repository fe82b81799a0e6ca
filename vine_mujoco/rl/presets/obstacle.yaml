description: 'Ours, varying goal with the obstacle (1, 2, 0.5), fine-tuned from the shipped varying-goal
  agent (init_model: varying-goal, whose loops near the base it keeps): gamma 0.99,
  rewards x 0.01, a 256x256 MLP on the scaled observation plus arc features computed from it (Eq. 1-2),
  learning rate 3e-4 decaying linearly to 1e-5, epsilon 0.3 -> 0.05 over the first 10% of steps, 200-step
  episodes. Trained on reachable goals only, 15% of episodes near the base, 30% replaying goals it missed
  until it reaches them, every transition also stored mirrored in the x axis (a true transition of the
  mirrored scene, told apart by the obstacle centre in the observation), the best of periodic evaluations
  on 200 reachable goals kept. Seed 0 (chosen on validation goals, seeds 1 and 2 of vine-mujoco evaluate,
  among four seeds). Trained on the MuJoCo backend.'
scenario: obstacle
seed: 0
timesteps: 600000
n_envs: 1
max_episode_steps: 200
env: {backend: mujoco, goal_change_prob: 0.0, reachable_goals_only: true, goal_weight: 0.01, distance_weight: 0.01}
curriculum: {near_base_goals: 0.15, failed_goal_replay: 0.3}
algorithm:
  name: DQN
  features: arc
  net_arch: [256, 256]
  kwargs:
    batch_size: 128
    buffer_size: 200000
    gamma: 0.99
    learning_rate: {initial: 0.0003, final: 1.0e-05}
    target_update_interval: 2000
    train_freq: 4
  mirror_transitions: true
  init_model: varying-goal
exploration: {final: 0.05, fraction: 0.1, initial: 0.3, learning_starts_episodes: 20}
eval: {episodes: 200, max_steps: 200, reachable_goals: true, frequency: 25000}
