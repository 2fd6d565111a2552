"""The cell file (`--cell-file FILE`, YAML): where a Franka cell's robot is, where the task frame lies in
its base frame, the workspace, the dynamics, the force limit, and where wrenches, poses and resets come
from. Validated like a task file: an error names the file and the field."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, PositiveFloat, ValidationError, model_validator

from ...errors import TaskTuneError

Vec3 = tuple[float, float, float]


class CellFileError(TaskTuneError):
    """A cell file that cannot be read or is not valid."""


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class TaskFrame(Strict):
    """The task file's world frame in the robot's base frame."""

    position: Vec3 = (0.0, 0.0, 0.0)
    yaw: float = 0.0  # radians about the base's z

    def to_base(self, point) -> np.ndarray:
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        x, y, z = point
        return np.array([c * x - s * y, s * x + c * y, z]) + self.position

    def from_base(self, point) -> np.ndarray:
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        x, y, z = np.asarray(point, dtype=float) - self.position
        return np.array([c * x + s * y, -s * x + c * y, z])


class Workspace(Strict):
    """A box in the task frame every commanded TCP target must lie in."""

    low: Vec3 = (0.2, -0.45, 0.0)
    high: Vec3 = (0.8, 0.45, 0.6)

    @model_validator(mode="after")
    def _ordered(self) -> "Workspace":
        if any(lo >= hi for lo, hi in zip(self.low, self.high)):
            raise ValueError(f"low {list(self.low)} must be below high {list(self.high)} on every axis")
        return self

    def outside(self, point) -> bool:
        return bool(np.any(np.asarray(point) < self.low) or np.any(np.asarray(point) > self.high))


class Sources(Strict):
    """Where the cell's senses come from: a built-in name or a plugin as 'module:attribute'."""

    wrench: str = "franka"  # the Franka's estimated external wrench O_F_ext_hat_K
    poses: str = "file"  # file | prompt (franka-sim: sim, the true pose plus the scenario's vision error)
    reset: str = "prompt"  # prompt (franka-sim: sim, the parts put back directly)
    poses_file: str | None = None  # the `file` source's JSON: {"objects": {NAME: {"position": [x, y, z], "yaw": r}}}


class CellFile(Strict):
    robot: str | None = None  # the robot's address (--robot overrides it)
    task_frame: TaskFrame = TaskFrame()
    workspace: Workspace = Workspace()
    dynamics: float = Field(0.2, gt=0.0, le=1.0)  # franky's relative_dynamics_factor for every motion
    force_limit: PositiveFloat = 60.0  # N: the robot stops and the execution fails beyond it
    control_period: PositiveFloat = 0.01  # s between two polls of a running motion
    sources: Sources = Sources()


def load_cell_file(path: Path | None, defaults: dict | None = None) -> CellFile:
    """The cell file at `path` over the backend's defaults (none: the defaults alone)."""
    data = dict(defaults or {})
    if path is not None:
        path = Path(path)
        if not path.is_file():
            raise CellFileError(f"--cell-file: no such file '{path}'")
        try:
            raw = yaml.safe_load(path.read_text())
        except yaml.YAMLError as exc:
            raise CellFileError(f"{path}: not YAML ({str(exc).splitlines()[0]})") from None
        if not isinstance(raw, dict):
            raise CellFileError(f"{path}: expected a mapping of cell fields")
        data.update(raw)
    try:
        return CellFile.model_validate(data)
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first["loc"]) or "(top)"
        raise CellFileError(f"{path or 'cell defaults'}: {where}: {first['msg']}") from None
