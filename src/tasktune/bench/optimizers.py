"""Table 3 reproduced and extended: every optimizer on the same seeded scenarios of a task.

An entry is the run planner's (optim/plan.py): `hill-climb:stages`, `rl+bobyqa:stages`,
`rl@models/peg-in-hole-forces+bobyqa:stages`, `parts+bobyqa:stages`, `cma:stages*2`. Each (entry, run)
pair is one optimization process with its own programming error and vision error (scenario `run` of a
seeded list, the same for every entry) and seed `run`, stopped at the first full success or after
`budget` executions. Processes run in a local process pool; every finished process is appended to the
CSV at once, and a rerun skips the processes already in it, so an interrupted benchmark resumes. A row
is only reused for the same entry, run, scenario seed, budget, task content and trained models (their
files' content: an entry's rows measured with other models, or before models were fingerprinted, are
measured again): a rerun with other settings never mixes rows. The workers decide how fast, never a row.
"""

from __future__ import annotations

import csv
import json
from concurrent.futures import as_completed
from pathlib import Path

import numpy as np

from ..cell.registry import DEFAULT
from ..errors import TaskTuneError
from ..optim.evaluators import PoolEvaluator, per_process_evaluator
from ..optim.plan import Entry, parse_entry, plan
from ..optim.pools import processes
from ..optim.progress import progress_bar
from ..optim.run import RunSpec
from ..optim.session import optimize
from ..paths import RESULTS
from ..spec.loader import load_task
from ..spec.scenario import scenarios
from ..task.execution import default_judge
from .intervals import mean_interval, median_text, rate_text
from .rows import drop_other_models, matches, models_fingerprint, parse_row_file, read_row_file

COLUMNS = ["optimizer", "mode", "run", "seed", "scenario_seed", "budget", "task", "task_hash", "vision_error",
           "programming_error", "success", "executions", "executions_to_success", "executions_to_centering",
           "wall_time_to_success_s", "best_reward", "wall_time_s", "executions_to_action_success",
           "robot_time_to_success_s", "cycle_time_s", "judge", "models"]
# columns older files lack: their rows get them empty (the file rewritten once with the new header)
ADDED_LATER = {"executions_to_action_success", "robot_time_to_success_s", "cycle_time_s", "judge", "models"}
KEY = ("optimizer", "run", "scenario_seed", "budget", "task_hash", "models")

# The entries run when --optimizers is not given. Peg-in-hole: every optimizer, by stages and jointly
# (with --model also "rl", "rl+bobyqa:stages", ...; joint "gp" is left out: Optuna's GP costs seconds
# per proposal after a few hundred trials). The assembly: the paper's TOF by actions, today's best
# optimizers, and the parts' insertion models as warm starts.
ENTRIES = {
    "peg-in-hole": "bobyqa:stages,gp:stages,hill-climb:stages,hill-climb-adaptive-recency:stages,"
                   "hill-climb-adaptive:stages,hill-climb-recency:stages,cma:stages,tpe:stages,random:stages,"
                   "bobyqa,hill-climb,hill-climb-adaptive,hill-climb-recency,hill-climb-adaptive-recency,cma,tpe,random",
    "assembly": "hill-climb:actions,bobyqa:stages,gp:stages,cma:stages,parts+bobyqa:stages",
}
ACTION_MODELS = {  # the shipped per-action models of `parts+` entries
    "assembly": "insert_container=models/assembly-container-insertion,"
                "place_hexagon=models/assembly-hexagon-insertion,close_lid=models/assembly-lid-insertion",
}


def default_entries(task: str) -> str:
    return ENTRIES.get(task, ENTRIES["peg-in-hole"])


def default_action_models(task: str) -> str:
    if task not in ACTION_MODELS:
        raise TaskTuneError(f"--action-models: give ACTION=DIR,... for the 'parts+' entries of {task}")
    return ACTION_MODELS[task]


def default_out(task: str, judge: str | None = None, cell: str = "pybullet") -> Path:
    """benchmarks/results/optimizers for peg-in-hole (the paper's Table 3), optimizers-NAME otherwise;
    on another cell with -CELL, judged by what the cell senses with -observable."""
    name = "optimizers" if task == "peg-in-hole" else f"optimizers-{Path(task).stem}"
    return RESULTS / (name + ("" if cell == "pybullet" else f"-{cell}") + ("-observable" if judge == "observable" else ""))


