"""Wall time of the force recordings on this machine (the paper: 250, 300 and 1400 minutes)."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from ..forces.recording import record

PAPER_MINUTES = {"grasp": 250, "insertion": 300, "peg-in-hole": 1400}


def run_recording_benchmark(kinds=("grasp", "insertion", "peg-in-hole"), task: str = "peg-in-hole",
                            workers: int = 2, progress: bool = True, overrides: list[str] | None = None) -> dict:
    """Each recording made once into a temporary directory, timed; `overrides` (--set) change the task
    first, a smaller grid for a quick measurement."""
    rows = []
    with tempfile.TemporaryDirectory() as scratch:
        for kind in kinds:
            started = time.perf_counter()
            summary = record(kind, task, Path(scratch) / f"{kind}.h5", workers=workers, progress=progress,
                             overrides=list(overrides or []))
            wall = time.perf_counter() - started
            rows.append({"kind": kind, "points": summary["points"], "workers": workers, "wall_time_s": round(wall, 1),
                         "executions_time_s": summary["simulation_time_s"],
                         "points_per_s": round(summary["points"] / wall, 2), "paper_minutes": PAPER_MINUTES.get(kind)})
    lines = ["| recording | points | wall time on 2 cores | executions (one core) | points per second | paper |",
             "|---|---|---|---|---|---|"]
    lines += [f"| {r['kind']} | {r['points']} | {r['wall_time_s'] / 60:.1f} min | {r['executions_time_s'] / 60:.1f} min | "
              f"{r['points_per_s']:.1f} | {r['paper_minutes']} min |" for r in rows]
    return {"task": task, "recordings": rows, "markdown": "\n".join(lines)}
