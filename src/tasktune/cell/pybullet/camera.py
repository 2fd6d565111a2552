"""An offscreen camera that records an execution as an animated GIF (works in DIRECT mode)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from ...spec.schema import CameraSpec
from .bullet import pb


def view_matrices(bullet, spec: CameraSpec) -> tuple[list[float], list[float]]:
    view = bullet.computeViewMatrixFromYawPitchRoll(spec.target, spec.distance, spec.yaw, spec.pitch, 0, 2)
    return view, bullet.computeProjectionMatrixFOV(50, spec.width / spec.height, 0.05, 5.0)


def snapshot(cell, spec: CameraSpec, matrices=None) -> np.ndarray:
    """The scene as the task's camera sees it: an H x W x 3 uint8 image (CPU renderer, no display)."""
    view, proj = matrices or view_matrices(cell.bullet, spec)
    w, h = spec.width, spec.height
    _, _, rgba, _, _ = cell.bullet.getCameraImage(w, h, view, proj, renderer=pb.ER_TINY_RENDERER)
    return np.asarray(rgba, dtype=np.uint8).reshape(h, w, 4)[:, :, :3].copy()


class StillCamera:
    """Pictures of an execution: the initial state and the scene as each of `after` (skill names) ends."""

    def __init__(self, spec: CameraSpec, after: list[str]):
        self.spec, self.after = spec, list(after)
        self.stills: list[tuple[str, np.ndarray]] = []
        self._cell = None

    def attach(self, cell) -> None:
        self._cell = cell
        self.stills.append(("initial state", snapshot(cell, self.spec)))

    def skill_ended(self, skill: str) -> None:
        if skill in self.after:
            self.stills.append((f"after {skill}", snapshot(self._cell, self.spec)))

    def detach(self, cell) -> None:
        self._cell = None

    def save(self, path: str | Path, title: str = "", labels: list[str] | None = None) -> Path:
        """The stills side by side in one PNG (matplotlib)."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fig, axes = plt.subplots(1, len(self.stills), figsize=(3.2 * len(self.stills), 2.9), squeeze=False)
        for k, (ax, (label, image)) in enumerate(zip(axes[0], self.stills)):
            ax.imshow(image)
            ax.set_title(labels[k] if labels and k < len(labels) else label, fontsize=9)
            ax.axis("off")
        if title:
            fig.suptitle(title, fontsize=10)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        return path


class GifCamera:
    def __init__(self, spec: CameraSpec):
        self.spec = spec
        self.frames: list[Image.Image] = []
        self._cell = None
        self._every = 1

    def attach(self, cell) -> None:
        spec = self.spec
        self._cell = cell
        self._matrices = view_matrices(cell.bullet, spec)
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
        self.frames.append(Image.fromarray(snapshot(cell, self.spec, self._matrices)))

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        duration = int(1000 / self.spec.fps)
        self.frames[0].save(path, save_all=True, append_images=self.frames[1:], duration=duration, loop=0)
        return path
