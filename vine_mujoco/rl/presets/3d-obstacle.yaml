description: 'The shipped 3D obstacle agent (VineNav3D-v0 with the sphere of radius 0.5 m about (1, 2, 0),
  goals as 3d-varying-goal): the shipped 3d-varying-goal clone (init) fine-tuned by DAgger in the
  sphere''s env. The clone drives from round 0; the states it visits, the sphere pressing on the vine
  among them, are labelled by the free-space planner''s expert (labels: free; the sphere deflects the
  vine, which slides round it), on the rounds'' uniform goals and 400 more within 0.4 m of the sphere.
  The rounds are chosen on the sphere''s own planner. Labels mirrored in z only (the sphere lies at
  z = 0); seeds as 3d-varying-goal.'
scenario: 3d-obstacle
seed: 0
goal_seed: 1000
expert_goals: 2000
rounds: 6
round_goals: 1000
near_goals: 400
near_distance: 0.4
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
labels: free
init: 3d-varying-goal
