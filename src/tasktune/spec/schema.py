"""The task-file schema: everything a user writes to describe a task, validated with pydantic.

A task file holds the scene objects and their geometry, the tunable parameters, the actions
and their skills, the reward, the error model of a scenario and the physics settings. A new
variant of a task (other sizes, clearances or parameter ranges) is a new file, no Python.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, PositiveFloat, PositiveInt, model_validator

from .geometry import SIDES, cavity_reach_of, polygon_corners
from .params import definition_problem

Vec3 = tuple[float, float, float]
# A skill argument is a number or the name of a task parameter that supplies it.
Value = Union[float, str]


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


# ----------------------------------------------------------------------------- physics


class Physics(Strict):
    """Simulation settings; the defaults are the fast settings checked by `tasktune bench sim`."""

    time_step: PositiveFloat = Field(1 / 240, le=0.05)
    solver_iterations: PositiveInt = 30
    tick_rate: PositiveFloat = 60.0  # Hz of the tree's ticks and of IK; joint targets are interpolated every step
    arm_position_gain: PositiveFloat = Field(0.3, le=1.0)
    force_sample_rate: PositiveFloat = 60.0  # Hz of the recorded wrist force/torque histories
    table_friction: PositiveFloat = 0.15
    # Settle times (s simulated): after a reset, so the arm rests and the sensor reads; after the
    # last skill, so released objects come to rest; and how long a move may take beyond its
    # trajectory for the arm to arrive.
    reset_settle_time: float = Field(0.1, ge=0.0)
    settle_time: float = Field(0.25, ge=0.0)
    arrival_timeout: float = Field(0.4, ge=0.0)
    max_sim_time: PositiveFloat = 20.0  # seconds of simulated time before an execution is aborted

    @property
    def steps_per_tick(self) -> int:
        return max(1, round(1.0 / (self.tick_rate * self.time_step)))


# ----------------------------------------------------------------------------- objects


class _Object(Strict):
    position: tuple[float, float]  # x, y of the object frame on the table (metres)
    yaw: float = 0.0  # rotation about the vertical axis (radians)
    mass: PositiveFloat = 0.2
    friction: PositiveFloat = 1.0
    color: tuple[float, float, float, float] = (0.8, 0.35, 0.2, 1.0)


class Cylinder(_Object):
    shape: Literal["cylinder"]
    radius: PositiveFloat
    height: PositiveFloat


class Box(_Object):
    shape: Literal["box"]
    size: tuple[PositiveFloat, PositiveFloat, PositiveFloat]


class Cone(_Object):
    """A truncated cone standing on its base (a sharp apex cannot be grasped)."""

    shape: Literal["cone"]
    radius: PositiveFloat
    height: PositiveFloat
    top_radius: PositiveFloat | None = None  # default: half the base radius


class Sphere(_Object):
    shape: Literal["sphere"]
    radius: PositiveFloat


Profile = Literal["square", "hexagon"]  # polygonal cross-sections, given by their width across flats


class Prism(_Object):
    """A prism standing on its base, square or hexagonal, `width` across flats. A hexagon has a
    vertex on its frame's x axis, so that its flats face y, where the fingers close."""

    shape: Literal["prism"]
    profile: Profile
    width: PositiveFloat
    height: PositiveFloat


class Container(_Object):
    """A movable part with a cavity: a container bottom (opening up) or a lid (opening down, its
    frame at its rim). A square outside and a square or hexagonal cavity, each `width` across flats;
    `floor` is the closed end's thickness. Built of convex pieces (a floor and one wall per side of
    the cavity), as PyBullet needs for a moving body."""

    shape: Literal["container"]
    profile: Literal["square"] = "square"  # the outside (the ring of walls is built of boxes)
    width: PositiveFloat
    height: PositiveFloat
    cavity_profile: Profile = "square"
    cavity_width: PositiveFloat
    floor: PositiveFloat = 0.005
    opening: Literal["up", "down"] = "up"

    @model_validator(mode="after")
    def _walls(self) -> "Container":
        corners = polygon_corners(self.cavity_profile, self.cavity_width / 2)
        if np.abs(corners).max() >= self.width / 2 - 0.001:  # at least 1 mm of wall everywhere
            raise ValueError(f"the cavity ({self.cavity_profile}, {self.cavity_width:g} across flats) does not fit "
                             f"inside the outside ({self.profile}, {self.width:g})")
        if self.floor >= self.height:
            raise ValueError(f"floor {self.floor:g} must be thinner than the height {self.height:g}")
        return self


