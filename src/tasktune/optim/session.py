"""An optimization as a user runs it: its run directory and log, the evaluator, live progress, and
the files it leaves behind (runlog.jsonl, reward.png, summary.json). The CLI calls this."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ..errors import TaskTuneError
from ..spec.loader import TaskDefinition
from .evaluators import make_evaluator
from .report import LiveProgress, reward_plot
from .run import Optimization, RunSpec
from .runlog import RunLog


def new_run(spec: RunSpec, out: Path | None) -> tuple[RunLog, TaskDefinition]:
    """A fresh run directory for `spec` (default runs/<task>-<optimizer>-s<seed>); an existing log is
    never overwritten."""
    definition = spec.load()
    spec.task_hash = definition.content_hash
    run_dir = out or Path("runs") / f"{definition.name}-{spec.label}-s{spec.seed}"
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


def run_optimization(spec: RunSpec, log: RunLog, definition: TaskDefinition, *, resume: bool = False,
                     workers: int = 1, ray: bool = False, ray_address: str | None = None,
                     progress: bool = True) -> dict[str, Any]:
    """Run (or resume) to the end; returns the summary written to summary.json."""
    evaluator = make_evaluator(definition, workers, ray, ray_address)
    try:
        with LiveProgress(spec.budget, f"{spec.label} on {definition.name}", enabled=progress) as bar:
            run = Optimization(spec, evaluator, log, bar, task=definition)
            summary = run.resume() if resume else run.run()
    finally:
        evaluator.close()
    plot = reward_plot(summary.records, log.directory / "reward.png", f"{spec.label} on {definition.name}")
    report = summary.as_dict() | {"run_dir": str(log.directory), "plot": str(plot)}
    (log.directory / "summary.json").write_text(json.dumps(report, indent=2))
    return report
