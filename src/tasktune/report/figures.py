"""The report's pictures, with matplotlib: each reuses the function that draws it elsewhere.

Cheap by design: learning curves are drawn from the training logs' CSVs, the box plot from the
benchmark's runs.csv, Figures 3 and 4 are one execution each (0.1 s, 0.7 s) filmed by a StillCamera,
and the demo GIF is the demo's optimization run once (a few seconds) with a few of its executions
filmed again, one frame each above the hole and at the end.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from ..bench.optimizers import box_plot
from ..cell.pybullet.camera import snapshot
from ..errors import TaskTuneError
from ..forces.pictures import heat_maps
from ..judge.state import Failure
from ..optim.presets import DEMO_SCENARIO, demo_plan
from ..optim.run import best_record
from ..optim.session import optimize
from ..rl.plot import plot_training
from ..spec.loader import load_task
from ..task.execution import Executor
from ..task.stills import film_stills
from . import paper

GIF_SIZE = (160, 120)  # pixels of a GIF frame's picture (a caption band goes under it)
GIF_FRAMES = 4  # executions shown: the first, the best and evenly spaced ones in between


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def learning_curve(run_dir: Path, out: Path) -> Path:
    """Figures 5-12 for one model: plot_training from its logs; its learning.png where it has no logs."""
    try:
        return plot_training(run_dir, out)
    except (TaskTuneError, OSError, KeyError, ValueError):
        if (run_dir / "learning.png").is_file():
            shutil.copyfile(run_dir / "learning.png", out)
            return out
        raise


def benchmark_plot(bench: dict, out: Path) -> Path:
    box_plot(bench["rows"], bench["entries"], bench["budget"], out, bench["task"])
    return out


def figure3(out: Path) -> dict:
    """Three stills of a peg-in-hole execution from the task's camera: initial state, grasp, insertion."""
    return film_stills(load_task("peg-in-hole"), out, ["close", "insert"], paper.FIGURE3_LABELS)


def figure4(out: Path) -> dict:
    """The assembly's parts before and after each action (programmed defaults): Figure 4's final configuration."""
    return film_stills(load_task("assembly"), out, labels=paper.FIGURE4_LABELS)


class _FrameCamera:
    """The scene at the end of `after` skills and at the end of the execution (small, for GIF frames)."""

    def __init__(self, spec, after: list[str]):
        self.spec, self.after, self.stills, self._cell = spec, list(after), [], None

    def attach(self, cell) -> None:
        self._cell = cell

    def skill_ended(self, skill: str) -> None:
        if skill in self.after:
            self.stills.append((skill, snapshot(self._cell, self.spec)))

    def detach(self, cell) -> None:
        self.stills.append(("end", snapshot(cell, self.spec)))
        self._cell = None


def _outcome(trial) -> str:
    if trial.success:
        return "success"
    if trial.failure:
        failure = Failure.parse(trial.failure)
        return failure.reason.split(":")[0].strip() if failure.reason else failure.skill
    return "inserted, not judged a success" if trial.inserted else "not inserted"


def _captioned(image: np.ndarray, lines: list[str]):
    """One GIF frame: the picture with its caption under it, drawn with matplotlib."""
    from PIL import Image

    plt = _pyplot()
    w, h = image.shape[1], image.shape[0]
    band = 28
    fig = plt.figure(figsize=(w / 100, (h + band) / 100), dpi=100)
    ax = fig.add_axes((0, band / (h + band), 1, h / (h + band)))
    ax.imshow(image)
    ax.axis("off")
    for k, line in enumerate(lines):
        fig.text(0.03, (band - 4 - 12 * k) / (h + band), line, fontsize=6.5, va="top", family="DejaVu Sans")
    fig.canvas.draw()
    frame = np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy()
    plt.close(fig)
    return Image.fromarray(frame)


def demo_gif(out: Path) -> dict:
    """One optimization of the default demo (tasktune demo: BOBYQA by stages on DEMO_SCENARIO), from
    its first execution to its best: a few executions filmed again, two captioned frames each
    (the peg held above the hole, and the end state)."""
    task = load_task("peg-in-hole")
    summary = optimize(demo_plan(task), task)
    records = summary.records
    best = best_record(records)
    chosen = sorted({round(float(i)) for i in np.linspace(1, best.index, min(GIF_FRAMES, best.index))})
    hole = task.spec.objects["hole"].position  # the frames show the peg at the hole, close up
    camera_spec = task.spec.camera.model_copy(update={"width": GIF_SIZE[0], "height": GIF_SIZE[1], "distance": 0.42,
                                                      "target": (hole[0], hole[1], 0.09), "pitch": -25.0})
    frames, shown = [], []
    with Executor(task) as executor:
        for index in chosen:
            record = records[index - 1]
            camera = _FrameCamera(camera_spec, after=["move_above_hole"])
            executor.execute(record.params, DEMO_SCENARIO.localization(task), camera=camera)
            outcome = _outcome(record.task)
            for moment, image in camera.stills:
                when = "above the hole" if moment == "move_above_hole" else "at the end"
                frames.append(_captioned(image, [f"execution {index}/{summary.executions}, {when}",
                                                 f"reward {record.task.reward:.3f}: {outcome}"]))
            shown.append({"execution": index, "reward": record.task.reward, "outcome": outcome})
    durations = [900] * len(frames)
    durations[-1] = 2500
    out.parent.mkdir(parents=True, exist_ok=True)
    frames[0].save(out, save_all=True, append_images=frames[1:], duration=durations, loop=0, optimize=True)
    return {"path": out, "executions": summary.executions, "executions_to_success": summary.executions_to_success,
            "best_reward": best.task.reward, "shown": shown, "size_kb": out.stat().st_size / 1024}


def heat_map(path: Path, out: Path) -> tuple[Path, dict]:
    """A recording's heat maps (peak forces and outcome over its grid): its PNG where one lies beside
    it and is newer, else drawn by tasktune.forces.pictures.heat_maps."""
    beside = path.with_suffix(".png")
    if beside.is_file() and beside.stat().st_mtime >= path.stat().st_mtime:
        shutil.copyfile(beside, out)
        return out, {}
    return heat_maps(path, out)
