"""The PNG an optimization run leaves: reward per execution, coloured by outcome, and the best so far."""

from __future__ import annotations

from pathlib import Path

from .run import Record


def reward_plot(records: list[Record], path: Path, title: str) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    x = np.array([r.index for r in records])
    reward = np.array([r.task.reward for r in records])
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(x, np.maximum.accumulate(reward), color="black", lw=1.5, label="best so far")
    groups = [("inserted", "tab:green", lambda r: r.task.inserted),
              ("grasped", "tab:blue", lambda r: r.task.grasped and not r.task.inserted),
              ("collided", "tab:orange", lambda r: r.task.collided and not r.task.grasped),
              ("missed", "tab:red", lambda r: not (r.task.grasped or r.task.collided))]
    for label, color, member in groups:
        mask = np.array([member(r) for r in records], dtype=bool)
        if mask.any():
            ax.scatter(x[mask], reward[mask], s=14, color=color, label=label, zorder=3)
    for level in (-0.3, 0.3):
        ax.axhline(level, color="grey", lw=0.5, ls=":")
    ax.set_xlabel("execution")
    ax.set_ylabel("reward (eq. 6)")
    ax.set_ylim(-1.05, 1.05)
    ax.set_title(title)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
