"""Named plans: the demo (`make demo`, the report's GIF) optimizes the built-in peg-in-hole from a
fixed programming error and a 4 mm vision error with the default optimizer, stage by stage."""

from __future__ import annotations

from ..spec.loader import TaskDefinition, load_task
from ..spec.scenario import Scenario
from ..task.execution import Executor
from .plan import parse_entry, plan
from .run import RunSpec
from .session import optimize

DEFAULT_OPTIMIZER = "bobyqa"  # the fastest training-free method in `tasktune bench optimizers`
DEMO_SCENARIO = Scenario(
    vision_error=(0.004, -0.003),
    programming_error={"grasp.x": 0.008, "grasp.y": 0.006, "grasp.z": -0.006, "insert.x": -0.006,
                       "insert.y": 0.007, "insert.z": 0.012},
)
DEMO_BUDGET = 200


def demo_plan(task: TaskDefinition, optimizer: str = DEFAULT_OPTIMIZER, mode: str = "stages") -> RunSpec:
    """The demo's run on the built-in peg-in-hole (`task`)."""
    return plan(task, "peg-in-hole", parse_entry(f"{optimizer}:{mode}"), DEMO_SCENARIO, seed=0, budget=DEMO_BUDGET)


def run_demo(optimizer: str = DEFAULT_OPTIMIZER, mode: str = "stages", progress: bool = True) -> dict:
    """`make demo`: the programmed execution, the optimization from it, and an execution of what it found."""
    task = load_task("peg-in-hole")
    spec = demo_plan(task, optimizer, mode)
    with Executor(task) as executor:
        programmed = executor.execute(DEMO_SCENARIO.programmed_parameters(task.space), DEMO_SCENARIO.vision_error)
        summary = optimize(spec, task, progress=progress, label=f"{optimizer} ({mode})")
        found = executor.execute(summary.best_params, DEMO_SCENARIO.vision_error)
    return {"optimizer": optimizer, "programmed": programmed, "summary": summary, "found": found}
