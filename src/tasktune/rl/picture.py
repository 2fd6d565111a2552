"""Rendering for the environments: the PyBullet scene of the episode's task, in a cell of its own posed to
show the episode (the gripper at the grasp position), or the cell a PyBullet-backed step left behind.
`render_mode="rgb_array"` returns the camera's picture, "human" shows the PyBullet GUI."""

from __future__ import annotations

import gymnasium as gym

from ..cell.pybullet.camera import snapshot
from ..cell.pybullet.cell import PyBulletCell

RENDER_MODES = ["rgb_array", "human"]


def check_render_mode(render_mode: str | None) -> str | None:
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise ValueError(f"render_mode must be one of {RENDER_MODES}, got {render_mode!r}")
    return render_mode


class Picture:
    """One picture cell per environment, rebuilt when the episode's task changes (a generic object)."""

    def __init__(self, render_mode: str | None):
        self.render_mode = check_render_mode(render_mode)
        self._cell: tuple | None = None  # (task, cell)

    def render(self, task, grasp_tcp, executed=None):
        """The scene: `executed` (a cell as its last execution left it) or the task posed at `grasp_tcp`."""
        if self.render_mode is None:
            gym.logger.warn("render() was called without a render_mode; pass render_mode='rgb_array' to gym.make")
            return None
        cell = executed if executed is not None and self.render_mode == "rgb_array" else None
        if cell is None:
            if self._cell is None or self._cell[0] is not task:
                self.close()
                self._cell = (task, PyBulletCell(task.spec, gui=self.render_mode == "human", visual=True))
            cell = self._cell[1]
            with cell.world.drawing_paused():
                cell.reset()
                cell.robot.place(grasp_tcp())
        return snapshot(cell, task.spec.camera) if self.render_mode == "rgb_array" else None

    def close(self) -> None:
        if self._cell is not None:
            self._cell[1].close()
            self._cell = None
