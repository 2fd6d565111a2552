"""Figures 5-6 of the paper from a training run: success rate, episode length and reward
against learning steps (training rollouts, and the periodic deterministic evaluations)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from ..errors import TaskTuneError


def read_progress(run_dir: Path) -> dict[str, np.ndarray]:
    """Training-rollout statistics of every session, in order. A session that was killed logged some
    steps past its last checkpoint; the next session redid them, so they are dropped."""
    starts_path = run_dir / "sessions.json"
    starts = json.loads(starts_path.read_text()) if starts_path.is_file() else []
    rows = []
    paths = sorted((run_dir / "logs").glob("session_*/progress.csv"), key=lambda p: int(p.parent.name[8:]))
    for path in paths:
        session = int(path.parent.name[8:])
        end = starts[session + 1] if session + 1 < len(starts) else np.inf
        with open(path) as f:
            rows += [r for r in csv.DictReader(f)
                     if r.get("time/total_timesteps") and float(r["time/total_timesteps"]) <= end]
    if not rows:
        raise TaskTuneError(f"{run_dir}: no training logs (logs/session_*/progress.csv)")

    def column(name: str) -> np.ndarray:
        return np.array([float(r[name]) if r.get(name) not in (None, "") else np.nan for r in rows])

    return {k: column(v) for k, v in {
        "steps": "time/total_timesteps", "success": "rollout/success_rate",
        "length": "rollout/ep_len_mean", "reward": "rollout/ep_rew_mean"}.items()}


def plot_training(run_dir: Path, out: Path | None = None) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data = read_progress(run_dir)
    evaluations = np.load(run_dir / "evaluations.npz") if (run_dir / "evaluations.npz").is_file() else None
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    panels = [("success", "success rate"), ("length", "episode length (steps)"), ("reward", "episode reward")]
    for ax, (key, label) in zip(axes, panels):
        ax.plot(data["steps"], data[key], lw=1.2, label="training rollouts")
        ax.set_xlabel("learning steps")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    if evaluations is not None:
        t = evaluations["timesteps"]
        axes[0].plot(t, evaluations["successes"].mean(axis=1), "o-", ms=3, label="evaluation")
        axes[1].plot(t, evaluations["ep_lengths"].mean(axis=1), "o-", ms=3, label="evaluation")
    axes[0].set_ylim(-0.05, 1.05)
    axes[0].legend(fontsize=8)
    fig.suptitle(f"{run_dir.name}: learning results")
    fig.tight_layout()
    out = out or run_dir / "learning.png"
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out