class Hole(_Object):
    """A fixed block with a vertical hole whose floor is the table; its frame is the hole's top centre."""

    shape: Literal["hole"]
    radius: PositiveFloat  # inscribed radius of the hole (half the width across flats for a polygon)
    depth: PositiveFloat
    profile: Literal["round", "square", "hexagon"] = "round"
    wall: PositiveFloat = 0.03
    color: tuple[float, float, float, float] = (0.35, 0.4, 0.5, 1.0)

    @property
    def reach(self) -> float:
        """Largest horizontal distance from the axis to the wall: a round hole's polygon of walls has
        the radius inscribed, so its corners reach a little further."""
        return cavity_reach_of("round", self.radius) if self.profile == "round" else self.radius


ObjectSpec = Annotated[Union[Cylinder, Box, Cone, Sphere, Prism, Container, Hole], Field(discriminator="shape")]


def object_height(obj: ObjectSpec) -> float:
    if isinstance(obj, (Cylinder, Cone, Prism, Container)):
        return obj.height
    if isinstance(obj, Box):
        return obj.size[2]
    if isinstance(obj, Sphere):
        return 2 * obj.radius
    return obj.depth


def object_half_width(obj: ObjectSpec) -> float:
    """From the axis to the outside across flats (a round object's radius): what must pass a cavity."""
    if isinstance(obj, (Cylinder, Cone, Sphere, Hole)):
        return obj.radius
    if isinstance(obj, (Prism, Container)):
        return obj.width / 2
    return max(obj.size[0], obj.size[1]) / 2


def has_cavity(obj: ObjectSpec) -> bool:
    return isinstance(obj, (Hole, Container))


def cavity_half_width(obj: ObjectSpec) -> float:
    return obj.radius if isinstance(obj, Hole) else obj.cavity_width / 2


def cavity_profile(obj: ObjectSpec) -> str:
    return obj.profile if isinstance(obj, Hole) else obj.cavity_profile


def radial_clearance(hole: ObjectSpec, obj: ObjectSpec) -> float:
    """How far the object's axis may be off the cavity's axis inside it, as built: to a round hole's
    corners, or between a polygonal cavity's flats and the object's (aligned)."""
    if isinstance(hole, Hole) and hole.profile == "round":
        return hole.reach - object_half_width(obj)
    return cavity_half_width(hole) - object_half_width(obj)


def outside_profile(obj: ObjectSpec) -> str:
    """A part's outline seen from above: a polygon's, a square box's, else round."""
    if isinstance(obj, (Prism, Container)):
        return obj.profile
    if isinstance(obj, Box) and obj.size[0] == obj.size[1]:
        return "square"
    return "round"


def angular_play_deg(obj: ObjectSpec, target: ObjectSpec, fit: str) -> float | None:
    """How far a polygon may be turned about its axis in a cavity of the same polygon and keep half
    of its clearance (a 50 mm square in a 52 mm one: 1.2 degrees; at 2.3 it no longer passes at all),
    so that a place offset can still find the rest; None where turning does not matter (round parts,
    unlike profiles, or a cavity the polygon's corners clear)."""
    inner, outer = (obj, target) if fit == "into" else (target, obj)
    profile = outside_profile(inner)
    if profile == "round" or not has_cavity(outer) or cavity_profile(outer) != profile:
        return None
    corner = cavity_reach_of(profile, object_half_width(inner))
    room = (cavity_half_width(outer) + object_half_width(inner)) / 2  # half the clearance left
    if room >= corner:
        return None
    return float(np.degrees(np.pi / SIDES[profile] - np.arccos(room / corner)))


def fit_clearance(obj: ObjectSpec, target: ObjectSpec, fit: str) -> float:
    """`into`: the object into the target's cavity; `over`: the object's cavity over the target."""
    return radial_clearance(target, obj) if fit == "into" else radial_clearance(obj, target)


# ----------------------------------------------------------------------------- parameters


class ParameterSpec(Strict):
    default: float
    low: float
    high: float
    delta_max: PositiveFloat

    @model_validator(mode="after")
    def _ordered(self) -> "ParameterSpec":
        if (problem := definition_problem(self.default, self.low, self.high, self.delta_max)) is not None:
            raise ValueError(problem)
        return self


# ----------------------------------------------------------------------------- skills


class _Skill(Strict):
    name: str | None = None


