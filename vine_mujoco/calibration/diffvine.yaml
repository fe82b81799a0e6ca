description: 'Fitted by vine-mujoco calibrate on trials vid1, vid2, vid3 (study ''diffvine'',
  300 trials, tpe seed 0; fitted clearance, tip_friction, segment_length, gamma_ratio,
  growth_increment, kink_curvature, inverse_tension_length): objective 0.01144 on
  them, base 0.01343'
scale: 0.006666666666666667
wall_half_thickness: 0.013422698346095129
contact: ends
vine:
  segment_length: 0.06179898174116871
  gamma1: 1.0
  gamma2: 0.0012303060647636966
  robot_radius: 0.022371163910158545
  tip_friction: 0.26606741962060293
  growth_increment: 0.005886595718067209
  tension_length: 0.2177489156398897
  kink_radius: 2.253054192291488
  length_scale: 1.0
sim:
  timestep: 0.1
  segment_mass: 1.0e-08
  max_substeps: 400
  tolerance: 3.0e-06
  max_penetration: 0.0003
  pool_stage: 8
