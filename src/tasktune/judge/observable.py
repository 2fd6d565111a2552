"""The observable judge's adapter: an action's end state from what a real cell senses, never from a
simulator's ground truth. It answers the same questions as a simulator's Truth (truth.py), so the one
judge (criteria.judge) decides both, from:

- the gripper's width: closed on something (wider than nothing, narrower than open) is a hold, and a
  hold that moved up with the TCP is an object lifted clear of its support;
- the depth a guarded insertion reached: where the TCP stopped, less the grasp height, is the part's base;
- the poses the vision source re-detects after the execution, all through one camera whose systematic
  error (the scenario's vision error of the task's vision object) shifts every object alike, so a
  part's position relative to its target is what the camera really measures.

A tilt is not sensed (0). On a simulator this view can be set beside the truth judge's to compare them.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ..cell.protocol import Cell
from ..spec.geometry import MIN_OBJECT_WIDTH, OPENING
from ..spec.schema import ObjectSpec, TaskSpec
from .state import ActionRecord

OPEN_MARGIN = 0.005  # m: fingers this close to fully open hold nothing


class ObservedView:
    """The Truth protocol answered from a cell's senses (see the module docstring)."""

    def __init__(self, cell: Cell, spec: TaskSpec, camera_error: np.ndarray | None):
        self.cell, self.spec = cell, spec
        self.camera_error = None if camera_error is None else np.asarray(camera_error, dtype=float)
        self.start = {name: self._detect(name, moved=False) for name in spec.objects}
        self.gripped_at: dict[str, float] = {}  # object -> TCP height when the fingers first held it
        self.depths: dict[str, float] = {}  # object -> its base height where a depth-checked insertion stopped
        self.ended = False

    def _detect(self, name: str, moved: bool) -> tuple[np.ndarray, float]:
        return self.cell.detected_frame(name, self.camera_error, moved)

    def finish(self, records: dict[str, ActionRecord]) -> None:
        """The execution ended: from now on poses are re-detected; the insertions' depths are known."""
        self.ended = True
        for action in self.spec.actions:
            record = records.get(action.name)
            if record is not None and record.stopped_at is not None and record.grasp_height is not None:
                self.depths[action.object] = float(record.stopped_at[2] - record.grasp_height)

    def object_spec(self, name: str) -> ObjectSpec:
        return self.spec.objects[name]

    def start_frame(self, name: str) -> np.ndarray:
        return self.start[name][0].copy()

    def held_by_both_fingers(self, name: str) -> bool:
        return MIN_OBJECT_WIDTH <= self.cell.gripper_width() <= OPENING - OPEN_MARGIN

    def base_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        if not self.ended and self.held_by_both_fingers(name):  # carried: it rises with the TCP
            height = self.cell.tcp()[0][2]
            lift = height - self.gripped_at.setdefault(name, height)
            frame, yaw = self.start[name]
            position = frame + [0.0, 0.0, max(0.0, lift)]
        else:
            position, yaw = self._detect(name, moved=self.ended)
            if self.ended and name in self.depths:
                position[2] = self.depths[name]
        return position, Rotation.from_euler("z", yaw).as_quat()

    def current_frame(self, name: str) -> tuple[np.ndarray, float]:
        if self.spec.objects[name].shape == "hole":
            return self.start[name][0].copy(), self.start[name][1]
        position, orientation = self.base_pose(name)
        return position, float(Rotation.from_quat(orientation).as_euler("xyz")[2])

    def tilt_deg(self, name: str) -> float:
        return 0.0

    def final_poses(self) -> dict[str, dict[str, list]]:
        poses = {}
        for name, obj in self.spec.objects.items():
            if obj.shape != "hole":
                position, orientation = self.base_pose(name)
                poses[name] = {"position": np.round(position, 6).tolist(), "orientation": np.round(orientation, 6).tolist()}
        return poses
