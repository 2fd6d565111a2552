"""The cell protocol: the few things a skill, an execution and a judge need from any robot cell.

A cell moves the TCP along a path (with a wrench guard on its last segment), makes a constant-speed
move that stops on a wrench limit, opens and closes the gripper and reports its width, reads the
wrist wrench, tells where its vision system detects an object, rebuilds its scene for the next
execution and keeps the execution's clock. A motion is started once and advanced one control period
at a time (`tick`), so skills stay non-blocking py_trees behaviours on every backend. Simulators
also expose their ground truth (`truth`), which only the truth judge reads.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Protocol, runtime_checkable

import numpy as np

from ..spec.schema import ObjectSpec, TaskSpec


class CellError(Exception):
    """The cell refused a command or failed mid-execution: the execution fails with this reason."""


@dataclass(frozen=True)
class Path:
    """A TCP path: positions from where the last motion ended to the target, each segment's peak speed,
    the peak acceleration, and the orientation turned from the start's to `orientation` on the way."""

    waypoints: tuple[np.ndarray, ...]
    speeds: tuple[float, ...]
    acceleration: float
    orientation: tuple[float, ...]
    guard_force: float | None = None  # N, on the last segment, tared as it starts
    tolerance: float = 0.002  # m: arrived within this of the target
    reaim: bool = False  # settled further than that: aim once more at the target plus the error left


@dataclass(frozen=True)
class Probe:
    """A constant-speed move that stops when the tared wrench reaches a limit."""

    direction: np.ndarray  # unit vector
    speed: float
    rotation_speed: np.ndarray  # rad/s about world axes
    max_distance: float
    force_limit: float | None = None  # total force, N
    axis_limits: tuple[float, ...] | None = None  # |Fx| |Fy| |Fz| |Tx| |Ty| |Tz|


@dataclass(frozen=True)
class Spiral:
    """A force-guided Archimedean spiral from where the last motion ended: pressed with `force` along
    `axis`, `pitch` per turn at `speed`; it ends "found" once the TCP sank `found_depth` along the axis,
    "gave_up" at `max_radius` or after `time_limit`, "guard" beyond `force_limit`."""

    axis: np.ndarray  # unit vector
    pitch: float
    max_radius: float
    speed: float
    force: float
    found_depth: float
    time_limit: float
    force_limit: float


@dataclass
class Event:
    """How a motion ended: "arrived", "guard" (the wrench limit, `value` its force), "unreachable"
    (`value` the distance left), "stopped" (a probe met its limit at `position`), "no_contact", "done"
    (the gripper, `value` its width), "found" or "gave_up" (a spiral search, `value` its radius). `collisions`: contacts that appeared on the way."""

    kind: str
    value: float = 0.0
    position: np.ndarray | None = None
    collisions: list[str] = field(default_factory=list)


@runtime_checkable
class Motion(Protocol):
    def tick(self) -> Event | None:
        """One control period; the event that ended the motion, or None while it runs."""


class Ended:
    """A motion that has already ended (a dry cell's, or a skill with nothing to do)."""

    def __init__(self, event: Event):
        self.event = event

    def tick(self) -> Event:
        return self.event


@runtime_checkable
class Truth(Protocol):
    """What a simulator knows and a real cell does not: where the objects truly are."""

    def object_spec(self, name: str) -> ObjectSpec: ...

    def start_frame(self, name: str) -> np.ndarray: ...

    def base_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]: ...

    def current_frame(self, name: str) -> tuple[np.ndarray, float]: ...

    def tilt_deg(self, name: str) -> float: ...

    def held_by_both_fingers(self, name: str) -> bool: ...

    def final_poses(self) -> dict[str, dict[str, list]]: ...


@runtime_checkable
class Cell(Protocol):
    name: str
    spec: TaskSpec
    truth: Truth | None  # None on a real cell
    senses_truth: bool  # declared by the backend's class: its default judge, known before a cell is opened
    errors: tuple[type[Exception], ...]  # what a refused command raises: that execution fails, no other

    def reset(self, displacement: dict[str, tuple[float, float]] | None = None, watched: bool = False) -> None: ...

    @property
    def time(self) -> float: ...

    @property
    def steps(self) -> int: ...

    def commanded_tcp(self) -> tuple[np.ndarray, np.ndarray]: ...

    def tcp(self) -> tuple[np.ndarray, np.ndarray]: ...

    def move(self, path: Path, holding: str | None) -> Motion: ...

    def probe(self, probe: Probe) -> Motion: ...

    def search(self, spiral: Spiral) -> Motion: ...

    def gripper(self, width: float, force: float, timeout: float) -> Motion: ...

    def gripper_width(self) -> float: ...

    def wrench(self) -> np.ndarray: ...

    def detected_frame(self, name: str, vision_error: np.ndarray | None, moved: bool) -> tuple[np.ndarray, float]: ...

    def holds(self, name: str) -> bool: ...

    on_sample: list[Callable[[float, np.ndarray], None]]  # called with (time, wrench) at every sample

    def problem(self) -> str | None: ...

    def settle(self) -> None: ...

    def close(self) -> None: ...
