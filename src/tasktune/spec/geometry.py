"""Geometry every layer shares: the Panda hand's measured sizes, object frames turned by their yaw, and
the square and hexagonal profiles parts and cavities are made of.

The hand is pybullet_data's Panda, measured once: the simulated robot commands it and the fictitious
cell reasons with the same numbers. Lengths in metres, relative to the TCP (panda_grasptarget,
between the finger pads).
"""

from __future__ import annotations

import numpy as np

OPENING = 0.08  # fully open finger gap
PAD_HALF_WIDTH = 0.0105  # half a finger's width, along the pads (world x with the tool down)
FINGER_THICKNESS = 0.026  # a finger's depth outward from its inner face
TIP_BELOW_TCP = 0.0072  # fingertips below the TCP
PALM_ABOVE_TCP = 0.047  # the hand's lowest point between the fingers, above the TCP
MIN_OBJECT_WIDTH = 0.004  # fingers closer than this have closed on nothing

SIDES = {"square": 4, "hexagon": 6}
ROUND_HOLE_WALLS = 16  # a round hole is built as a polygon of this many walls (PyBullet: 16 pieces at most)


def in_frame(frame: np.ndarray, yaw: float, offset) -> np.ndarray:
    """The point `offset` (x, y, z) of a frame turned by `yaw` about the vertical, in world coordinates:
    where a skill's offset from an object's frame puts the TCP."""
    c, s = np.cos(yaw), np.sin(yaw)
    return frame + np.array([c * offset[0] - s * offset[1], s * offset[0] + c * offset[1], offset[2]])


def axis_of(yaw: float, direction: str) -> np.ndarray:
    """The world direction of a frame's x or y axis when the frame is turned by `yaw`."""
    return np.array([np.cos(yaw), np.sin(yaw)]) if direction == "x" else np.array([-np.sin(yaw), np.cos(yaw)])


def polygon_corners(profile: str, inscribed: float) -> np.ndarray:
    """Corners of a square or hexagon `inscribed` from its centre to its flats. A hexagon has a corner
    on +x (flats facing +-y), a square its flats on the axes."""
    sides = SIDES[profile]
    start = 0.0 if profile == "hexagon" else np.pi / 4
    angles = start + 2 * np.pi * np.arange(sides) / sides
    circum = inscribed / np.cos(np.pi / sides)
    return np.stack([circum * np.cos(angles), circum * np.sin(angles)], axis=1)


def flat_normals(profile: str) -> np.ndarray:
    """Directions of a square's or hexagon's flats (its walls' normals), laid out as polygon_corners."""
    sides = SIDES[profile]
    start = np.pi / sides if profile == "hexagon" else 0.0
    return start + 2 * np.pi * np.arange(sides) / sides


def cavity_reach_of(profile: str, inscribed: float) -> float:
    """From the axis to a corner of a cavity whose walls are `inscribed` from the axis."""
    sides = ROUND_HOLE_WALLS if profile == "round" else SIDES[profile]
    return inscribed / np.cos(np.pi / sides)
