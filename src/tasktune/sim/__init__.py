"""The PyBullet world: client, robot, shapes, cell, camera."""

# Set (to anything but 0) to let PyBullet print its own output; `tasktune --verbose` sets it.
VERBOSE_ENV = "TASKTUNE_VERBOSE"
