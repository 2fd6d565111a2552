"""`tasktune bench transfer`: does what was found in PyBullet work in another physics engine, through a
real robot's interface? On seeded scenarios of peg-in-hole (the Table 3 list: a programming error and
a vision error each), in franka-sim (franky-sim's MuJoCo Franka, driven through franky):

- (a) the parameters BOBYQA by stages found in PyBullet, executed once in franka-sim; and the parameters
  it finds when asked for margins (VARIANTS: the pick centred on the peg, the peg seated near the hole's
  axis), executed on the task as shipped. An off-centre pick holds in both engines, but where the peg
  then sits in the hand is each engine's own (pushed across the pads as they meet it, or creeping off
  a pad's edge in MuJoCo), and an insertion that just passed the rim in one engine meets it in the
  other: parameters found at the edge of PyBullet's success region carry over only by chance;
- (b) BOBYQA by stages run in franka-sim directly, with the observable judge: executions and robot time;
- (c) a shipped force model (trained on PyBullet recordings) proposing in franka-sim;
- (d) the same three in PyBullet with the observable judge;

and the robot time of one execution at two dynamics factors. Every finished row is appended to
rows.csv at once and a rerun skips the rows already there, so an interrupted benchmark resumes.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import yaml

from ..cell.registry import CellChoice
from ..optim.evaluators import SerialEvaluator
from ..optim.plan import parse_entry, plan
from ..optim.progress import progress_bar
from ..optim.session import optimize
from ..paths import MODELS, RESULTS
from ..spec.loader import load_task
from ..spec.scenario import scenarios
from ..task.execution import Executor, default_judge
from .intervals import rate_text
from .rows import finished_text

TASK = "peg-in-hole"
COLUMNS = ["part", "cell", "judge", "scenario", "entry", "success", "executions", "executions_to_success",
           "robot_time_to_success_s", "robot_time_s"]
FORCE_MODEL = MODELS / "peg-in-hole-forces"
PICK_TOLERANCE = 0.002  # m: the peg's axis within it of where the fingers closed
CENTER_TOLERANCE = 0.001  # m: the seated peg's axis within it of the hole's, half the 2 mm clearance
# what BOBYQA is asked for in PyBullet: the task as shipped, and with margins (a suffix of the parts'
# and the parameter files' names each); what it finds is executed on the task as shipped
VARIANTS = {"": (), "-centred": (f"actions.0.success.pick_tolerance={PICK_TOLERANCE}",
                                 f"actions.0.success.center_tolerance={CENTER_TOLERANCE}")}


def _row(part: str, cell: CellChoice, scenario: int, entry: str, summary) -> dict:
    to_success, total = summary.robot_time_to_success_s, sum(r.task.robot_time_s for r in summary.records)
    return {"part": part, "cell": cell.name, "judge": cell.judge or default_judge(cell.name), "scenario": scenario,
            "entry": entry, "success": summary.success, "executions": summary.executions,
            "executions_to_success": summary.executions_to_success,
            "robot_time_to_success_s": None if to_success is None else round(to_success, 2),
            "robot_time_s": round(total, 2)}


class Transfer:
    """The benchmark's cells (one evaluator each, kept for every scenario) and its rows file."""

    def __init__(self, out: Path):
        self.tasks = {variant: load_task(TASK, overrides) for variant, overrides in VARIANTS.items()}
        self.task = self.tasks[""]
        self.cells = {"pybullet": CellChoice.of("pybullet"),
                      "pybullet-observable": CellChoice.of("pybullet", "observable"),
                      "franka-sim": CellChoice.of("franka-sim", "observable")}
        self.evaluators: dict[str, SerialEvaluator] = {}
        self.out, self.path = out, out / "rows.csv"
        self.rows = list(csv.DictReader(finished_text(self.path).splitlines()))

    def evaluator(self, cell: str, variant: str = "") -> SerialEvaluator:
        if cell + variant not in self.evaluators:
            self.evaluators[cell + variant] = SerialEvaluator(self.tasks[variant], cell=self.cells[cell])
        return self.evaluators[cell + variant]

    def done(self, part: str, cell: str, scenario: int) -> dict | None:
        key = (part, self.cells[cell].name, self.cells[cell].judge or "truth", str(scenario))
        return next((r for r in self.rows if (r["part"], r["cell"], r["judge"], r["scenario"]) == key), None)

    def write(self, row: dict) -> None:
        new = not self.path.is_file()
        with open(self.path, "a", newline="") as f:
            writer = csv.DictWriter(f, COLUMNS)
            if new:
                writer.writeheader()
            writer.writerow(row)
        self.rows.append({k: str(v) for k, v in row.items()})

    def optimized(self, part: str, cell: str, i: int, case, entry: str, budget: int, variant: str = ""):
        task = self.tasks[variant]
        spec = plan(task, TASK, parse_entry(entry), case, seed=i, budget=budget, cell=self.cells[cell])
        summary = optimize(spec, task, self.evaluator(cell, variant))
        self.write(_row(part, self.cells[cell], i, entry, summary))
        return summary

    def found(self, i: int, case, budget: int, variant: str) -> dict | None:
        """The parameters BOBYQA by stages finds in PyBullet (the truth judge) for scenario i; None: none."""
        path = self.out / f"params{variant}-{i}.json"
        if self.done("found" + variant, "pybullet", i) is None:
            summary = self.optimized("found" + variant, "pybullet", i, case, "bobyqa:stages", budget, variant)
            path.write_text(json.dumps(summary.best_params if summary.success else None))
        return json.loads(path.read_text())

    def executed(self, part: str, cell: str, i: int, case, params: dict) -> None:
        """The found parameters executed once on the scenario's vision error, on the task as shipped."""
        result = self.evaluator(cell).executor.execute(params, case.localization(self.task))
        self.write({"part": part, "cell": self.cells[cell].name, "judge": self.cells[cell].judge or "truth",
                    "scenario": i, "entry": "found in pybullet", "success": result.success, "executions": 1,
                    "executions_to_success": 1 if result.success else None,
                    "robot_time_to_success_s": round(result.robot_time_s, 2) if result.success else None,
                    "robot_time_s": round(result.robot_time_s, 2)})

    def close(self) -> None:
        for evaluator in self.evaluators.values():
            evaluator.close()


