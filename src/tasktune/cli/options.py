"""What several commands parse the same way: task and override help, vision and programming errors, the
per-action models, output paths checked before a long run starts, and how a result is printed."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer

from ..errors import TaskTuneError

TASK_HELP = "A built-in task name (peg-in-hole, peg-in-hole-search, peg-grasp, assembly) or a path to a task file."
SET_HELP = "Override a parameter (grasp.x=0.004) or a task-file field (objects.hole.radius=0.031)."
VISION_HELP = ("Detected minus true position, X,Y in metres (the task's vision object) or NAME=X,Y (repeat it for "
               "several objects); 'sample' or 'none'.")
CELL_HELP = "The cell backend (see `tasktune cells`)."


def print_json(data: dict) -> None:
    typer.echo(json.dumps(data))


def show(report: dict, json_out: bool, render) -> None:
    """A command's result: one JSON object, or what `render(report)` gives on the console."""
    from .present import console

    if json_out:
        print_json(report)
    else:
        console().print(render(report))


def publish_report(report: dict, out: Path, json_out: bool) -> None:
    """A benchmark's report: written to `out` as JSON, printed as JSON or as its Markdown table."""
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=2))
    show(report, json_out, lambda r: r["markdown"])


def _blocking_file(path: Path, itself: bool) -> Path | None:
    """The existing file that keeps `path` from being written (a file where a directory must be)."""
    for part in ([path] if itself else []) + list(path.parents):
        if part.exists() and not part.is_dir():
            return part
    return None


def output_directory(path: Optional[Path]) -> Optional[Path]:
    """An --out directory: checked before anything runs, so a long run cannot fail at its end."""
    if path is not None and (blocking := _blocking_file(path, itself=True)) is not None:
        raise typer.BadParameter(f"{blocking} is a file, not a directory")
    return path


def output_file(path: Optional[Path]) -> Optional[Path]:
    """An --out file: its directory must be one (or creatable)."""
    if path is not None and (blocking := _blocking_file(path, itself=False)) is not None:
        raise typer.BadParameter(f"{blocking} is a file, not a directory")
    if path is not None and path.is_dir():
        raise typer.BadParameter(f"{path} is a directory, not a file")
    return path


def cell_name(name: str) -> str:
    """--cell: a registered backend, or one line naming the known ones."""
    from ..cell.registry import check

    return check(name)


def parse_pair(text: str, option: str) -> tuple[float, float]:
    parts = text.split(",")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        values = ()
    if len(values) != 2 or not all(np.isfinite(values)):
        raise TaskTuneError(f"{option}: expected X,Y in metres, got '{text}'")
    return values  # type: ignore[return-value]


def vision_choice(items: list[str], definition) -> str | dict:
    """--vision-error values: 'sample', 'none', or errors given as X,Y (the vision object's) and NAME=X,Y."""
    if len(items) == 1 and items[0] in ("sample", "none"):
        return items[0]
    errors: dict = {}
    objects = definition.spec.objects
    for item in items:
        if item in ("sample", "none"):
            raise TaskTuneError(f"--vision-error: '{item}' cannot be combined with given errors")
        name, sep, pair = item.rpartition("=")
        if sep and name not in objects:
            raise TaskTuneError(f"--vision-error: unknown object '{name}' (known: {', '.join(objects)})")
        key = name if sep else None  # None: the task's vision object (spec.scenario.localization)
        if key in errors:
            raise TaskTuneError(f"--vision-error: {name or 'the vision object'} is given twice")
        errors[key] = parse_pair(pair, "--vision-error")
    return errors


def programming_error(text: str, space) -> str | dict:
    if text in ("sample", "none"):
        return text
    errors = {}
    for item in filter(None, (p.strip() for p in text.split(","))):
        name, sep, value = item.partition("=")
        if not sep:
            raise TaskTuneError(f"--programming-error: expected NAME=VALUE[,NAME=VALUE...], got '{item}'")
        if name not in space:
            raise TaskTuneError(f"--programming-error: unknown parameter '{name}' (known: {', '.join(space.names)})")
        try:
            errors[name] = float(value)
        except ValueError:
            raise TaskTuneError(f"--programming-error: {name}: expected a number, got '{value}'") from None
        if not np.isfinite(errors[name]):
            raise TaskTuneError(f"--programming-error: {name}: expected a finite number, got '{value}'")
    return errors


def action_models(items: list[str], definition, option: str) -> dict[str, str]:
    """ACTION=DIR pairs (comma-separated, repeatable) -> {action: model directory}, validated."""
    models = {}
    for item in items:
        for part in filter(None, (p.strip() for p in item.split(","))):
            action, sep, directory = part.partition("=")
            if not sep or not directory:
                raise TaskTuneError(f"{option}: expected ACTION=DIR, got '{part}'")
            if action not in [a.name for a in definition.spec.actions]:
                known = ", ".join(a.name for a in definition.spec.actions)
                raise TaskTuneError(f"{option}: unknown action '{action}' in {definition.name} (actions: {known})")
            models[action] = directory
    return models


def choice(value: str, allowed: tuple[str, ...], option: str) -> str:
    if value not in allowed:
        raise TaskTuneError(f"{option}: expected {' or '.join(repr(a) for a in allowed)}, got '{value}'")
    return value


# Options several commands share, declared once (`name: Alias = default`).
JsonOut = Annotated[bool, typer.Option("--json", help="Print one JSON object.")]
Cell = Annotated[str, typer.Option("--cell", callback=cell_name, help=CELL_HELP)]
TaskOverrides = Annotated[list[str], typer.Option("--set", help=SET_HELP)]
Ray = Annotated[bool, typer.Option("--ray", help="Execute on Ray (local, or RAY_ADDRESS).")]
def ray_address(address: Optional[str]) -> Optional[str]:
    """--ray-address: its form is checked at once, before a file is read or written."""
    from ..optim.pools import address_problem

    if address is not None and (problem := address_problem(address)) is not None:
        raise typer.BadParameter(problem)
    return address


RayAddress = Annotated[Optional[str], typer.Option("--ray-address", callback=ray_address,
                                                    help="Join this Ray cluster.")]
CellFile = Annotated[Optional[Path], typer.Option("--cell-file", help="A Franka cell's file (YAML): the robot's "
                                                  "address, the task frame, the workspace, dynamics, force limit, sources.")]
Robot = Annotated[Optional[str], typer.Option("--robot", help="The robot's address (overrides the cell file's).")]
Judge = Annotated[Optional[str], typer.Option("--judge", help="'truth' (a simulator's ground truth) or 'observable' "
                                              "(what a cell senses); default: truth on a simulator, observable on a robot.")]


def cell_choice(cell: str, cell_file: Optional[Path] = None, robot: Optional[str] = None, judge: Optional[str] = None,
                dry_run: bool = False):
    """The cell every execution goes to, its options and its judge, checked before anything runs."""
    from ..cell.registry import CellChoice
    from ..judge.state import JUDGES

    if judge is not None and judge not in JUDGES:
        raise typer.BadParameter(f"expected one of {', '.join(JUDGES)}, got '{judge}'", param_hint="--judge")
    if cell == "pybullet" and (cell_file or robot or dry_run):
        raise typer.BadParameter("only with a Franka cell (--cell franka or franka-sim)",
                                 param_hint="--cell-file" if cell_file else "--robot" if robot else "--dry-run")
    options = {"cell_file": str(cell_file) if cell_file else None, "robot": robot, "dry_run": dry_run}
    return CellChoice.of(cell, judge, **options)
