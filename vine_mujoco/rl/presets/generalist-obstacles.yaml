description: >-
  The generalist's chain on the obstacle list: the clone sees the paper's state, its pose
  and the 8 nearest safe zones through a permutation-invariant encoder
  (rl.set_features.ObstacleSetFeatures) instead of range readings; the same stages and
  rounds as the generalist preset (docs/results.md, "What the clone sees").
kind: clone
observation: obstacles
seed: 0
max_steps: 200
epochs: 10
threads: 2
steps:
  - {name: train, seed: 100000, scenes: 49}
  - {name: held, seed: 100049, scenes: 5}
  - {name: r0, threads: 1, train: [train], features: arc}
  - {name: d1, seed: 100054, scenes: 24, model: r0}
  - {name: r1, threads: 1, train: [train, d1], features: arc}
  - {name: d2, seed: 100054, scenes: 24, model: r1, reuse: d1}
  - {name: r2, threads: 1, train: [train, d1, d2], features: arc}
  - {name: d3, seed: 100054, scenes: 24, model: r2, reuse: d1}
  - {name: r3, threads: 1, train: [train, d1, d2, d3]}
  - {name: d4a, seed: 100054, scenes: 24, model: r3, reuse: d1}
  - {name: d4b, seed: 100078, scenes: 16, model: r3}
  - {name: r4, threads: 1, train: [train, d1, d2, d3, d4a, d4b]}
  - {name: d5a, seed: 100054, scenes: 24, model: r4, reuse: d1}
  - {name: d5b, seed: 100078, scenes: 16, model: r4, reuse: d4b}
  - {name: d5c, seed: 100094, scenes: 16, model: r4}
  - {name: r5, threads: 1, train: [train, d1, d2, d3, d4a, d4b, d5a, d5b, d5c]}
  - {name: d6, seed: 100110, scenes: 200, model: r5}
  - {name: r6, train: [train, held, d1, d2, d3, d4a, d4b, d5a, d5b, d5c, d6]}
  - {name: d7a, seed: 100310, scenes: 240, model: r6}
  - {name: d7b, seed: 100110, scenes: 200, model: r6, reuse: d6}
  - {name: r7, train: [train, held, d1, d2, d3, d4a, d4b, d5a, d5b, d5c, d6, d7a, d7b]}