def run_one(spec: RunSpec, entry: str) -> dict:
    """One optimization process of the benchmark, in a worker process (its cell kept for the next one)."""
    task, cell = spec.load(), spec.cell_choice
    if spec.batch:  # a batch plan runs on workers of its own
        evaluator = PoolEvaluator(task, spec.batch, cell=cell)
    else:
        evaluator = per_process_evaluator(task, spec.task, cell)
    try:
        summary = optimize(spec, task, evaluator)
    finally:
        if spec.batch:
            evaluator.close()
    scenario = spec.scenario
    return {
        "optimizer": entry, "mode": spec.phases[-1].mode, "run": spec.seed, "seed": spec.seed,
        "vision_error": json.dumps(scenario["vision_error"]),
        "programming_error": json.dumps(scenario["programming_error"]),
        "success": summary.success, "executions": summary.executions,
        "executions_to_success": summary.executions_to_success,
        "executions_to_centering": summary.executions_to_centering,
        "wall_time_to_success_s": _rounded(summary.wall_time_to_success_s),
        "best_reward": round(summary.best_reward, 6), "wall_time_s": round(summary.wall_time_s, 2),
        "executions_to_action_success": json.dumps(executions_to_action_success(summary.records, task)),
        "robot_time_to_success_s": _rounded(summary.robot_time_to_success_s),
        "cycle_time_s": _rounded(summary.cycle_time_s),
    }


def _rounded(seconds: float | None) -> float | None:
    return None if seconds is None else round(seconds, 2)


def row_judge(row: dict) -> str:
    """Who judged a row's executions ('truth' for rows written before the column existed)."""
    return row.get("judge") or "truth"


def executions_to_action_success(records, task) -> dict[str, int | None]:
    """Per action: the execution (counted from the run's start) at which it first succeeded while
    being tuned; in joint mode, where no action is tuned alone, when the whole task first did."""
    out = {}
    for action in task.spec.actions:
        out[action.name] = next((r.index for r in records if (r.action == action.name and r.trial.success)
                                 or (r.action is None and r.task.success)), None)
    return out


def parse_rows(path: Path, text: str) -> tuple[list[dict], bool]:
    """The complete rows of a results CSV's text, and whether its header is an older one. Shared by the
    benchmark and the read-only report."""
    return parse_row_file(path, text, COLUMNS, ADDED_LATER)


def read_rows(path: Path) -> list[dict]:
    """The complete rows of a results CSV (a cut last line dropped, an older header rewritten once)."""
    return read_row_file(path, COLUMNS, ADDED_LATER)


def entry_order(directory: Path, rows: list[dict]) -> list[str]:
    """The entries of `rows`: in the order of the directory's table.md, then the others in row order."""
    table = directory / "table.md"
    lines = table.read_text().splitlines() if table.is_file() else []
    listed = [line.split("|")[1].strip() for line in lines[2:] if line.startswith("|")]
    seen = list(dict.fromkeys(r["optimizer"] for r in rows))
    return [e for e in listed if e in seen] + [e for e in seen if e not in listed]


def _key(row: dict) -> tuple[str, ...]:
    return tuple(str(row[k]) for k in KEY)


