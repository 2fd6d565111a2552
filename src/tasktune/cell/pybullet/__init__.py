"""The PyBullet cell: a Franka Panda from pybullet_data with a wrist force/torque sensor, and the task's
objects built in code."""
