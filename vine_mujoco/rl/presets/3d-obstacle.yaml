description: 'The shipped 3D obstacle agent (VineNav3D-v0 with the sphere of radius 0.5 m about (1, 2, 0),
  goals as 3d-varying-goal): behaviour cloning of the 3D planner with DAgger, as 3d-varying-goal. The
  expert (rl.expert3d) follows the planner''s search among the sphere: on the planner''s path to the goal
  while it still passes a contact node, the plan''s action; elsewhere the closed form over the goal''s free
  nodes and the free steps. Labels mirrored in z only (the sphere lies at z = 0); seeds as 3d-varying-goal.'
scenario: 3d-obstacle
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
mirror: [z]
choose_goals: 300
choose_seed: 500
max_steps: 100
