"""Where a real cell's senses come from, each a plugin behind a small interface:

- a wrench source `read() -> 6 numbers` (force N, torque N m, in the robot's base frame): by default the
  Franka's own estimate O_F_ext_hat_K; an external F/T sensor is a plugin. The cell tares it (zeroes it)
  before every guarded move.
- a pose source `detect(name, vision_error, moved) -> (position, yaw)` in the task frame, and `refresh()`
  before every execution: `file` re-reads the user's vision system's detections, `prompt` asks the
  operator (a real detection carries its own error and sees the object where it is: both ignore the
  scenario's `vision_error` and `moved`, which only a simulated vision system needs).
- a reset source `reset(cell)`: `prompt` waits until the operator has put the parts back.

A plugin is named 'module:attribute', a callable taking the cell and returning the source.
"""

from __future__ import annotations

import importlib
import json
from pathlib import Path
from typing import Callable

import numpy as np

from .cellfile import CellFileError


class FrankaWrench:
    """The Franka's estimated external wrench at the end effector, in the base frame (O_F_ext_hat_K)."""

    def __init__(self, cell):
        self.cell = cell

    def read(self) -> np.ndarray:
        return np.array(self.cell.robot.state.O_F_ext_hat_K, dtype=float)


class FilePoses:
    """Detections the user's vision system writes: {"objects": {NAME: {"position": [x, y, z], "yaw": r}}}."""

    def __init__(self, cell):
        if cell.config.sources.poses_file is None:
            raise CellFileError("sources.poses_file: the 'file' pose source needs the detections' JSON file")
        self.path = Path(cell.config.sources.poses_file)
        self.poses: dict = {}

    def refresh(self) -> None:
        try:
            self.poses = json.loads(self.path.read_text())["objects"]
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise CellFileError(f"{self.path}: cannot read the detections ({exc})") from None

    def detect(self, name: str, vision_error=None, moved: bool = False) -> tuple[np.ndarray, float]:
        if name not in self.poses:
            raise CellFileError(f"{self.path}: no detection of '{name}'")
        pose = self.poses[name]
        return np.array(pose["position"], dtype=float), float(pose.get("yaw", 0.0))


class PromptPoses:
    """The operator types where each object is (x y z [yaw], task frame, metres)."""

    def __init__(self, cell, ask: Callable[[str], str] = input):
        self.ask, self.answers = ask, {}

    def refresh(self) -> None:
        self.answers = {}  # asked again for the next execution

    def detect(self, name: str, vision_error=None, moved: bool = False) -> tuple[np.ndarray, float]:
        if name not in self.answers:
            values = [float(v) for v in self.ask(f"where is {name}? x y z [yaw]: ").split()]
            if len(values) not in (3, 4):
                raise CellFileError(f"the position of {name}: expected 'x y z [yaw]', got {len(values)} numbers")
            self.answers[name] = (np.array(values[:3]), values[3] if len(values) == 4 else 0.0)
        position, yaw = self.answers[name]
        return position.copy(), yaw


class PromptReset:
    """The operator puts the parts back where the task file has them and confirms."""

    def __init__(self, cell, ask: Callable[[str], str] = input):
        self.ask = ask

    def reset(self, cell) -> None:
        self.ask("put the parts back, then press Enter: ")


BUILT_IN = {
    "wrench": {"franka": FrankaWrench},
    "poses": {"file": FilePoses, "prompt": PromptPoses},
    "reset": {"prompt": PromptReset},
}


def make_source(kind: str, name: str, cell, built_in: dict[str, Callable] | None = None):
    """The `kind` source called `name`: a built-in (the backend's own first), or a plugin 'module:attribute'."""
    known = {**BUILT_IN[kind], **(built_in or {})}
    if name in known:
        return known[name](cell)
    if ":" not in name:
        raise CellFileError(f"sources.{kind}: unknown source '{name}' (built in: {', '.join(known)}; "
                            "or a plugin 'module:attribute')")
    module, _, attribute = name.partition(":")
    try:
        factory = getattr(importlib.import_module(module), attribute)
    except (ImportError, AttributeError) as exc:
        raise CellFileError(f"sources.{kind}: cannot load plugin '{name}' ({exc})") from None
    return factory(cell)
