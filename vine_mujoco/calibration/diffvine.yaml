description: 'Fitted by vine-mujoco calibrate on trials vid1, vid2, vid3 (study ''diffvine'',
  300 trials, tpe seed 0; fitted clearance, tip_friction, segment_length, gamma_ratio,
  growth_increment): objective 0.01314 on them, base 0.01343'
scale: 0.006666666666666667
wall_half_thickness: 0.01548536460418298
contact: ends
vine:
  segment_length: 0.0462138415758354
  gamma1: 1.0
  gamma2: 0.0005234680521224358
  robot_radius: 0.02580894100697163
  tip_friction: 0.20072897239661808
  growth_increment: 0.017645254559648885
  tension_length: null
  length_scale: 1.0
sim:
  timestep: 0.1
  segment_mass: 1.0e-08
  max_substeps: 400
  tolerance: 3.0e-06
  max_penetration: 0.0003
  pool_stage: 8
