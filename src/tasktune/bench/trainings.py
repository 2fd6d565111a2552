"""The trainings a benchmark needs (ablations, seeds), run in parallel worker processes: each resumes from its
checkpoints, and a finished one is read, not redone, so an interrupted benchmark goes on where it stopped."""

from __future__ import annotations

import json
from concurrent.futures import as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator

import numpy as np

from ..optim.pools import processes
from ..optim.progress import progress_bar
from ..rl.train import train


@dataclass(frozen=True)
class Training:
    model: str
    directory: Path
    steps: int
    seed: int
    overrides: dict[str, Any] | None = None


def finished(directory: Path, steps: int) -> bool:
    summary = directory / "training_summary.json"
    return summary.is_file() and json.loads(summary.read_text()).get("timesteps", 0) >= steps


def _train(model: str, directory: str, steps: int, seed: int, overrides: dict[str, Any] | None) -> None:
    """One training, in a worker process (no progress bar of its own: the benchmark shows one)."""
    train(model, Path(directory), steps=steps, seed=seed, progress=False, overrides=overrides)


def in_workers(label: str, function, calls: list[tuple], workers: int, progress: bool) -> list[Any]:
    """`function(*call)` for every call, `workers` processes at once, under one progress bar; the results in
    the calls' order."""
    results = dict(each_done(label, function, calls, workers, progress))
    return [results[k] for k in range(len(calls))]


def each_done(label: str, function, calls: list[tuple], workers: int, progress: bool) -> Iterator[tuple[int, Any]]:
    """(index, result) of `function(*call)` for every call, as each finishes, `workers` processes at once
    under one progress bar: a caller can keep a result the moment it exists, so an interruption loses only
    what was still running."""
    pool = processes(workers)
    try:
        futures = {pool.submit(function, *call): k for k, call in enumerate(calls)}
        with progress_bar(enabled=progress) as bar:
            job = bar.add_task(label, total=len(calls))
            for future in as_completed(futures):
                bar.advance(job)
                yield futures[future], future.result()
    finally:
        pool.close()


def train_missing(trainings: list[Training], workers: int, progress: bool) -> None:
    """Every training not yet finished, `workers` at once."""
    todo = [t for t in trainings if not finished(t.directory, t.steps)]
    in_workers(f"trainings ({len(trainings) - len(todo)} of {len(trainings)} already done)", _train,
               [(t.model, str(t.directory), t.steps, t.seed, t.overrides) for t in todo], workers, progress)


def curve(directory: Path, steps: int) -> tuple[list[int], list[float]]:
    """A training's evaluations up to `steps` (a longer training is cut there): the steps and the
    success rate at each."""
    data = np.load(directory / "evaluations.npz")
    kept = data["timesteps"] <= steps
    return [int(s) for s in data["timesteps"][kept]], [float(r) for r in data["successes"][kept].mean(axis=1)]


def plot_curves(panels: list[tuple[str, list[tuple[str, list[int], list[list[float]]]]]], path: Path) -> None:
    """Learning curves, a panel each (title, curves): per curve (label, steps, success per seed), the median
    over seeds drawn and their range shaded."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.4), squeeze=False)
    for ax, (title, curves) in zip(axes[0], panels):
        for label, steps, success in curves:
            success = 100 * np.array([s[:len(steps)] for s in success])
            ax.plot(steps, np.median(success, axis=0), marker="o", markersize=3, label=label)
            ax.fill_between(steps, success.min(axis=0), success.max(axis=0), alpha=0.15)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("learning steps")
        ax.set_ylabel("success, %")
        ax.set_ylim(-3, 103)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
