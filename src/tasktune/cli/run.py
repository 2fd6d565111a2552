"""`tasktune run` (one execution, watched or not) and `tasktune cells` (the backends)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from .options import (Cell, CellFile, Judge, JsonOut, Robot, TASK_HELP, TaskOverrides, VISION_HELP, cell_choice,
                      print_json, show, vision_choice)


def run(
    task: str = typer.Argument(..., help=TASK_HELP),
    set_: TaskOverrides = [],
    vision_error: list[str] = typer.Option([], "--vision-error", help=VISION_HELP),
    seed: int = typer.Option(0, "--seed", min=0, help="Seed of a sampled vision error."),
    json_out: JsonOut = False,
    forces: bool = typer.Option(False, "--forces", help="With --json, include the force/torque histories."),
    gui: bool = typer.Option(False, "--gui", help="Watch in the PyBullet GUI."),
    video: Optional[Path] = typer.Option(None, "--video", help="Write an animated GIF of the execution."),
    stills: Optional[Path] = typer.Option(None, "--stills", help="Write stills of the execution side by side (PNG)."),
    after: list[str] = typer.Option([], "--after", help="With --stills, a skill after which a still is taken "
                                    "(repeatable; default: the end of every action)."),
    cell: Cell = "pybullet",
    cell_file: CellFile = None,
    robot: Robot = None,
    judge: Judge = None,
    dry_run: bool = typer.Option(False, "--dry-run", help="Print the motions an execution would command, moving nothing."),
) -> None:
    """Execute a task once and report what happened."""
    from ..spec.loader import load_task
    from ..spec.scenario import resolve_scenario
    from ..task.stills import execute_filmed, rehearse
    from .present import console, result_table

    definition = load_task(task, set_)
    vision = resolve_scenario(definition, vision_choice(vision_error or ["none"], definition), "none",
                              seed).localization(definition)
    choice = cell_choice(cell, cell_file, robot, judge, dry_run)
    if dry_run:
        return show({"commands": rehearse(definition, vision, choice)}, json_out, lambda r: "\n".join(r["commands"]))
    result = execute_filmed(definition, vision, video, stills, after, gui, choice)
    if json_out:
        print_json(result.to_dict(include_forces=forces))
        return
    console().print(result_table(f"{definition.name}: one execution", result))
    for kind, path in (("video", video), ("stills", stills)):
        if path:
            console().print(f"{kind}: {path}")


def cells() -> None:
    """List the cell backends (plugins included): NAME, then what it is."""
    from ..cell import registry

    for name in registry.names():
        typer.echo(f"{name}\t{registry.describe(name)}")
