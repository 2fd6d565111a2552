"""The Panda hand of pybullet_data, measured once: the simulated robot commands it and the
fictitious cell reasons with the same numbers. Lengths in metres, relative to the TCP
(panda_grasptarget, between the finger pads)."""

OPENING = 0.08  # fully open finger gap
PAD_HALF_WIDTH = 0.0105  # half a finger's width, along the pads (world x with the tool down)
FINGER_THICKNESS = 0.026  # a finger's depth outward from its inner face
TIP_BELOW_TCP = 0.0072  # fingertips below the TCP
PALM_ABOVE_TCP = 0.047  # the hand's lowest point between the fingers, above the TCP
MIN_OBJECT_WIDTH = 0.004  # fingers closer than this have closed on nothing
