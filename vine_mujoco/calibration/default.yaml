# vine-mujoco replay --params default: ReplayParams' defaults, written out (not calibrated).
# A first guess for the public DiffVine trials' vine at 1/150 m per pixel: the vine's
# centre line keeps 6 pixels (4 cm) from a wall's centre line, segments of 6 pixels.
# Lengths in m, gamma1 in J m, gamma2 in J m^3; see docs/trials.md. length_scale 1.0:
# the tolerances of the default vine's scene (the trials at 1/150 are 1.5-2.4 m long).
description: the defaults (a first guess, not calibrated)
scale: 1/150
wall_half_thickness: 0.015
contact: ends
vine:
  segment_length: 0.04
  robot_radius: 0.025
  gamma1: 1.0
  gamma2: 0.01
  tip_friction: 0.3
  growth_increment: 0.01
  length_scale: 1.0
sim:
  timestep: 0.1
  segment_mass: 1.0e-08
  max_substeps: 400
  tolerance: 3.0e-06
  max_penetration: 0.0003
  pool_stage: 8