def run_benchmark(entries: list[str], runs: int = 20, budget: int = 500, seed: int = 2024,
                  workers: int = 2, out: Path = RESULTS / "optimizers",
                  task_name: str = "peg-in-hole", progress: bool = True, options: dict | None = None,
                  action_models: dict[str, str] | None = None, ray: bool = False,
                  ray_address: str | None = None, cell=None) -> dict:
    """`cell`: where the processes execute and who judges them (default PyBullet's truth); rows of another
    cell or judge belong in another `out`."""
    parsed = {entry: parse_entry(entry, options) for entry in entries}
    task = load_task(task_name)
    cases = scenarios(task, runs, seed)
    specs = {(e, i): _spec(task, task_name, parsed[e], cases[i], i, budget, action_models, cell) for e in entries
             for i in range(runs)}
    out.mkdir(parents=True, exist_ok=True)
    csv_path = out / "runs.csv"
    judge = (cell.judge if cell is not None else None) or default_judge(cell.name if cell is not None else DEFAULT)
    same = {"scenario_seed": seed, "budget": budget, "task": task_name, "task_hash": task.content_hash, "judge": judge}
    existing = read_rows(csv_path)
    if (other := next((row_judge(r) for r in existing if row_judge(r) != judge), None)) is not None:
        raise TaskTuneError(f"{csv_path}: its rows were judged by '{other}', this run by '{judge}': "
                            "choose another --out")
    models = {e: models_fingerprint(specs[e, 0].model_refs) for e in entries}
    unjudged = {k: v for k, v in same.items() if k != "judge"}
    existing = drop_other_models(csv_path, existing, COLUMNS, "optimizer", models, unjudged, progress)
    done = {_key(r) for r in existing}
    todo = [(e, i) for e in entries for i in range(runs)
            if _key({"optimizer": e, "run": i, "models": models[e], **same}) not in done]
    _run_processes(csv_path, todo, specs, same, models, workers, ray, ray_address, progress)
    # the table shows every entry of this setting in the file, this run's and earlier runs' alike
    rows = [r for r in read_rows(csv_path) if matches(r, unjudged) and int(r["run"]) < runs]
    entries = entry_order(out, rows + [{"optimizer": e} for e in entries])
    table = summary_table(rows, entries, budget)
    (out / "table.md").write_text(table + "\n")
    box_plot(rows, entries, budget, out / "executions.png", task_name)
    return {"csv": str(csv_path), "table": table, "plot": str(out / "executions.png")}


def _spec(task, task_name: str, entry: Entry, scenario, run: int, budget: int, action_models, cell=None) -> RunSpec:
    if entry.parts and not action_models:
        raise TaskTuneError(f"--optimizers {entry.text}: 'parts+' needs --action-models ACTION=DIR,...")
    return plan(task, task_name, entry, scenario, seed=run, budget=budget,
                action_models=action_models if entry.parts else None, cell=cell)


def _run_processes(csv_path: Path, todo, specs, same: dict, models: dict[str, str], workers: int, ray: bool,
                   ray_address: str | None, progress: bool) -> None:
    """Every process not in the CSV yet: appended as it finishes (one that fails is reported, not fatal),
    with the fingerprint of its entry's models as planned (`models`)."""
    new_file = not csv_path.is_file()
    with open(csv_path, "a", newline="") as f, progress_bar("{task.description}", progress) as bar:
        writer = csv.DictWriter(f, COLUMNS)
        if new_file:
            writer.writeheader()
        job = bar.add_task("optimization processes", total=len(todo))

        def record(entry: str, compute) -> None:
            try:
                row = compute()
            except Exception as exc:  # one broken process must not stop the others; a rerun retries it
                bar.console.print(f"[red]{exc.__class__.__name__}: {exc}[/red]")
            else:
                writer.writerow(row | same | {"models": models[entry]})
                f.flush()
            bar.advance(job)

        pool = processes(workers, ray, ray_address)
        try:
            futures = {pool.submit(run_one, specs[e, i], e): e for e, i in todo if not specs[e, i].batch}
            for future in as_completed(futures):
                record(futures[future], future.result)
        finally:
            pool.close()
        for e, i in todo:  # processes with workers of their own: one at a time
            if specs[e, i].batch:
                record(e, lambda: run_one(specs[e, i], e))


def _counts(rows: list[dict], key: str, budget: int) -> np.ndarray:
    """Executions to a goal; a process that never reached it counts as the budget (as in Table 3)."""
    return np.array([float(r[key]) if r[key] not in ("", "None") else float(budget) for r in rows])


def _seconds(rows: list[dict]) -> np.ndarray | None:
    """Wall time to success; a process that never succeeded counts its whole run (None: not measured)."""
    values = [r.get("wall_time_to_success_s") or (r["wall_time_s"] if r["success"] != "True" else "") for r in rows]
    if any(v in ("", None) for v in values):
        return None
    return np.array([float(v) for v in values])


