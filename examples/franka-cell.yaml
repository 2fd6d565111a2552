# A Franka cell for `tasktune run|optimize|evaluate --cell franka --cell-file examples/franka-cell.yaml`.
# Every field is optional except the robot's address (or --robot HOST); values are the defaults.
robot: 172.16.0.2                 # the robot's FCI address
task_frame:                       # the task file's world frame in the robot's base frame
  position: [0.0, 0.0, 0.0]       # metres
  yaw: 0.0                        # radians about the base's z
workspace:                        # every commanded TCP target must lie in this box (task frame)
  low: [0.2, -0.45, 0.0]
  high: [0.8, 0.45, 0.6]
dynamics: 0.2                     # franky's relative_dynamics_factor (velocity, acceleration, jerk)
force_limit: 60.0                 # N: beyond it the robot stops and the execution fails
control_period: 0.01              # s between two polls of a running motion
sources:
  wrench: franka                  # O_F_ext_hat_K; an external F/T sensor: 'my_package.sensor:make'
  poses: file                     # the vision system's detections, re-read before each execution
  poses_file: detections.json     # {"objects": {"peg": {"position": [x, y, z], "yaw": 0.0}, ...}}
  reset: prompt                   # the operator puts the parts back and presses Enter
