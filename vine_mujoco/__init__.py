"""vine_mujoco."""
