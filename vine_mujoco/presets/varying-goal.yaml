description: "Ours, varying goal without obstacles: the fixed-goal settings, goals uniform in x in [0, 4], y in [-4, 4], held for the episode. Trained on the analytic backend."
scenario: varying-goal
env: {backend: analytic, goal_change_prob: 0.0}
timesteps: 400000
max_episode_steps: 100
n_envs: 1
seed: 0
reward_scale: 0.01
features: arc
net_arch: [256, 256]
learning_starts_episodes: 20
demos: 0.25
dqn: {learning_rate: 0.0005, buffer_size: 200000, batch_size: 128, gamma: 0.99, train_freq: 4, target_update_interval: 2000}
exploration: {initial: 1.0, fraction: 0.2, final: 0.05}
eval: {freq: 25000, episodes: 100, max_steps: 200}
