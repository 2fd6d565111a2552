"""The fictitious cell: eq. (6) outcomes of a pick-and-insert as a function of the parameters.

No physics: the geometry of the Panda's parallel fingers and of the object decides whether the
fingers land on the object (collision), close on it (grasped) or on nothing, and where the
object ends relative to the hole. A handful of constants (margins, tolerances) are calibrated
against the PyBullet cell (`tasktune calibrate`), so that training in minutes here transfers to
the simulator. Shapes: cylinder, box, cone (frustum standing on its base), sphere.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from importlib import resources
from pathlib import Path
from typing import Literal

import numpy as np
import yaml

from ..judge.criteria import ActionOutcome, Criteria, judge
from ..judge.state import EndState
from ..spec.geometry import FINGER_THICKNESS, OPENING, PAD_HALF_WIDTH, PALM_ABOVE_TCP, TIP_BELOW_TCP

Shape = Literal["cylinder", "box", "cone", "sphere"]
SHAPES: tuple[Shape, ...] = ("box", "cylinder", "cone", "sphere")



@dataclass(frozen=True)
class ObjectGeometry:
    shape: Shape
    radius: float  # cylinder/cone base/sphere radius, or half the box's width along y
    height: float  # sphere: 2 * radius
    half_x: float | None = None  # box: half its size along x (default: radius)
    top_radius: float | None = None  # cone: default radius / 2

    def radius_at(self, z: float) -> float:
        """Half-width of the horizontal section at height z above the base (0 outside)."""
        if z < 0 or z > self.height:
            return 0.0
        if self.shape == "cone":
            top = self.top_radius if self.top_radius is not None else self.radius / 2
            return self.radius + (top - self.radius) * z / self.height
        if self.shape == "sphere":
            return float(np.sqrt(max(self.radius**2 - (z - self.radius) ** 2, 0.0)))
        return self.radius

    def widest_between(self, z0: float, z1: float) -> float:
        """Largest half-width over heights [z0, z1] (what the closing fingers meet)."""
        z0, z1 = max(z0, 0.0), min(z1, self.height)
        if z1 < z0:
            return 0.0
        candidates = [z0, z1]
        if self.shape == "sphere" and z0 <= self.radius <= z1:
            candidates.append(self.radius)
        return max(self.radius_at(z) for z in candidates)

    @property
    def centre_height(self) -> float:
        return self.height / 2


@dataclass(frozen=True)
class CellConstants:
    """Calibrated against PyBullet; defaults are the Panda's nominal geometry."""

    finger_margin: float = 0.0  # a finger lands on the object when its inner face is within this
    graze_margin: float = 0.002  # ... it brushes the object (a recorded collision) within this
    hold_fraction: float = 0.7  # the fingers hold an object offset along the pads by < this * radius
    min_overlap: float = 0.003  # fingertips at least this far below the object's top
    palm_clearance: float = 0.0  # the palm must stay this far above the object's top
    insert_tolerance: float = 0.002  # radial offset of the object over the hole that still goes in
    secure_depth: float = 0.006  # TCP this far below the top, or the object tilts in the hand and jams
    max_travel: float = 0.15  # the tactile insertion's max distance

    @classmethod
    def load(cls) -> "CellConstants":
        text = default_calibration_path().read_text()
        data = yaml.safe_load(text) or {}
        return cls(**{f.name: data["constants"][f.name] for f in fields(cls) if f.name in data.get("constants", {})})

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class Layout:
    """Where the object and the hole stand (frames in the robot's frame), and the hole as built."""

    object_frame: np.ndarray  # the true object's base centre on the table
    hole_frame: np.ndarray  # centre of the hole's opening
    hole_depth: float
    clearance: float  # how far the object's axis may be off the hole's axis inside it
    profile: str = "round"  # the hole's (a polygon's clearance is per flat)

    @property
    def seat(self) -> np.ndarray:
        """The hole's floor centre relative to the true object's base at the start."""
        return np.array([*(self.hole_frame[:2] - self.object_frame[:2]), 0.0])


