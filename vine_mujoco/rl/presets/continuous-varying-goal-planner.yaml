description: >-
  The shipped continuous-varying-goal agent's actor distilled from the lattice planner: fitted to
  the planner's optimal action sets on 6,000 goals of the paper's varying-goal scene (on and near
  its paths), then two DAgger rounds of 3,000 goals each (the actor drives, as the
  discrete action nearest its own) on the same search (docs/training.md, "The planner
  into a continuous agent"; measured in docs/results.md, not shipped).
kind: clone
scenario: varying-goal
observation: paper
init: continuous-varying-goal
seed: 0
max_steps: 200
epochs: 10
threads: 2
steps:
  - {name: train, seed: 1000, scenes: 1, goals: 6000}
  - {name: r0, train: [train]}
  - {name: d1, seed: 2000, scenes: 1, goals: 3000, model: r0, reuse: train}
  - {name: r1, train: [train, d1], epochs: 6, learning_rate: 0.0001}
  - {name: d2, seed: 3000, scenes: 1, goals: 3000, model: r1, reuse: train}
  - {name: r2, train: [train, d1, d2], epochs: 6, learning_rate: 0.0001}
