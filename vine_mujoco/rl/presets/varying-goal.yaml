description: "Ours, varying goal without obstacles (goals uniform in x in [0, 4], y in [-4, 4], held for the episode): gamma 0.99, rewards x 0.01, a 256x256 MLP on the scaled observation plus arc features computed from it (Eq. 1-2), learning rate 5e-4 decaying linearly to 1e-5, epsilon 1 -> 0.05 over the first 20% of steps, 200-step episodes (goals near the base need loops of up to ~90 steps). Trained on reachable goals only (15% of episodes near the base, x in [0, 1], |y| <= 1), every transition also stored mirrored in the x axis (the task is symmetric without obstacles), the best of periodic evaluations on 200 reachable goals kept. Trained on the analytic backend."
scenario: varying-goal
env: {backend: analytic, goal_change_prob: 0.0, reachable_goals_only: true}
timesteps: 600000
max_episode_steps: 200
n_envs: 1
seed: 0
reward_scale: 0.01
features: arc
net_arch: [256, 256]
learning_starts_episodes: 20
dqn: {learning_rate: [0.0005, 0.00001], buffer_size: 200000, batch_size: 128, gamma: 0.99, train_freq: 4, target_update_interval: 2000}
exploration: {initial: 1.0, fraction: 0.2, final: 0.05}
eval: {freq: 25000, episodes: 200, max_steps: 200, reachable_goals: true}
near_base_goals: 0.15
mirror_transitions: true
