"""The task-file schema: everything a user writes to describe a task, validated with pydantic.

A task file holds the scene objects and their geometry, the tunable parameters, the actions
and their skills, the reward, the error model of a scenario and the physics settings. A new
variant of a task (other sizes, clearances or parameter ranges) is a new file, no Python.
"""

from __future__ import annotations

from typing import Annotated, Literal, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, PositiveFloat, PositiveInt, model_validator

from ..params import definition_problem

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


ROUND_HOLE_WALLS = 16  # a round hole is built as a polygon of this many walls (PyBullet: 16 pieces at most)


class Hole(_Object):
    """A fixed block with a vertical hole whose floor is the table; its frame is the hole's top centre."""

    shape: Literal["hole"]
    radius: PositiveFloat  # inscribed radius of the hole (half-width for a square hole)
    depth: PositiveFloat
    profile: Literal["round", "square"] = "round"
    wall: PositiveFloat = 0.03
    color: tuple[float, float, float, float] = (0.35, 0.4, 0.5, 1.0)

    @property
    def reach(self) -> float:
        """Largest horizontal distance from the axis to the wall: a round hole's polygon of walls has
        the radius inscribed, so its corners reach a little further."""
        return self.radius / np.cos(np.pi / ROUND_HOLE_WALLS) if self.profile == "round" else self.radius


ObjectSpec = Annotated[Union[Cylinder, Box, Cone, Sphere, Hole], Field(discriminator="shape")]


def object_height(obj: ObjectSpec) -> float:
    if isinstance(obj, (Cylinder, Cone)):
        return obj.height
    if isinstance(obj, Box):
        return obj.size[2]
    if isinstance(obj, Sphere):
        return 2 * obj.radius
    return obj.depth


def object_half_width(obj: ObjectSpec) -> float:
    """Largest horizontal distance from the axis to the surface (what must pass a hole)."""
    if isinstance(obj, (Cylinder, Cone, Sphere, Hole)):
        return obj.radius
    return max(obj.size[0], obj.size[1]) / 2


def radial_clearance(hole: Hole, obj: ObjectSpec) -> float:
    """How far the object's axis may be off the hole's axis inside it, as built."""
    return hole.reach - object_half_width(obj)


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


class GripperSpec(_Skill):
    skill: Literal["gripper"]
    command: Literal["open", "close"]
    force: PositiveFloat = 40.0
    width: float | None = Field(None, ge=0.0, le=0.08)  # target opening (default: fully closed/open)
    expect_object: bool = True  # closing on nothing fails the skill
    timeout: PositiveFloat = 1.0


class DepthCheck(Strict):
    """Where a tactile move must stop: the TCP at most `max_height` above the frame, else it jammed."""

    frame: str
    max_height: float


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


SkillSpec = Annotated[Union[MoveToSpec, GripperSpec, TactileSpec], Field(discriminator="skill")]


# ----------------------------------------------------------------------------- actions and task


class SuccessSpec(Strict):
    seat_tolerance: PositiveFloat = 0.005  # object base within this of the hole floor
    max_tilt_deg: PositiveFloat = 5.0
    center_tolerance: PositiveFloat | None = None  # default: the radial clearance


Goal = Literal["grasped", "centered", "success"]


class StageSpec(Strict):
    """A group of an action's parameters tuned together until `goal` holds (earlier stages kept)."""

    parameters: list[str] = Field(min_length=1)
    goal: Goal


class ActionSpec(Strict):
    name: str
    object: str | None = None  # the object this action picks
    target: str | None = None  # the hole it inserts the object into
    parameters: list[str] | None = None  # default: those its skills reference
    skills: list[SkillSpec] = Field(min_length=1)
    success: SuccessSpec = SuccessSpec()
    # Default stages: the parameters of the skills up to the gripper closing (goal: grasped),
    # then the rest (goal: success).
    stages: list[StageSpec] | None = None


class ScenarioSpec(Strict):
    """How scenarios (a vision-system error plus a programming error) are sampled."""

    vision_object: str | None = None  # the object whose detected pose is wrong (default: first action's)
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
    """

    parameter: str
    object: str
    axis: Literal["x", "y"]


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
    scenario: ScenarioSpec = ScenarioSpec()
    camera: CameraSpec = CameraSpec()
    forces: ForcesSpec = ForcesSpec()
