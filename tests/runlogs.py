"""The determinism tests' plans and run logs: every kind of optimizer, each run on the real cell with
the same scenario, its log as written to disk. One module, so that a serial log made once serves the
process pool's test and the Ray cluster's (run in a subprocess of its own)."""

from tasktune.optim.run import Optimization, Phase, RunSpec
from tasktune.optim.runlog import RunLog
from tasktune.spec.scenario import Scenario

# (optimizer, mode, batch): every kind of optimizer at its natural batch, and the batch methods with 2 at once
OPTIMIZERS = [("hill-climb", "joint", None), ("random", "joint", None), ("cma", "joint", None),
              ("tpe", "stages", None), ("gp", "stages", None), ("bobyqa", "stages", None),
              ("hill-climb-batch", "joint", 2), ("cma", "joint", 2), ("tpe", "stages", 2)]
TIMING = ("elapsed_s", "wall_time_s")  # when an execution ran and how long it took: not part of a result


def name(o) -> str:
    return f"{o[0]}-{o[1]}-batch{o[2] or 'natural'}"


def spec(optimizer, mode, batch, task="peg-in-hole", budget=14):
    scenario = Scenario((0.002, -0.001), {"grasp.x": 0.004, "insert.x": 0.006, "grasp.y": -0.003}).as_dict()
    return RunSpec(task=task, phases=[Phase(optimizer, mode)], seed=3, budget=budget, until="budget",
                   scenario=scenario, batch=batch)


def without_timing(entry):
    if isinstance(entry, dict):
        return {k: without_timing(v) for k, v in entry.items() if k not in TIMING}
    return entry


def logged(directory) -> list:
    """The run log as written to disk (header and every execution), timing left out."""
    header, entries = RunLog(directory).read()
    return [without_timing(header)] + [without_timing(e) for e in entries]


def run_log(evaluator, definition, directory, *args, **kwargs) -> list:
    log = RunLog(directory)
    Optimization(spec(*args, **kwargs), evaluator, log, task=definition).run()
    return logged(directory)


def every_log(evaluator, definition, root) -> dict[str, list]:
    """Every plan's run log on `evaluator`, by plan name."""
    return {name(o): run_log(evaluator, definition, root / name(o), *o) for o in OPTIMIZERS}
