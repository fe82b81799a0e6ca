description: 'The shipped 3D varying-goal agent (VineNav3D-v0, no obstacles, goals uniform in x in [0, 4],
  y and z in [-4, 4] m): behaviour cloning of the 3D lattice planner with DAgger, saved as an SB3 DQN zip
  whose Q-network is the classifier. The expert is exact in free space (rl.expert3d: the fewest Chebyshev
  lattice steps to a node within d_max of the goal, from any state). Round 0 labels the expert''s own
  episodes on 2000 goals (seed 1000), rounds 1-6 the clone''s own episodes on 1000 goals each (seeds
  1001-1006); every label mirrored in y and z (4 images); the set-valued likelihood (any optimal action is
  right); a 256x256 MLP on the scaled observation plus 3D arc features (Eq. 1-2, rl.features3d); the best
  round on 300 goals of seed 500 kept. Report on other seeds.'
scenario: 3d-varying-goal
seed: 0
goal_seed: 1000
expert_goals: 2000
rounds: 6
round_goals: 1000
beta: 0.0
epochs: 10
round_epochs: 4
batch_size: 1024
learning_rate: 0.001
net_arch: [256, 256]
mirror: [y, z]
choose_goals: 300
choose_seed: 500
max_steps: 100
