description: 'Stage 1 of 3 of the shipped clutter agent (then clutter-2, then clutter): varying goal in
  random cluttered scenes (1-4 circles and 0-2 walls, a new scene every episode, passages at least 0.2 m
  wide), fine-tuned from the shipped varying-goal agent (init_model; the inputs of the range readings
  start at zero weight, so it starts acting as that agent): the scene observation (the paper''s 9-D state
  and 16 range readings from the tip, up to 2 m), gamma 0.99, rewards x 0.01, a 256x256 MLP on the scaled
  observation plus arc features (Eq. 1-2), learning rate 3e-4 decaying linearly to 1e-5, epsilon 0.3 ->
  0.05 over the first 10% of steps, 200-step episodes. Trained on reachable goals only, 15% of episodes
  near the base, every transition also stored mirrored in the x axis (the scenes are drawn
  symmetrically), the best of periodic evaluations on 100 episodes of their own scenes kept. Trained on
  the MuJoCo backend. Its best model ships as stages/clutter-1.zip (0.7''s clutter.zip).'
scenario: varying-goal
scene: random
random_scene: {circles: [1, 4], walls: [0, 2], passage: 0.2, every: 1}
seed: 0
timesteps: 600000
n_envs: 1
max_episode_steps: 200
env: {backend: mujoco, observation: scene, goal_change_prob: 0.0, reachable_goals_only: true, goal_weight: 0.01, distance_weight: 0.01}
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
