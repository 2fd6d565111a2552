"""`tasktune record`: a grid recording of wrist forces, made or resumed."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from .options import Cell, JsonOut, Ray, RayAddress, TASK_HELP, TaskOverrides, output_file, show


def record(
    kind: Optional[str] = typer.Argument(None, help="The recording: grasp, insertion or peg-in-hole (the task's forces section)."),
    task: str = typer.Option("peg-in-hole", "--task", help=TASK_HELP),
    out: Optional[Path] = typer.Option(None, "--out", callback=output_file,
                                       help="The HDF5 file (default recordings/<task>-<kind>.h5)."),
    resume: Optional[Path] = typer.Option(None, "--resume", help="Continue this interrupted recording."),
    workers: Optional[int] = typer.Option(None, "--workers", min=1, help="Parallel executions: a local process "
                                          "pool (default 1), or Ray actors (default one per CPU of the cluster)."),
    ray: Ray = False,
    ray_address: RayAddress = None,
    set_: TaskOverrides = [],
    cell: Cell = "pybullet",
    json_out: JsonOut = False,
) -> None:
    """Record wrist force histories over a grid of offsets from the correct position (HDF5)."""
    from ..forces.recording import record_task
    from .present import recording_line

    summary = record_task(kind, task, out, resume, workers=workers, ray=ray, ray_address=ray_address,
                          progress=not json_out, overrides=list(set_), cell=cell)
    show(summary, json_out, recording_line)
