description: 'Fitted by vine-mujoco calibrate on trials vid1, vid2, vid3 (study ''diffvine'',
  300 trials, tpe seed 0; fitted clearance, tip_friction, segment_length, gamma_ratio,
  growth_increment): objective 0.01299 on them, base 0.01343'
scale: 0.006666666666666667
wall_half_thickness: 0.015554565533994178
contact: ends
vine:
  segment_length: 0.06044892649116821
  gamma1: 1.0
  gamma2: 8.662556317154024e-05
  robot_radius: 0.025924275889990297
  tip_friction: 0.16409585298128315
  growth_increment: 0.008577533600111074
sim:
  timestep: 0.1
  segment_mass: 1.0e-08
  max_substeps: 400
  tolerance: 3.0e-06
  max_penetration: 0.0003
  pool_stage: 8
