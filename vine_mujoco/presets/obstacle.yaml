description: "Ours, varying goal with the obstacle (1, 2, 0.5): gamma 0.99, rewards x 0.01, a 256x256 MLP on the scaled observation plus arc features computed from it (Eq. 1-2), learning rate 5e-4 decaying linearly to 1e-5, epsilon 1 -> 0.05 over the first 20% of steps, 200-step episodes (goals near the base need loops of up to ~90 steps). Trained on reachable goals only, every transition also stored mirrored in the x axis (a true transition of the mirrored scene, told apart by the obstacle centre in the observation), the best of periodic evaluations on 200 reachable goals kept. Seed 1 (chosen on validation goals over seed 0). Trained on the MuJoCo backend."
scenario: obstacle
env: {backend: mujoco, goal_change_prob: 0.0, reachable_goals_only: true}
timesteps: 600000
max_episode_steps: 200
n_envs: 1
seed: 1
reward_scale: 0.01
features: arc
net_arch: [256, 256]
learning_starts_episodes: 20
dqn: {learning_rate: [0.0005, 0.00001], buffer_size: 200000, batch_size: 128, gamma: 0.99, train_freq: 4, target_update_interval: 2000}
exploration: {initial: 1.0, fraction: 0.2, final: 0.05}
eval: {freq: 25000, episodes: 200, max_steps: 200, reachable_goals: true}
mirror_transitions: true
