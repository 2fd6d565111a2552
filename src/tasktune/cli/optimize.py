"""`tasktune optimize`, `tasktune optimizers` and `tasktune demo`."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from .options import (Cell, CellFile, Judge, JsonOut, Ray, RayAddress, Robot, TASK_HELP, TaskOverrides, VISION_HELP,
                      action_models, cell_choice, output_directory, programming_error, show, vision_choice)

WARM_HELP = "A trained model proposes the first executions, then the optimizer goes on from the best of them."
PROGRAMMING_HELP = "NAME=VALUE,... added to the defaults, 'sample' or 'none'."
OUT_HELP = "Run directory (default runs/<task>-<optimizer>-s<seed>)."
BUDGET_HELP = "Maximum number of executions (default 500; with --resume, a raise)."
MODE_HELP = ("'joint': all parameters at once; 'actions': action by action; 'stages': each action stage by stage "
             "(pick until held as the fit allows, then place). Default: the optimizer's (stages).")
BATCH_HELP = "Candidates per ask, the run's plan (default: the optimizer's: a CMA-ES generation, one for the others)."
WORKERS_HELP = "Executions at once, on a local process pool (or on Ray): speed only, the same result whatever it is."
ACTION_MODEL_HELP = ("ACTION=DIR: that action's own model (an insertion model) proposes the first executions of its "
                     "place stage (repeatable; with --mode actions or stages); ACTION=nearest@MODEL reads that "
                     "force model's recording instead.")


def optimize(
    task: str = typer.Argument("peg-in-hole", help=TASK_HELP),
    optimizer: str = typer.Option("bobyqa", "--optimizer", "-o", help="Optimizer (see `tasktune optimizers`)."),
    seed: int = typer.Option(0, "--seed", min=0, help="Seeds the optimizer and a sampled scenario."),
    budget: Optional[int] = typer.Option(None, "--budget", min=1, help=BUDGET_HELP),
    vision_error: list[str] = typer.Option(["sample"], "--vision-error", help=VISION_HELP),
    programming_error_: str = typer.Option("sample", "--programming-error", help=PROGRAMMING_HELP),
    until: str = typer.Option("success", "--until", help="'success': stop at the first full success; 'budget'."),
    mode: Optional[str] = typer.Option(None, "--mode", help=MODE_HELP),
    batch: Optional[int] = typer.Option(None, "--batch", min=1, help=BATCH_HELP),
    workers: int = typer.Option(1, "--workers", min=1, help=WORKERS_HELP),
    ray: Ray = False, ray_address: RayAddress = None,
    set_: TaskOverrides = [],
    out: Optional[Path] = typer.Option(None, "--out", callback=output_directory, help=OUT_HELP),
    resume: Optional[Path] = typer.Option(None, "--resume", help="Continue the run in this directory."),
    model: Optional[Path] = typer.Option(None, "--model", help="A trained model's directory (for -o rl), or a force "
                                         "model's name (for -o nearest: its recordings are read)."),
    warm_start: Optional[Path] = typer.Option(None, "--warm-start", help=WARM_HELP),
    action_model: list[str] = typer.Option([], "--action-model", help=ACTION_MODEL_HELP),
    cell: Cell = "pybullet",
    cell_file: CellFile = None, robot: Robot = None,
    judge: Judge = None, json_out: JsonOut = False,
) -> None:
    """Find parameters that make the task succeed, from a programming error and a vision error."""
    from ..optim import plan, session
    from ..spec.loader import load_task
    from .present import optimization_table

    speed = dict(workers=workers, ray=ray, ray_address=ray_address, progress=not json_out)
    if resume is not None:
        report = session.resume_run(resume, budget, **speed)
    else:
        entry = plan.option_entry(optimizer, mode, model and str(model), warm_start and str(warm_start), batch)
        definition = load_task(task, set_)
        _note_the_plan(optimizer, workers, batch)
        report = session.optimize_task(
            task, entry, seed=seed, budget=budget, vision=vision_choice(vision_error, definition),
            programming=programming_error(programming_error_, definition.space), until=until, overrides=list(set_),
            out=out, action_models=action_models(action_model, definition, "--action-model"),
            cell=cell_choice(cell, cell_file, robot, judge), **speed)
    show(report, json_out, lambda r: optimization_table(r, r["task"]))


def _note_the_plan(optimizer: str, workers: int, batch: int | None) -> None:
    """More workers than the plan has candidates at once: say so, they only decide the speed."""
    from ..optim import registry

    if workers > 1 and not batch and registry.parallel_kind(optimizer) == "sequential":
        typer.echo(f"note: {optimizer} is sequential (each proposal needs the last result): it runs one "
                   f"execution at a time whatever --workers says", err=True)
    elif workers > 1 and not batch and optimizer != "cma" and not registry.feedback_free(optimizer):
        typer.echo(f"note: {optimizer} asks one candidate at a time unless --batch N says otherwise; "
                   "--workers only decides how many run at once, never the result", err=True)


def optimizers() -> None:
    """List the optimizers."""
    from ..optim import registry

    for name in registry.names():
        typer.echo(name)


def demo() -> None:
    """The main job: optimize the built-in peg-in-hole from a programming error and a vision error."""
    from ..optim.presets import DEMO_SCENARIO, run_demo
    from .present import console, demo_lines, result_table

    shown = run_demo()
    console().print(result_table("what the operator programmed (4 mm vision error)", shown["programmed"]))
    console().print(result_table(f"what {shown['optimizer']} found", shown["found"]))
    for line in demo_lines(shown["summary"], DEMO_SCENARIO):
        console().print(line)