class MoveToSpec(_Skill):
    """Move the gripper to a frame plus a relative translation and rotation, collision-free."""

    skill: Literal["move_to"]
    frame: str  # an object name (its detected frame), "world", or "tcp" (relative to the current pose)
    offset: tuple[Value, Value, Value] = (0.0, 0.0, 0.0)
    rotation: tuple[Value, Value, Value] = (0.0, 0.0, 0.0)  # roll, pitch, yaw about the tool-down pose
    approach: float = Field(0.0, ge=0.0)  # last stretch travelled straight down from this height
    speed: PositiveFloat = 1.0  # m/s, peak Cartesian speed
    approach_speed: PositiveFloat = 0.3
    max_acceleration: PositiveFloat = 10.0  # m/s^2, peak; short segments are slowed to respect it
    via_height: float | None = None  # lift to this z before travelling sideways (default: scene safe height)
    max_force: PositiveFloat = 25.0  # wrist force guard (N, tared at the start of the move)
    tolerance: PositiveFloat = 0.002  # final TCP position error that still counts as arrived
    # when the arm settles further than that from the target, aim once more at the target plus the error
    # left (PyBullet's null-space IK settles 2 mm short at the edge of the workspace) before giving up
    reaim: bool = False


class GripperSpec(_Skill):
    skill: Literal["gripper"]
    command: Literal["open", "close"]
    force: PositiveFloat = 40.0
    width: float | None = Field(None, ge=0.0, le=0.08)  # target opening (default: fully closed/open)
    expect_object: bool = True  # closing on nothing fails the skill
    timeout: PositiveFloat = 1.0


class DepthCheck(Strict):
    """Where a tactile move must stop: the TCP (`of: tcp`) or the held part's base (`of: part`) at most
    `max_height` above the frame, else it jammed. The part's base is reckoned as a controller would,
    from the TCP and the height it grasped the part at, so a part held higher or lower in the hand
    neither reads as jammed when it is seated nor as seated when it is stuck on the rim."""

    frame: str
    max_height: float
    of: Literal["tcp", "part"] = "tcp"


class TactileSpec(_Skill):
    """Constant-speed move until a force limit is reached, read from the wrist F/T sensor."""

    skill: Literal["tactile"]
    direction: Vec3 = (0.0, 0.0, -1.0)
    speed: PositiveFloat = 0.1  # m/s
    rotation_speed: Vec3 = (0.0, 0.0, 0.0)  # rad/s about world axes
    force_limit: PositiveFloat | None = 10.0  # total force (N)
    axis_limits: tuple[float, float, float, float, float, float] | None = None  # |Fx|,|Fy|,|Fz|,|Tx|,|Ty|,|Tz|
    max_distance: PositiveFloat = 0.15  # no contact within this distance fails the skill
    depth_check: DepthCheck | None = None  # stopping higher fails the skill (nothing is released on a rim)

    @model_validator(mode="after")
    def _has_limit(self) -> "TactileSpec":
        if self.force_limit is None and self.axis_limits is None:
            raise ValueError("give force_limit or axis_limits")
        return self


class SearchSpec(_Skill):
    """A force-guided Archimedean spiral pressed along the insertion axis, as robot controllers ship it
    (after a jammed insertion): the part is pressed with `force` and moved along a spiral of `pitch` per
    turn at `speed`; it is found when it sinks `found_depth` below where it met the surface, and the
    search gives up at `max_radius` or after `time_limit`. `frame` and `max_height`: a part already that
    low (an insertion that did not jam) needs no search. Numbers may name parameters, to be tuned."""

    skill: Literal["search"]
    axis: Vec3 = (0.0, 0.0, -1.0)
    pitch: Value = 0.001  # m per turn
    max_radius: Value = 0.006  # m
    speed: Value = 0.01  # m/s along the spiral
    force: Value = 8.0  # N pressed along the axis
    found_depth: Value = 0.004  # m below the contact
    time_limit: PositiveFloat = 20.0  # s
    force_limit: PositiveFloat = 40.0  # N: more stops the search (it must not force the part)
    frame: str | None = None
    max_height: float | None = None
    of: Literal["tcp", "part"] = "part"


SkillSpec = Annotated[Union[MoveToSpec, GripperSpec, TactileSpec, SearchSpec], Field(discriminator="skill")]


# ----------------------------------------------------------------------------- actions and task


class SuccessSpec(Strict):
    seat_tolerance: PositiveFloat = 0.005  # object base within this of its seat
    max_tilt_deg: PositiveFloat = 5.0
    center_tolerance: PositiveFloat | None = None  # default: the radial clearance
    # How far from the part's axis (horizontally, either way) the gripper may close for the pick to count
    # as aligned; default: anywhere a round part, across the pads only a polygon. An off-centre pick holds
    # in every engine, but where the part then sits in the hand is each engine's own: a pick asked to
    # centre is the one whose tuned parameters carry to another cell (bench transfer). The truth judge
    # measures it to the true part; the observable judge, which does not see the part in the hand, to
    # the detected one.
    pick_tolerance: PositiveFloat | None = None
    # Height of the object's base above the target's frame when seated (default: the cavity's floor:
    # the table for a hole, the floor's top for a container; for a fit over the target, its rim).
    seat_height: float | None = None


