# Written by `tasktune calibrate`; placeholder until the calibration run replaces it.
constants:
  finger_margin: 0.001
  graze_margin: 0.0015
  hold_fraction: 0.8
  min_overlap: 0.003
  palm_clearance: 0.0
  insert_tolerance: 0.0015
  max_travel: 0.15
