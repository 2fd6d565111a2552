"""Running an optimization, the one way every command, benchmark, figure and probe runs one: its
evaluator, its log and live progress; and as a user runs it, its run directory and the files it
leaves behind (runlog.jsonl, reward.png, summary.json)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from .. import paths
from ..cell.registry import CellChoice
from ..errors import TaskTuneError
from ..spec.loader import TaskDefinition, load_task
from ..spec.scenario import resolve_scenario
from .evaluators import Evaluator, make_evaluator
from .plan import parse_entry, plan
from .plot import reward_plot
from .progress import LiveProgress
from .run import Optimization, RunSpec, RunSummary
from .runlog import RunLog


def new_run(spec: RunSpec, out: Path | None) -> tuple[RunLog, TaskDefinition]:
    """A fresh run directory for `spec` (default runs/<task>-<optimizer>-s<seed>); an existing log is
    never overwritten."""
    definition = spec.load()
    spec.task_hash = definition.content_hash
    run_dir = out or paths.run_dir(definition.name, spec.label, spec.seed)
    log = RunLog(run_dir)
    if log.exists():
        raise TaskTuneError(f"{log.path} exists: continue it with --resume {run_dir}, or choose --out")
    return log, definition


def reopen_run(directory: Path, budget: int | None = None) -> tuple[RunSpec, RunLog, TaskDefinition]:
    """The run logged in `directory`, its budget raised to `budget` if given."""
    log = RunLog(directory)
    header, _ = log.read()
    try:
        spec = RunSpec.from_dict(header)
    except (TypeError, KeyError, ValueError) as exc:
        raise TaskTuneError(f"{log.path}: the header line is not a tasktune run ({exc})") from None
    if not spec.phases:
        raise TaskTuneError(f"{log.path}: the header line names no optimizer")
    if budget is not None:
        spec.budget = max(spec.budget, budget)
    return spec, log, spec.load()


def optimize(spec: RunSpec, definition: TaskDefinition, evaluator: Evaluator | None = None, *,
             log: RunLog | None = None, resume: bool = False, workers: int = 1, ray: bool = False,
             ray_address: str | None = None, progress: bool = False, label: str | None = None) -> RunSummary:
    """Run (or resume, from its log) one optimization. The evaluator is made for the workers unless one is
    given (a benchmark's worker process keeps one cell for all its processes) and closed if made here."""
    own = evaluator is None
    evaluator = evaluator or make_evaluator(definition, workers, ray, ray_address, cell=spec.cell_choice)
    try:
        with LiveProgress(spec.budget, label or f"{spec.label} on {definition.name}", enabled=progress) as bar:
            run = Optimization(spec, evaluator, log, bar, task=definition)
            return run.resume() if resume else run.run()
    finally:
        if own:
            evaluator.close()


def run_optimization(spec: RunSpec, log: RunLog, definition: TaskDefinition, *, resume: bool = False,
                     workers: int = 1, ray: bool = False, ray_address: str | None = None,
                     progress: bool = True) -> dict[str, Any]:
    """Run (or resume) to the end; returns the summary written to summary.json."""
    summary = optimize(spec, definition, log=log, resume=resume, workers=workers, ray=ray, ray_address=ray_address,
                       progress=progress)
    plot = reward_plot(summary.records, log.directory / "reward.png", f"{spec.label} on {definition.name}")
    report = summary.as_dict() | {"task": definition.name, "run_dir": str(log.directory), "plot": str(plot)}
    (log.directory / "summary.json").write_text(json.dumps(report, indent=2))
    return report


def optimize_task(task: str, entry: str, *, seed: int = 0, budget: int | None = None, vision="sample",
                  programming="sample", until: str = "success", overrides=(), out: Path | None = None,
                  action_models: dict[str, str] | None = None, cell: "str | CellChoice" = "pybullet", workers: int = 1,
                  ray: bool = False, ray_address: str | None = None, progress: bool = True) -> dict[str, Any]:
    """`tasktune optimize`: plan the run (`entry` in the planner's grammar; the scenario each error drawn
    with the seed, absent or given), give it a fresh run directory, run it to the end."""
    definition = load_task(task, overrides)
    scenario = resolve_scenario(definition, vision, programming, seed)
    spec = plan(definition, task, parse_entry(entry, default_mode=None,
                                              model_flag="--model DIR (train one with `tasktune train position`)"),
                scenario, seed, budget, until, overrides, action_models, cell)
    log, definition = new_run(spec, out)
    return run_optimization(spec, log, definition, workers=workers, ray=ray, ray_address=ray_address,
                            progress=progress)


def resume_run(directory: Path, budget: int | None = None, *, workers: int = 1, ray: bool = False,
               ray_address: str | None = None, progress: bool = True) -> dict[str, Any]:
    """`tasktune optimize --resume`: the logged run continued (its budget raised to `budget`), on any workers."""
    spec, log, definition = reopen_run(directory, budget)
    return run_optimization(spec, log, definition, resume=True, workers=workers, ray=ray, ray_address=ray_address,
                            progress=progress)
