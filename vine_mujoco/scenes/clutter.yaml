# A cluttered scene: six circles and two walls (SI units, metres), every passage wider
# than the vine; vine-mujoco bench --scene clutter times the env in it.
obstacles:
  - circle: [2.0, 1.2, 0.35]
  - circle: [1.5, -1.3, 0.3]
  - circle: [3.2, 0.2, 0.3]
  - circle: [3.0, -2.2, 0.4]
  - circle: [3.8, 1.9, 0.35]
  - circle: [1.0, 2.6, 0.3]
  - wall: [2.2, -0.4, 2.8, -1.2, 0.05]
  - wall: [0.9, 1.4, 1.6, 2.0, 0.05]
