"""`make demo`: optimize the built-in peg-in-hole from a programming error and a vision error."""

from __future__ import annotations

import tempfile
from pathlib import Path

from rich.console import Console

from .execution import Executor
from .optim.evaluators import SerialEvaluator
from .optim.report import LiveProgress
from .optim.run import Optimization, Phase, RunSpec
from .present import result_table
from .scenario import Scenario
from .spec.loader import load_task

DEMO_SCENARIO = Scenario(
    vision_error=(0.004, -0.003),
    programming_error={"grasp.x": 0.008, "grasp.y": 0.006, "grasp.z": -0.006, "insert.x": -0.006,
                       "insert.y": 0.007, "insert.z": 0.012},
)


def run_demo(console: Console, optimizer: str = "bobyqa", mode: str = "stages") -> None:
    task = load_task("peg-in-hole")
    scenario = DEMO_SCENARIO
    spec = RunSpec(task="peg-in-hole", phases=[Phase(optimizer, mode)], seed=0, budget=200,
                   scenario=scenario.as_dict())
    with Executor(task) as executor:
        first = executor.execute(scenario.programmed_parameters(task.space), scenario.vision_error)
    console.print(result_table("what the operator programmed (4 mm vision error)", first))
    evaluator = SerialEvaluator(task)
    try:
        with LiveProgress(spec.budget, f"{optimizer} ({mode})") as bar:
            summary = Optimization(spec, evaluator, progress=bar, task=task).run()
    finally:
        evaluator.close()
    with Executor(task) as executor:
        final = executor.execute(summary.best_params, scenario.vision_error)
    console.print(result_table(f"what {optimizer} found", final))
    reached = summary.executions_to_success
    console.print(f"executions to success: {reached if reached else f'not reached in {summary.executions}'} "
                  f"(to centering: {summary.executions_to_centering}), "
                  f"{summary.wall_time_s:.1f} s of optimization")
    path = Path(tempfile.gettempdir()) / "tasktune-demo.gif"
    console.print("watch it: tasktune run peg-in-hole --vision-error 0.004,-0.003 "
                  + " ".join(f"--set {k}={v:.4f}" for k, v in summary.best_params.items()) + f" --video {path}")
