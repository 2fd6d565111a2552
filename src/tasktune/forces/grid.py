"""The offset grid of a force recording, and how one grid point becomes an execution.

An offset is relative to the correct position (the true object's, not the detected one's) in the
frame of the parameter it offsets. It is realised by moving the true object the other way while the
robot believes the object is where its spec puts it and executes the nominal parameters: the same
commanded path at every point, so the wrench history tells the contact and not the arm's motion.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..spec.geometry import axis_of
from ..spec.loader import TaskDefinition
from ..spec.schema import RecordingSpec


@dataclass(frozen=True)
class Grid:
    parameters: tuple[str, ...]  # one per axis
    objects: tuple[str | None, ...]  # the object moved for each axis (None: the parameter is offset)
    directions: tuple[str, ...]  # "x" or "y" of each axis, in the object's frame
    points: int
    span: float

    @classmethod
    def of(cls, spec: RecordingSpec) -> "Grid":
        return cls(tuple(a.parameter for a in spec.axes), tuple(a.object for a in spec.axes),
                   tuple(a.axis for a in spec.axes), spec.points, spec.span)

    @property
    def step(self) -> float:
        return self.span / self.points

    @property
    def fine(self) -> bool:
        """A 1 mm grid: its points judge success where they stand (a 5 mm grid has too few near it)."""
        return self.step <= 0.0011

    @property
    def values(self) -> np.ndarray:
        """The points of one axis: the centres of `points` equal cells tiling [-span/2, +span/2]."""
        return -self.span / 2 + self.step * (np.arange(self.points) + 0.5)

    @property
    def shape(self) -> tuple[int, ...]:
        return (self.points,) * len(self.parameters)

    @property
    def size(self) -> int:
        return self.points ** len(self.parameters)

    @property
    def limit(self) -> float:
        """The largest recorded offset per axis (the known range is the cube within it)."""
        return float(self.values[-1])

    def offsets(self) -> np.ndarray:
        """Every grid point, (size, axes), the last axis varying fastest (C order)."""
        mesh = np.meshgrid(*([self.values] * len(self.parameters)), indexing="ij")
        return np.stack([m.reshape(-1) for m in mesh], axis=1)

    def as_dict(self) -> dict:
        return {"parameters": list(self.parameters), "objects": list(self.objects),
                "directions": list(self.directions), "points": self.points, "span": self.span}


def execution_of(task: TaskDefinition, grid: Grid, offset: np.ndarray, action: int | None = None) -> tuple:
    """The job that executes `offset`: nominal parameters and the true objects moved by -offset
    (rotated by their yaw) with a belief that has not moved, or, for an axis without an object, the
    parameter offset; executed until `action`."""
    params = task.space.defaults
    shifts: dict[str, np.ndarray] = {}
    for name, obj, direction, value in zip(grid.parameters, grid.objects, grid.directions, offset):
        if obj is None:
            params[name] += float(value)
        else:
            shifts[obj] = shifts.get(obj, np.zeros(2)) - float(value) * axis_of(task.spec.objects[obj].yaw, direction)
    displacement = {k: (float(v[0]), float(v[1])) for k, v in shifts.items()}
    vision = {k: (-v[0], -v[1]) for k, v in displacement.items()}
    return params, vision, displacement, action
