"""`tasktune bench production`: tuning against the classical search, on the user's real question. On
seeded scenarios, each a systematic error (the vision system's calibration offset and a programming
error), N parts are made; every part after the first gets a fresh small per-part noise on top of the
calibration offset. An entry that tunes does so on the first part (its executions and robot time are
paid once), then makes the others with what it found; an entry that does not tune makes every part with
the programmed parameters. A part that fails is scrap: production goes on with the next one.

One row per entry and scenario is appended to rows.csv as it finishes, so an interrupted benchmark
resumes where it stopped. A row names the content of the model it was tuned with: rows of a model shipped
since are measured again.
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..optim.evaluators import per_process_evaluator
from ..optim.plan import parse_entry, plan
from ..optim.pools import processes
from ..optim.progress import progress_bar
from ..optim.session import optimize
from ..paths import MODELS, RESULTS
from ..rl.evaluate import load_config
from ..spec.loader import load_task
from ..spec.scenario import Scenario, scenarios
from .intervals import rate_cell
from .rows import drop_other_models, matches, models_fingerprint, read_row_file

TASK, SEARCH_TASK = "peg-in-hole", "peg-in-hole-search"
COLUMNS = ["entry", "scenario", "scenario_seed", "parts", "noise", "budget", "parts_made", "tuned",
           "executions_to_first_success", "robot_time_to_first_success_s", "robot_time_s", "cycle_time_s",
           "part_success", "part_robot_time_s", "models"]
ADDED_LATER = {"models"}  # older files lack it: their rows get it empty (the file rewritten once)


@dataclass(frozen=True)
class ProductionEntry:
    """How an entry makes parts: on which task, tuned by which optimizer entry (None: as programmed)."""

    name: str
    task: str
    tuner: str | None = None
    help: str = ""


ENTRIES = {e.name: e for e in (
    ProductionEntry("programmed", TASK, None, "the programmed parameters, no tuning"),
    ProductionEntry("search", SEARCH_TASK, None, "the spiral search after the insertion, no tuning"),
    ProductionEntry("bobyqa:stages", TASK, "bobyqa:stages", "BOBYQA by stages on the first part"),
    ProductionEntry("bobyqa-linear:stages", TASK, "bobyqa-linear:stages",
                    "BOBYQA on n+1 design points by stages on the first part"),
    ProductionEntry("search+bobyqa:stages", SEARCH_TASK, "bobyqa:stages", "BOBYQA by stages, the search in the tree"),
    ProductionEntry("rl+bobyqa:stages", TASK, "rl+bobyqa:stages",
                    "the best RL hybrid of Table 3: the Position model's warm start, then BOBYQA by stages"),
)}
PEER = "search"  # the classical peer every tuning entry is measured against


def part_errors(case: Scenario, index: int, seed: int, parts: int, noise: float) -> list[Scenario]:
    """Each part's scenario: the systematic error, and from the second part on a fresh uniform noise of
    +-noise per axis on the calibration offset (the same noise for every entry: a paired comparison)."""
    rng = np.random.default_rng([seed, index])
    jitter = np.vstack([np.zeros(2), rng.uniform(-noise, noise, size=(parts - 1, 2))])
    return [Scenario(tuple(float(v) for v in np.add(case.vision_error, j)), case.programming_error,
                     case.other_errors) for j in jitter]


def tuners(entries: tuple[str, ...], model: Path) -> dict[str, str | None]:
    """Each entry's optimizer entry, the RL ones with the model (checked here, before any work starts)."""
    chosen = {name: ENTRIES[name].tuner for name in entries}
    chosen = {name: t.replace("rl+", f"rl@{model}+", 1) if t and t.startswith("rl+") else t for name, t in chosen.items()}
    for tuner in filter(None, chosen.values()):
        parse_entry(tuner)
    if any(t and t.startswith("rl@") for t in chosen.values()):
        load_config(model)  # a missing model is said now, not after the other entries' work
    return chosen


def tuned_with(entry_name: str, tuner: str | None, case: Scenario, budget: int) -> str:
    """The fingerprint of the models an entry tunes with ('' for none), as its rows name them."""
    if tuner is None:
        return ""
    task_name = ENTRIES[entry_name].task
    spec = plan(load_task(task_name), task_name, parse_entry(tuner), case, seed=0, budget=budget)
    return models_fingerprint(spec.model_refs)