def chord_half(radius: float, offset: float, pad: float = PAD_HALF_WIDTH) -> float:
    """Largest |y| of a circle of `radius` over the finger pad's x-range [offset - pad, offset + pad]."""
    gap = abs(offset) - pad
    if gap <= 0:
        return radius
    return float(np.sqrt(radius**2 - gap**2)) if gap < radius else 0.0


def predict(grasp: np.ndarray, insert: np.ndarray, vision: np.ndarray, obj: ObjectGeometry,
            layout: Layout, c: CellConstants, name: str = "object_peg_in_hole") -> ActionOutcome:
    """grasp: TCP offset from the detected object frame (x, y, z); insert: TCP offset from the hole
    frame; vision: detected minus true object position (x, y). The predicted end state is judged
    by the same function as a PyBullet execution (success.judge), in the true object's frame."""
    e = grasp[:2] + vision  # TCP relative to the true object axis
    tip, palm = grasp[2] - TIP_BELOW_TCP, grasp[2] + PALM_ABOVE_TCP
    if obj.shape == "box":
        half_x = obj.half_x if obj.half_x is not None else obj.radius
        y_extent = obj.radius if abs(e[0]) < half_x + PAD_HALF_WIDTH else 0.0
        width = obj.radius
        hold_limit = c.hold_fraction * half_x
    else:
        width = obj.widest_between(tip, palm)
        y_extent = chord_half(width, e[0])
        hold_limit = c.hold_fraction * width
    inner_face = OPENING / 2 - abs(e[1])  # from the object's axis to the nearer finger's inner face
    over_object = tip < obj.height and y_extent > 0
    finger_lands = over_object and y_extent > inner_face - c.finger_margin and \
        abs(e[1]) - y_extent < OPENING / 2 + FINGER_THICKNESS
    palm_hits = palm < obj.height + c.palm_clearance and np.linalg.norm(e) < width
    grazes = over_object and y_extent > inner_face - c.finger_margin - c.graze_margin
    collided = bool(finger_lands or palm_hits)
    grasped = bool(not collided and tip < obj.height - c.min_overlap and abs(e[0]) < hold_limit)
    seat = layout.seat
    base = np.zeros(3)  # not picked: it stays where it stood
    if grasped:
        offset = insert[:2] - np.array([e[0], 0.0])  # the fingers centre the object along y
        lift = insert[2] - grasp[2]  # object base above the hole opening at the insertion pose
        aligned = float(np.linalg.norm(offset)) <= c.insert_tolerance
        reaches = lift + layout.hole_depth <= c.max_travel
        secure = grasp[2] <= obj.height - c.secure_depth
        goes_in = aligned and reaches and secure
        if lift < 0 and not aligned:
            collided = True  # lowered onto the block's top
        collided = collided or grazes
        # seated on the floor, or held (jammed) on the rim with the axis offset that remains
        base = seat + np.array([offset[0], offset[1], 0.0 if goes_in else layout.hole_depth])
    state = EndState(grasped=grasped, collided=bool(collided), grasp_target=np.array([e[0], e[1], grasp[2]]),
                     object_centre=np.array([0.0, 0.0, obj.centre_height]), object_base=base, seat=seat)
    return outcome_of(state, layout, name)


def outcome_of(state: EndState, layout: Layout, name: str = "object_peg_in_hole") -> ActionOutcome:
    """Judge an end state given in the true object's frame, with this layout's hole."""
    return judge(name, state, Criteria(layout.clearance, profile=layout.profile))


def default_calibration_path() -> Path:
    """The calibration the fictitious cell loads (`tasktune calibrate --write` fits it)."""
    return Path(str(resources.files("tasktune.rl").joinpath("calibration.yaml")))


def saved_simulation_time() -> float | None:
    """The PyBullet time the shipped calibration was fitted on (Table 2's simulation time of its models)."""
    data = yaml.safe_load(default_calibration_path().read_text()) or {}
    return data.get("simulation_time_s")
