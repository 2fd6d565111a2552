"""`tasktune record`: a grid recording of wrist forces, made or resumed."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from .options import Cell, JsonOut, Ray, RayAddress, TASK_HELP, TaskOverrides, output_directory, output_file, show


def record(
    kind: Optional[str] = typer.Argument(None, help="The recording: grasp, insertion or peg-in-hole (the task's forces "
                                         "section); generic-insertion: the generalist's 12 variants; in-hand: the grasp "
                                         "and the insertion at 9 holds of the peg, by the commanded parameters (--out: "
                                         "their directory)."),
    task: str = typer.Option("peg-in-hole", "--task", help=TASK_HELP),
    out: Optional[Path] = typer.Option(None, "--out", help="The HDF5 file (default recordings/<task>-<kind>.h5); "
                                       "for generic-insertion and in-hand a directory (default: the package's)."),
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

    if kind in FAMILIES:
        output_directory(out)  # checked before anything runs
        return _record_family(kind, task, out, resume, set_, workers, ray, ray_address, cell, json_out)
    summary = record_task(kind, task, output_file(out), resume, workers=workers, ray=ray, ray_address=ray_address,
                          progress=not json_out, overrides=list(set_), cell=cell)
    show(summary, json_out, recording_line)


GENERIC = "generic-insertion"
IN_HAND = "in-hand"
FAMILIES = (GENERIC, IN_HAND)


def _record_family(kind, task, out, resume, set_, workers, ray, ray_address, cell, json_out) -> None:
    """A family of recordings (each member a task-file variant): the generalist's, or the in-hand ones."""
    from ..errors import TaskTuneError
    from ..rl.generic_insertion import BASE_TASK, record_variants
    from ..rl.in_hand import record_in_hand
    from .present import recording_line

    generic = kind == GENERIC
    if resume is not None or set_ or (generic and task != BASE_TASK):
        where, refused = ("rl/generic_insertion.py", "--task, --resume") if generic else ("rl/in_hand.py", "--resume")
        raise TaskTuneError(f"record {kind}: its members are fixed ({where}): no {refused} or --set "
                            "(an interrupted recording resumes by itself)")
    options = dict(workers=workers, ray=ray, ray_address=ray_address, progress=not json_out, cell=cell)
    summary = record_variants(out, **options) if generic else record_in_hand(task, out, **options)
    show(summary, json_out, lambda s: "\n".join(recording_line(r) for r in s["recordings"]))