def make_parts(entry_name: str, tuner: str | None, index: int, case: Scenario, seed: int, parts: int, noise: float,
               budget: int) -> dict:
    """One entry on one scenario: the first part (tuned by `tuner`, or as programmed), then the others."""
    entry = ENTRIES[entry_name]
    task = load_task(entry.task)
    evaluator = per_process_evaluator(task, entry.task)
    errors = part_errors(case, index, seed, parts, noise)
    success, robot_time, first = [], [], {"executions": None, "robot_time": None}
    params = case.programmed_parameters(task.space)
    if tuner is not None:
        spec = plan(task, entry.task, parse_entry(tuner), errors[0], seed=index, budget=budget)
        summary = optimize(spec, task, evaluator)
        params = summary.best_params or params
        success.append(summary.success)
        robot_time.append(sum(r.task.robot_time_s for r in summary.records))
        first = {"executions": summary.executions_to_success, "robot_time": summary.robot_time_to_success_s}
    for part in errors[len(success):]:
        result = evaluator.executor.execute(params, part.localization(task))
        success.append(result.success)
        robot_time.append(result.robot_time_s)
        if result.success and first["executions"] is None:  # without tuning: the parts until one is made
            first = {"executions": len(success), "robot_time": sum(robot_time)}
    cycles = robot_time[1:]
    return {"entry": entry_name, "scenario": index, "parts_made": int(sum(success)), "tuned": tuner is not None,
            "executions_to_first_success": first["executions"],
            "robot_time_to_first_success_s": None if first["robot_time"] is None else round(first["robot_time"], 2),
            "robot_time_s": round(sum(robot_time), 2),
            "cycle_time_s": round(float(np.median(cycles)), 2) if cycles else None,
            "part_success": json.dumps([bool(s) for s in success]),
            "part_robot_time_s": json.dumps([round(t, 3) for t in robot_time])}


def run_production(parts: int = 10, runs: int = 20, noise: float = 0.0005, budget: int = 200, seed: int = 2024,
                   entries: tuple[str, ...] = tuple(ENTRIES), workers: int = 2, out: Path = RESULTS / "production",
                   progress: bool = True, model: Path = MODELS / "position") -> dict:
    chosen = tuners(entries, model)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "rows.csv"
    same = {"scenario_seed": seed, "parts": parts, "noise": noise, "budget": budget}
    cases = scenarios(load_task(TASK), runs, seed)
    models = {name: tuned_with(name, tuner, cases[0], budget) for name, tuner in chosen.items()}
    rows = drop_other_models(path, read_rows(path), COLUMNS, "entry", models, same, progress)
    done = {(r["entry"], int(r["scenario"])) for r in rows if matches(r, same)}
    todo = [(e, i) for e in entries for i in range(runs) if (e, i) not in done]
    with open(path, "a", newline="") as f, progress_bar("{task.description}", progress) as bar:
        writer = csv.DictWriter(f, COLUMNS)
        if f.tell() == 0:  # a new file (one holding only its header keeps it)
            writer.writeheader()
        job = bar.add_task("entries x scenarios", total=len(todo))
        pool = processes(workers)
        try:
            futures = [pool.submit(make_parts, e, chosen[e], i, cases[i], seed, parts, noise, budget) for e, i in todo]
            for (entry, _), future in zip(todo, futures):  # in submission order: workers never reorder the file
                row = future.result() | same | {"models": models[entry]}
                writer.writerow(row)
                f.flush()
                rows.append({k: str(v) for k, v in row.items()})
                bar.advance(job)
        finally:
            pool.close()
    kept = [r for r in rows if matches(r, same) and r["entry"] in entries and int(r["scenario"]) < runs]
    report = summarize(kept, entries, parts) | {"settings": same | {"runs": runs, "task": TASK}}
    report["markdown"] = markdown(report)
    (out / "production.json").write_text(json.dumps(report, indent=2))
    (out / "table.md").write_text(report["markdown"] + "\n")
    plot(kept, entries, out / "robot-time.png")
    return report


def read_rows(path: Path) -> list[dict]:
    """The finished rows (a cut last line dropped, an older header rewritten once with the new columns)."""
    return read_row_file(path, COLUMNS, ADDED_LATER)


def _quartiles(values: list[float]) -> list[float] | None:
    return [round(float(v), 2) for v in np.percentile(values, [25, 50, 75])] if values else None


