"""`tasktune optimize`, `tasktune optimizers` and `tasktune demo`."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from .options import (CELL_HELP, SET_HELP, TASK_HELP, VISION_HELP, action_models, cell_name, output_directory,
                      print_json, programming_error, vision_choice)

WARM_HELP = "A trained model proposes the first executions, then the optimizer goes on from the best of them."


def optimize(
    task: str = typer.Argument("peg-in-hole", help=TASK_HELP),
    optimizer: str = typer.Option("bobyqa", "--optimizer", "-o", help="Optimizer (see `tasktune optimizers`)."),
    seed: int = typer.Option(0, "--seed", min=0, help="Seeds the optimizer and a sampled scenario."),
    budget: Optional[int] = typer.Option(None, "--budget", min=1,
                                         help="Maximum number of executions (default 500; with --resume, a raise)."),
    vision_error: list[str] = typer.Option(["sample"], "--vision-error", help=VISION_HELP),
    programming_error_: str = typer.Option(
        "sample", "--programming-error", help="NAME=VALUE,... added to the defaults, 'sample' or 'none'."),
    until: str = typer.Option("success", "--until", help="'success': stop at the first full success; 'budget'."),
    mode: Optional[str] = typer.Option(
        None, "--mode", help="'joint': all parameters at once; 'actions': action by action; 'stages': "
        "each action stage by stage (pick until held as the fit allows, then place). Default: the "
        "optimizer's (stages)."),
    batch: Optional[int] = typer.Option(None, "--batch", min=1, help="Candidates per ask, the run's plan (default: "
                                        "the optimizer's: a CMA-ES generation, one for the others)."),
    workers: int = typer.Option(1, "--workers", min=1, help="Executions at once, on a local process pool (or on Ray): "
                                "speed only, the same result whatever it is."),
    ray: bool = typer.Option(False, "--ray", help="Evaluate on Ray (local, or RAY_ADDRESS)."),
    ray_address: Optional[str] = typer.Option(None, "--ray-address", help="Join this Ray cluster."),
    set_: list[str] = typer.Option([], "--set", help=SET_HELP),
    out: Optional[Path] = typer.Option(None, "--out", callback=output_directory,
                                       help="Run directory (default runs/<task>-<optimizer>-s<seed>)."),
    resume: Optional[Path] = typer.Option(None, "--resume", help="Continue the run in this directory."),
    model: Optional[Path] = typer.Option(None, "--model", help="A trained model's directory (for -o rl)."),
    warm_start: Optional[Path] = typer.Option(None, "--warm-start", help=WARM_HELP),
    action_model: list[str] = typer.Option(
        [], "--action-model", help="ACTION=DIR: that action's own model (an insertion model) proposes the first "
        "executions of its place stage (repeatable; with --mode actions or stages)."),
    cell: str = typer.Option("pybullet", "--cell", callback=cell_name, help=CELL_HELP),
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Find parameters that make the task succeed, from a programming error and a vision error."""
    from ..optim import session
    from ..optim.plan import option_entry
    from ..spec.loader import load_task
    from .present import console, optimization_table

    speed = dict(workers=workers, ray=ray, ray_address=ray_address, progress=not json_out)
    if resume is not None:
        report = session.resume_run(resume, budget, **speed)
    else:
        entry = option_entry(optimizer, mode, model and str(model), warm_start and str(warm_start), batch)
        definition = load_task(task, set_)
        _note_the_plan(optimizer, workers, batch)
        report = session.optimize_task(
            task, entry, seed=seed, budget=budget, vision=vision_choice(vision_error, definition),
            programming=programming_error(programming_error_, definition.space), until=until, overrides=list(set_),
            out=out, action_models=action_models(action_model, definition, "--action-model"), cell=cell, **speed)
    if json_out:
        print_json(report)
    else:
        console().print(optimization_table(report, report["task"]))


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
