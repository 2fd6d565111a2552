# Written by `tasktune calibrate --write`: constants fitted on PyBullet executions.
constants:
  finger_margin: 0.0005
  graze_margin: 0.002
  hold_fraction: 0.85
  min_overlap: 0.0
  palm_clearance: 0.0
  insert_tolerance: 0.00175
  secure_depth: 0.006
  max_travel: 0.15
fit:
  cases: 600
  grasped: 0.965
  collided: 0.9516666666666667
  inserted: 0.9633333333333334
  all_three: 0.8883333333333333
  inserted_in_pybullet: 43
check:
  cases: 600
  grasped: 0.955
  collided: 0.96
  inserted: 0.9566666666666667
  all_three: 0.8816666666666667
  inserted_in_pybullet: 42
defaults_on_check:
  cases: 600
  grasped: 0.9266666666666666
  collided: 0.9516666666666667
  inserted: 0.955
  all_three: 0.8483333333333334
  inserted_in_pybullet: 42
seed: 0
simulation_time_s: 102.6
