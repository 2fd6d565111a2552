"""Robot cells: the protocol skills talk to (protocol.py), the backends that implement it (PyBullet here;
others register under the `tasktune.cells` entry-point group), and how a backend is chosen by name."""

# Set (to anything but 0) to let PyBullet print its own output; `tasktune --verbose` sets it.
VERBOSE_ENV = "TASKTUNE_VERBOSE"
