"""An offscreen camera that records an execution as an animated GIF (works in DIRECT mode)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from .bullet import pb
from PIL import Image

from ..spec.schema import CameraSpec


class GifCamera:
    def __init__(self, spec: CameraSpec):
        self.spec = spec
        self.frames: list[Image.Image] = []
        self._cell = None
        self._every = 1

    def attach(self, cell) -> None:
        spec, b = self.spec, cell.bullet
        self._cell = cell
        self._view = b.computeViewMatrixFromYawPitchRoll(spec.target, spec.distance, spec.yaw, spec.pitch, 0, 2)
        self._proj = b.computeProjectionMatrixFOV(50, spec.width / spec.height, 0.05, 5.0)
        self._every = max(1, round(1.0 / (spec.fps * cell.world.dt)))
        cell.world.step_hooks.append(self._capture)
        self._capture(force=True)

    def detach(self, cell) -> None:
        self._capture(force=True)
        cell.world.step_hooks.remove(self._capture)
        self._cell = None

    def _capture(self, force: bool = False) -> None:
        cell = self._cell
        if not force and cell.world.steps % self._every:
            return
        w, h = self.spec.width, self.spec.height
        _, _, rgba, _, _ = cell.bullet.getCameraImage(w, h, self._view, self._proj, renderer=pb.ER_TINY_RENDERER)
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(h, w, 4)[:, :, :3]
        self.frames.append(Image.fromarray(rgb))

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        duration = int(1000 / self.spec.fps)
        self.frames[0].save(path, save_all=True, append_images=self.frames[1:], duration=duration, loop=0)
        return path