def summarize(rows: list[dict], entries: tuple[str, ...], parts: int) -> dict:
    """Per entry: the share of parts made, executions and robot time to the first success, the robot time
    of all parts, the cycle time in production (medians with quartiles over the scenarios), and the
    number of parts from which it needs less robot time than the peer."""
    table = {}
    for name in entries:
        mine = [r for r in rows if r["entry"] == name]
        if not mine:
            continue
        made = [int(r["parts_made"]) for r in mine]
        firsts = [r for r in mine if r["executions_to_first_success"] not in ("", "None")]
        table[name] = {
            "scenarios": len(mine), "help": ENTRIES[name].help,
            "parts_made": round(sum(made) / (parts * len(mine)), 3),
            "first_success": round(len(firsts) / len(mine), 3),
            "executions_to_first_success": _quartiles([float(r["executions_to_first_success"]) for r in firsts]),
            "robot_time_to_first_success_s": _quartiles([float(r["robot_time_to_first_success_s"]) for r in firsts]),
            "robot_time_s": _quartiles([float(r["robot_time_s"]) for r in mine]),
            "cycle_time_s": _quartiles([float(r["cycle_time_s"]) for r in mine if r["cycle_time_s"] not in ("", "None")]),
            "first_part_robot_time_s": float(np.median([json.loads(r["part_robot_time_s"])[0] for r in mine])),
        }
    peer = table.get(PEER)
    for name, entry in table.items():
        comparable = name != PEER and peer is not None and entry["parts_made"] >= peer["parts_made"]
        entry["break_even_parts"] = break_even(entry, peer) if comparable else None
        entry["as_many_parts_as_peer"] = None if peer is None or name == PEER else comparable
    return {"entries": table, "peer": PEER, "parts": parts}


def break_even(entry: dict, peer: dict | None, horizon: int = 10_000) -> int | None:
    """From how many parts on (N >= 1) the entry's total robot time (its first part, then its cycle per part) is
    below the peer's, by their medians; None when it never is within the horizon, or is not measured."""
    if peer is None or entry["cycle_time_s"] is None or peer["cycle_time_s"] is None:
        return None
    first, cycle = entry["first_part_robot_time_s"], entry["cycle_time_s"][1]
    peer_first, peer_cycle = peer["first_part_robot_time_s"], peer["cycle_time_s"][1]
    for n in range(1, horizon + 1):
        if first + (n - 1) * cycle < peer_first + (n - 1) * peer_cycle:
            return n
    return None


def _interval(q: list[float] | None, unit: str = "") -> str:
    return "-" if q is None else f"{q[1]:g}{unit} [{q[0]:g}, {q[2]:g}]"


def markdown(report: dict) -> str:
    parts = report["parts"]
    lines = [f"Production of {parts} parts per scenario (peg-in-hole, {report['settings']['runs']} seeded scenarios, "
             f"per-part noise +-{1000 * report['settings']['noise']:g} mm after the first). Medians [Q1, Q3] over "
             "the scenarios; robot time: simulated seconds of motion.", "",
             "| entry | parts made | executions to first success | robot time to first success | "
             f"robot time, all {parts} parts | cycle time in production | fewer robot seconds than the search from |",
             "|---|---|---|---|---|---|---|"]
    for name, e in report["entries"].items():
        if name == report["peer"] or e.get("as_many_parts_as_peer") is None:
            even = "-"
        elif not e["as_many_parts_as_peer"]:
            even = "fewer parts made"
        else:
            even = "never" if e["break_even_parts"] is None else f"{e['break_even_parts']} parts"
        lines.append(f"| {name} | {rate_cell(e['parts_made'], parts * report['settings']['runs'])} | "
                     f"{_interval(e['executions_to_first_success'])} | "
                     f"{_interval(e['robot_time_to_first_success_s'], ' s')} | {_interval(e['robot_time_s'], ' s')} | "
                     f"{_interval(e['cycle_time_s'], ' s')} | {even} |")
    lines += ["", "Parts made: of every part tried, with its Wilson 95 % interval (the parts of a scenario share its "
              "errors, so it is narrower than one over scenarios would be). Executions and robot time to the first "
              "success: of the scenarios that made a part (a tuning entry counts its tuning executions on the first "
              "part; the others, the parts tried until one was made)."]
    return "\n".join(lines)


def plot(rows: list[dict], entries: tuple[str, ...], path: Path) -> None:
    """Cumulative robot time against parts made: per entry, after each part tried, the mean parts made
    and the median robot time so far (Q1-Q3 shaded) over the scenarios."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.2))
    for name in entries:
        mine = [r for r in rows if r["entry"] == name]
        if not mine:
            continue
        made = np.cumsum([json.loads(r["part_success"]) for r in mine], axis=1).mean(axis=0)
        seconds = np.cumsum([json.loads(r["part_robot_time_s"]) for r in mine], axis=1)
        q1, med, q3 = np.percentile(seconds, [25, 50, 75], axis=0)
        ax.plot(made, med, marker="o", markersize=3, label=name)
        ax.fill_between(made, q1, q3, alpha=0.15)
    ax.set_xlabel("parts made (mean over the scenarios)")
    ax.set_ylabel("robot time so far, s (median; Q1-Q3 shaded)")
    ax.set_title("Production: tuning once against searching every cycle")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