Goal = Literal["grasped", "aligned", "centered", "success"]


class StageSpec(Strict):
    """A group of an action's parameters tuned together until `goal` holds (earlier stages kept)."""

    parameters: list[str] = Field(min_length=1)
    goal: Goal


class ActionSpec(Strict):
    name: str
    object: str | None = None  # the object this action picks
    target: str | None = None  # what it goes into (a hole or a container, taken where it stands now)
    fit: Literal["into", "over"] = "into"  # into the target's cavity, or its own cavity over the target
    parameters: list[str] | None = None  # default: those its skills reference
    skills: list[SkillSpec] = Field(min_length=1)
    success: SuccessSpec = SuccessSpec()
    # Default stages: the parameters of the skills up to the gripper closing (goal: aligned, a hold
    # the fit allows), then the rest (goal: success).
    stages: list[StageSpec] | None = None

    def skill_names(self) -> list[str]:
        """Each skill's name in the tree: its own, else its kind and place (`move_to_0`)."""
        return [skill.name or f"{skill.skill}_{i}" for i, skill in enumerate(self.skills)]


class ScenarioSpec(Strict):
    """How scenarios (a vision-system error plus a programming error) are sampled."""

    vision_object: str | None = None  # the object whose detected pose is wrong (default: first action's)
    vision_objects: list[str] | None = None  # every object with its own localization error (default: that one)
    vision_error: float = Field(0.005, ge=0.0)  # max |error| per horizontal axis (m)
    programming_error: dict[str, float] = {}  # max |offset| per parameter (default: its delta_max)


class CameraSpec(Strict):
    target: Vec3 = (0.45, 0.0, 0.05)
    distance: PositiveFloat = 0.9
    yaw: float = 50.0
    pitch: float = -30.0
    width: PositiveInt = 320
    height: PositiveInt = 240
    fps: PositiveFloat = 15.0


# ----------------------------------------------------------------------------- force recordings


class RecordingAxis(Strict):
    """One varied offset of a recording: the parameter it offsets, realised by moving the object.

    The robot executes the parameter's nominal value while the true object stands shifted the other
    way, so the commanded path is the same at every grid point and the wrench history depends on the
    contact only (varying the commanded parameter would let the arm's own dynamics tell the offset).
    Without an object (a target that an earlier action placed cannot be moved beforehand), the
    parameter itself is offset.
    """

    parameter: str
    object: str | None = None
    axis: Literal["x", "y"] = "x"


class RecordingSpec(Strict):
    """A grid of offsets relative to the correct position, each executed in PyBullet.

    A grid of `points` per axis over `span` places its points at the centres of `points` equal cells:
    40 points over 4 cm are -19.5, -18.5, ..., +19.5 mm (1 mm apart); 8 points, -17.5 ... +17.5 mm.
    """

    action: str | None = None  # default: the first action
    axes: list[RecordingAxis] = Field(min_length=1, max_length=4)
    phases: list[str] = Field(min_length=1)  # the histories the recording keeps
    points: int = Field(ge=2, le=200)
    span: PositiveFloat = 0.04  # m, the grid's extent per axis
    errors: list[str] | None = None  # objects with localization errors in episodes (default: the axes')


class ForcesSpec(Strict):
    """Wrist force/torque histories by phase (each phase: consecutive skills of one action), resampled
    to `length` samples per execution, and the grid recordings the force models learn from."""

    phases: dict[str, list[str]] = {}
    length: int = Field(64, ge=4, le=1024)
    recordings: dict[str, RecordingSpec] = {}


class TaskSpec(Strict):
    name: str
    description: str = ""
    physics: Physics = Physics()
    safe_height: PositiveFloat = 0.25  # z every transfer move travels at
    home: Vec3 = (0.5, 0.0, 0.25)  # TCP position (tool pointing down) every execution starts from
    objects: dict[str, ObjectSpec]
    parameters: dict[str, ParameterSpec] = {}
    actions: list[ActionSpec] = Field(min_length=1)
    reward: Literal["eq6"] = "eq6"
    # Per optimizer, the options this task's processes start with (BOBYQA's first radius, say), checked
    # against the optimizer when the task loads; an option a run gives itself wins
    optimizers: dict[str, dict[str, Any]] = {}
    scenario: ScenarioSpec = ScenarioSpec()
    camera: CameraSpec = CameraSpec()
    forces: ForcesSpec = ForcesSpec()
