# The obstacle of the paper's third experiment (navigation around an obstacle):
# one circle, centre (1, 2) m, radius 0.5 m (PAPER_OBSTACLE in vine_mujoco.config.physical).
obstacles:
  - circle: [1.0, 2.0, 0.5]   # centre x, y and radius