def _robot_time(rows: list[dict]) -> str:
    """Median robot time to success and cycle time of the successful processes: '5.2 s / 1.3 s'."""
    successes = [r for r in rows if r["success"] == "True"]
    if not successes or any(r.get("robot_time_to_success_s") in ("", None) for r in successes):
        return "-"
    to_success = np.median([float(r["robot_time_to_success_s"]) for r in successes])
    cycle = np.median([float(r["cycle_time_s"]) for r in successes])
    return f"{to_success:.1f} s / {cycle:.2f} s"


def _per_action(rows: list[dict], budget: int) -> str:
    """Median executions (from the run's start) until each action first succeeded: '12 / 40 / 75'."""
    counts: dict[str, list[float]] = {}
    for r in rows:
        for action, n in json.loads(r.get("executions_to_action_success") or "{}").items():
            counts.setdefault(action, []).append(float(budget if n is None else n))
    if not counts or any(len(v) != len(rows) for v in counts.values()):
        return "-"
    return " / ".join(f"{np.median(v):.0f}" for v in counts.values())


def _actions_of(rows: list[dict]) -> list[str]:
    for r in rows:
        actions = list(json.loads(r.get("executions_to_action_success") or "{}"))
        if actions:
            return actions
    return []


def summary_table(rows: list[dict], optimizers: list[str], budget: int) -> str:
    actions = _actions_of(rows)
    per_action = len(actions) > 1
    lines = [
        "| optimizer | runs | success rate [95 % CI] | to centering: mean / median [Q1, Q3] "
        "| to success: mean / median [Q1, Q3] | its median's 95 % CI | its mean's 95 % CI (bootstrap) "
        + (f"| each action's success, median ({' / '.join(actions)}) " if per_action else "")
        + "| wall time to success: median [Q1, Q3] | robot time of the successes: to success / cycle, median |",
        "|---|---|---|---|---|---|---|---|---|" + ("---|" if per_action else ""),
    ]
    for name in optimizers:
        mine = [r for r in rows if r["optimizer"] == name]
        if not mine:
            continue
        rate = rate_text(sum(r["success"] == "True" for r in mine), len(mine))
        cells = []
        for key in ("executions_to_centering", "executions_to_success"):
            v = _counts(mine, key, budget)
            q1, med, q3 = np.percentile(v, [25, 50, 75])
            cells.append(f"{v.mean():.1f} / {med:.1f} [{q1:.0f}, {q3:.0f}]")
        seconds = _seconds(mine)
        timing = "-" if seconds is None else "{1:.1f} s [{0:.1f}, {2:.1f}]".format(*np.percentile(seconds, [25, 50, 75]))
        extra = f" {_per_action(mine, budget)} |" if per_action else ""
        counts = _counts(mine, "executions_to_success", budget)
        mean_low, mean_high = mean_interval(counts)
        lines.append(f"| {name} | {len(mine)} | {rate} | {cells[0]} | {cells[1]} | {median_text(counts)} | "
                     f"[{mean_low:.1f}, {mean_high:.1f}] |{extra} {timing} | {_robot_time(mine)} |")
    lines.append(f"\nA process that never reached a goal counts as {budget} executions (and its whole wall time); "
                 "'-': not measured by the run that made these rows. Robot time: simulated seconds of motion.")
    return "\n".join(lines)


def box_plot(rows: list[dict], optimizers: list[str], budget: int, path: Path, task_name: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = [n for n in optimizers if any(r["optimizer"] == n for r in rows)]
    data = [_counts([r for r in rows if r["optimizer"] == n], "executions_to_success", budget) for n in names]
    fig, ax = plt.subplots(figsize=(8, 0.38 * len(names) + 1.2))
    ax.boxplot(data[::-1], showmeans=True, orientation="horizontal")
    ax.set_yticks(range(1, len(names) + 1), names[::-1])
    ax.set_xscale("log")
    ax.set_xlabel(f"executions to full success (never reached = {budget})")
    ax.grid(axis="x", alpha=0.3)
    ax.set_title(f"{task_name}, {len(data[0]) if data else 0} scenarios per optimizer")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
