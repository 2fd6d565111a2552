"""`make demo`: the built-in peg-in-hole with a programming error and a vision error, then corrected."""

from __future__ import annotations

from rich.console import Console

from .execution import Executor
from .scenario import Scenario
from .task.loader import load_task

DEMO_SCENARIO = Scenario(
    vision_error=(0.004, -0.003),
    programming_error={"grasp.x": 0.006, "grasp.z": -0.004, "insert.x": 0.003, "insert.z": 0.01},
)


def run_demo(console: Console) -> None:
    from .cli import result_table

    task = load_task("peg-in-hole")
    scenario = DEMO_SCENARIO
    programmed = scenario.programmed_parameters(task.space)
    # The correct parameters: grasp the true peg centre (undo the vision error), insert with no offset.
    corrected = task.space.defaults
    corrected["grasp.x"] -= scenario.vision_error[0]
    corrected["grasp.y"] -= scenario.vision_error[1]
    with Executor(task) as executor:
        first = executor.execute(programmed, scenario.vision_error)
        second = executor.execute(corrected, scenario.vision_error)
    console.print(result_table("programmed parameters (programming error + vision error)", first))
    console.print(result_table("corrected parameters (same vision error)", second))