SCENARIO_SEED = 2024  # the Table 3 list's


def run_transfer(count: int = 10, budget: int = 40, force_budget: int = 12, seed: int = SCENARIO_SEED,
                 dynamics: tuple[float, ...] = (0.2, 0.5), out: Path = RESULTS / "transfer",
                 progress: bool = True) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    bench = Transfer(out)
    cases = scenarios(bench.task, count, seed)
    force_entry = f"rl@{FORCE_MODEL}"
    try:
        with progress_bar("{task.description}", progress) as bar:
            job = bar.add_task("transfer scenarios", total=count)
            for i, case in enumerate(cases):
                found = {variant: bench.found(i, case, budget, variant) for variant in VARIANTS}
                for cell in ("franka-sim", "pybullet-observable"):
                    for variant, params in found.items():
                        if params is not None and bench.done("a" + variant, cell, i) is None:
                            bench.executed("a" + variant, cell, i, case, params)
                    if bench.done("b", cell, i) is None:
                        bench.optimized("b", cell, i, case, "bobyqa:stages", budget)
                    if bench.done("c", cell, i) is None:
                        bench.optimized("c", cell, i, case, force_entry, force_budget)
                bar.advance(job)
        rows = [r for r in bench.rows if int(r["scenario"]) < count]
        report = summarize(rows, count) | {"robot_time_per_execution_s": robot_time_by_dynamics(dynamics, out)}
    finally:
        bench.close()
    report["markdown"] = markdown(report)
    (out / "transfer.json").write_text(json.dumps(report, indent=2))
    (out / "table.md").write_text(report["markdown"] + "\n")
    return report


TIMED_EXECUTIONS = 3  # nominal executions timed per dynamics factor


def robot_time_by_dynamics(factors: tuple[float, ...], out: Path,
                           executions: int = TIMED_EXECUTIONS) -> dict[str, float]:
    """Median robot time of the nominal execution in franka-sim, per dynamics factor (a cell file each)."""
    times = {}
    task = load_task(TASK)
    for factor in factors:
        cell_file = out / f"cell-dynamics-{factor:g}.yaml"
        cell_file.write_text(yaml.safe_dump({"dynamics": float(factor)}))
        with Executor(task, cell=CellChoice.of("franka-sim", "observable", cell_file=str(cell_file))) as executor:
            times[f"{factor:g}"] = round(float(np.median([executor.execute(None, (0.0, 0.0)).robot_time_s
                                                          for _ in range(executions)])), 2)
    return times


def summarize(rows: list[dict], count: int) -> dict:
    """Per part and cell: success rate, median executions and robot time to success."""
    parts = {}
    for row in rows:
        parts.setdefault((row["part"], row["cell"], row["judge"]), []).append(row)
    table = []
    for (part, cell, judge), group in sorted(parts.items()):
        successes = [r for r in group if r["success"] == "True"]
        to_success = [int(r["executions_to_success"]) for r in successes]
        seconds = [float(r["robot_time_to_success_s"]) for r in successes]
        table.append({"part": part, "cell": cell, "judge": judge, "scenarios": len(group),
                      "success_rate": round(len(successes) / len(group), 3),
                      "executions_to_success_median": float(np.median(to_success)) if to_success else None,
                      "robot_time_to_success_median_s": round(float(np.median(seconds)), 1) if seconds else None})
    return {"scenarios": count, "parts": table}


PART_NAMES = {"found": "BOBYQA by stages (what (a) executes)", "a": "(a) PyBullet's parameters, executed once",
              "found-centred": f"BOBYQA by stages asked for margins (the pick within {1000 * PICK_TOLERANCE:g} mm of "
                               f"the peg's axis, the peg within {1000 * CENTER_TOLERANCE:g} mm of the hole's)",
              "a-centred": "(a) PyBullet's parameters found with margins, executed once",
              "b": "(b) BOBYQA by stages", "c": "(c) the Peg-in-hole forces model"}


def markdown(report: dict) -> str:
    lines = ["| part | cell | judge | scenarios | success [95 % CI] | executions to success, median | robot time to success, "
             "median |", "|---|---|---|---|---|---|---|"]
    for p in report["parts"]:
        lines.append(f"| {PART_NAMES[p['part']]} | {p['cell']} | {p['judge']} | {p['scenarios']} | "
                     f"{rate_text(round(p['success_rate'] * p['scenarios']), p['scenarios'])} | "
                     f"{p['executions_to_success_median'] or '-'} | "
                     f"{p['robot_time_to_success_median_s'] or '-'} s |")
    times = ", ".join(f"{t} s at dynamics {f}" for f, t in report["robot_time_per_execution_s"].items())
    lines += ["", f"Robot time of one nominal execution in franka-sim (median of {TIMED_EXECUTIONS}): {times}."]
    return "\n".join(lines)
