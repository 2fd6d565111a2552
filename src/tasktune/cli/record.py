"""`tasktune record`: a grid recording of wrist forces, made or resumed."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from .options import Cell, JsonOut, Ray, RayAddress, TASK_HELP, TaskOverrides, output_directory, output_file, show


def record(
    kind: Optional[str] = typer.Argument(None, help="The recording: grasp, insertion or peg-in-hole (the task's forces "
                                         "section); generic-insertion: the generalist's 12 variants (--out: their directory)."),
    task: str = typer.Option("peg-in-hole", "--task", help=TASK_HELP),
    out: Optional[Path] = typer.Option(None, "--out", help="The HDF5 file (default recordings/<task>-<kind>.h5); "
                                       "for generic-insertion a directory (default: the package's)."),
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

    if kind == GENERIC:
        output_directory(out)  # checked before anything runs
        return _record_generic(task, out, resume, set_, workers, ray, ray_address, cell, json_out)
    summary = record_task(kind, task, output_file(out), resume, workers=workers, ray=ray, ray_address=ray_address,
                          progress=not json_out, overrides=list(set_), cell=cell)
    show(summary, json_out, recording_line)


GENERIC = "generic-insertion"


def _record_generic(task, out, resume, set_, workers, ray, ray_address, cell, json_out) -> None:
    from ..errors import TaskTuneError
    from ..rl.generic_insertion import BASE_TASK, record_variants
    from .present import recording_line

    if task != BASE_TASK or resume is not None or set_:
        raise TaskTuneError(f"record {GENERIC}: its variants are fixed (rl/generic_insertion.py): no --task, --resume "
                            "or --set (an interrupted recording resumes by itself)")
    summary = record_variants(out, workers=workers, ray=ray, ray_address=ray_address, progress=not json_out, cell=cell)
    show(summary, json_out, lambda s: "\n".join(recording_line(r) for r in s["recordings"]))
