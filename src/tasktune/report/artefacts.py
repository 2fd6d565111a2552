"""Reading the artefacts the other commands produce, into the rows of the report's tables.

Nothing here recomputes anything expensive: benchmark CSVs, JSON reports, model directories and
recording headers are read as they are. Where an artefact is missing, its row stays and carries a
`Missing` hint: what is missing and the exact command that produces it.
"""

from __future__ import annotations

import csv
import json
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from .. import paths
from ..bench.intervals import median_interval, percent, rate_cell, spread_text, steps_text, time_text
from ..bench.optimizers import ACTION_MODELS, _counts, entry_order, parse_rows, row_judge, summary_table
from ..bench.recordings import PAPER_MINUTES
from ..bench.rl_models import counting_failures
from ..errors import TaskTuneError
from ..forces.recording import open_recording, read_header
from ..rl.hyperparams import from_file, load_hyperparameters, model_blocks
from ..rl.train import learning_summary
from . import paper

RL_JSON, OPTIMIZERS_DIR, MODELS_DIR = paths.RL_JSON, paths.OPTIMIZERS, paths.MODELS
RECORDING_DIRS = (paths.SHIPPED_RECORDINGS, paths.RECORDINGS)
REFERENCE = "hill-climb"  # the TOF hill climber, Algorithm 1, all parameters at once (joint)
TASK_REFERENCES = {"assembly": "hill-climb:actions"}  # the TOF's own order on a multi-action task
TASK_HYBRIDS = {"assembly": "parts+bobyqa:stages"}  # the RL entry the comparison asks for when none ran
PAPER_RECORDINGS = {kind: f"{minutes} min" for kind, minutes in PAPER_MINUTES.items()}  # section IV-A


@dataclass(frozen=True)
class Missing:
    """An artefact the report could not read, and the command that produces it."""

    what: str
    command: str
    note: str = ""

    def as_dict(self) -> dict:
        return {"what": self.what, "command": self.command, "note": self.note}


def bench_rl_command(names: list[str]) -> str:
    return "tasktune bench rl " + " ".join(f"models/{n}" for n in names) + " --sim-episodes 200"


def rl_json_command(names: list[str]) -> str:
    """The command that writes rl.json: one `bench rl` over every model directory (one row each)."""
    return (f"tasktune bench rl {' '.join(f'models/{n}' for n in names)} --episodes 500 --sim-episodes 200 "
            f"--out {RL_JSON}")


def markdown_table(text: str) -> dict:
    """A Markdown text (the benchmarks' own `markdown`) as its first table's header and rows, every line
    around the tables (notes), and its blocks in order: each paragraph a note, each table a header and
    rows, so that a text with two tables, or none, is shown as written."""
    blocks: list[dict] = []
    in_table = False
    for line in text.splitlines():
        stripped = line.strip()
        if not stripped.startswith("|"):
            in_table = False
            if stripped:
                blocks.append({"note": stripped})
            continue
        cells = [c.strip() for c in stripped.strip("|").split("|")]
        if all(set(c) <= set("-: ") for c in cells):
            continue
        if in_table:
            blocks[-1]["rows"].append(cells)
        else:
            blocks.append({"header": cells, "rows": []})
            in_table = True
    tables = [b for b in blocks if "header" in b]
    first = tables[0] if tables else {"header": [], "rows": []}
    return {"header": first["header"], "rows": first["rows"], "notes": [b["note"] for b in blocks if "note" in b],
            "blocks": blocks}


def read_json(path: Path) -> dict | list | None:
    if not path.is_file():
        return None
    try:
        return json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError):
        return None


# ----------------------------------------------------------------------------- Table 1


def our_environments() -> dict[str, dict]:
    """Per model, the environment and options tasktune trains it with (hyperparams.yaml)."""
    return {name: block for name, block in model_blocks().items() if isinstance(block, dict)}


OURS_TABLE1 = {
    "position": "fictitious cell: the Panda's finger and object geometry with seven constants fitted to PyBullet "
                "(tasktune calibrate); reward eq. (6) − 1 per step",
    "generic-position": "fictitious cell, box / cylinder / cone / sphere of random size; reward eq. (6) − 1",
    "grasp-forces": "fictitious, the shipped grasp recording interpolated (40 × 40 points, 1 mm); reward eq. (7) − 1",
    "insertion-forces": "fictitious, the shipped insertion recording interpolated (40 × 40 points, 1 mm); "
                        "reward eq. (7) − 1",
    "peg-in-hole-forces": "fictitious, histories from the in-hand recordings: the 1 mm grasp by commanded parameters "
                          "and the 1 mm insertion at nine holds of the peg (source: in-hand; source: composed takes "
                          "the centred insertion through the in-hand offset, source: joint the paper's 8⁴ = 4096-point "
                          "5 mm whole-task recording); reward eq. (7) − 1",
}


def table1() -> list[dict]:
    envs = our_environments()
    rows = []
    for entry in paper.TABLE1:
        block = envs.get(entry["model"], {})
        vision = (block.get("env_kwargs") or {}).get("vision_error")
        ours = block.get("env_id", "not configured")
        if vision is not None:
            ours += ", with vision errors" if vision else ", without vision errors"
        rows.append({**entry, "ours_env": ours, "ours": OURS_TABLE1.get(entry["model"], "")})
    return rows


# ----------------------------------------------------------------------------- Table 2


def _minutes(seconds) -> str:
    return "-" if seconds in (None, "") else f"{float(seconds) / 60:.1f} min"


def _goal(met, rate, trials=None) -> str:
    return f"{'yes' if met else 'no'} ({rate_cell(rate, trials)})"


def rl_rows(root: Path) -> tuple[dict[str, dict], Missing | None]:
    data = read_json(root / RL_JSON)
    if data is None:
        names = model_names(root) or ["position", "generic-position"]
        return {}, Missing(str(RL_JSON), rl_json_command(names), "Table 2's measured indices (one row per model)")
    rows = data.get("models", []) if isinstance(data, dict) else data
    return {r["model"]: r for r in rows if isinstance(r, dict) and "model" in r}, None


def model_names(root: Path) -> list[str]:
    """Trained models present under models/ (a directory with a training summary or logs)."""
    base = root / MODELS_DIR
    if not base.is_dir():
        return []
    names = [d.name for d in base.iterdir()
             if d.is_dir() and ((d / "training_summary.json").is_file() or (d / "logs").is_dir())]
    order = [p["model"] for p in paper.TABLE2]  # the paper's order, then the others by name
    return sorted(names, key=lambda n: (order.index(n) if n in order else len(order), n))


def train_command(name: str) -> str:
    return f"tasktune train {name} --out models/{name}"


def seeds_rows(root: Path) -> dict[str, dict]:
    """bench seeds' rows by model: the figures over seeds that Table 2 adds beside the shipped model's."""
    data = read_json(root / paths.SEEDS / "seeds.json")
    return {r["model"]: r for r in data.get("rows", [])} if isinstance(data, dict) else {}


def add_seeds(ours: dict, seeds: dict, sim: str | None) -> tuple[dict, str | None]:
    """The shipped model's cells with the retrained seeds' median [min, max] after them."""
    count = f"{len(seeds['seeds'])} seeds retrained"
    ours = {**ours,
            "learning_steps": f"{ours['learning_steps']}; {count}: "
                              f"{steps_text(seeds['learning_steps'], seeds['steps'])}",
            "programming_error_goal": f"{ours['programming_error_goal']}; {count}: "
                                      f"{spread_text(seeds.get('success_rate'), 100, ' %')}",
            "vision_error_goal": f"{ours['vision_error_goal']}; {count}: "
                                 f"{spread_text(seeds.get('success_rate_with_vision_error'), 100, ' %')}"}
    if seeds.get("learning_time_s"):
        ours["learning_time"] = f"{ours['learning_time']}; {count}: {time_text(seeds['learning_time_s'])} min"
    if seeds.get("required_steps_median_counting_failures"):
        ours["required_steps"] = (f"{ours['required_steps']}; {count}: median "
                                  f"{spread_text(seeds['required_steps_median_counting_failures'])} counting "
                                  f"failures, {spread_text(seeds.get('vision_required_steps_median_counting_failures'))}"
                                  " with vision errors")
    if sim and seeds.get("sim_success_rate"):
        sim += f"; {count}: {spread_text(seeds['sim_success_rate'], 100, ' %')} success"
    return ours, sim


def table2(root: Path) -> tuple[list[dict], list[Missing]]:
    measured, missing_file = rl_rows(root)
    over_seeds = seeds_rows(root)
    missing = [missing_file] if missing_file else []
    present = set(model_names(root))
    known = [p["model"] for p in paper.TABLE2]
    extra = [{"model": n, "label": n, "figure": None} for n in sorted((set(measured) | present) - set(known))]
    rows = []
    for entry in paper.TABLE2 + extra:
        name = entry["model"]
        row = {"model": name, "label": entry["label"], "figure": entry.get("figure"), "in_paper": name in known,
               "paper": {k: entry.get(k, "not in the paper") for k in
                         ("simulation_time", "learning_steps", "learning_time", "programming_error_goal",
                          "vision_error_goal", "required_steps")},
               "paper_sim": "not reported" if name in known else "not in the paper"}
        r = measured.get(name)
        if r is None:
            hint = Missing(f"Table 2 row '{name}'", bench_rl_command([name]),
                           f"add its --json row to {RL_JSON}" + ("" if name in present else
                                                                 f"; first train it: {train_command(name)}"))
            missing.append(hint)
            row.update(ours=None, missing=hint.as_dict())
        else:
            steps = r.get("learning_steps")
            required = ("-" if r.get("required_steps_median") is None else
                        f"median {r['required_steps_median']:g}, mean {r['required_steps_mean']:.2f}, "
                        f"max {r['required_steps_max']}" + counting_failures(r))
            row["ours"] = {
                "simulation_time": _minutes(r.get("simulation_time_s")),
                "learning_steps": f"{int(steps):,}" if steps else "not reached",
                "learning_time": _minutes(r.get("learning_time_s")) if r.get("learning_time_s") else "-",
                "programming_error_goal": _goal(r["programming_error_goal"], r["success_rate"], r.get("episodes")),
                "vision_error_goal": _goal(r["vision_error_goal"], r["success_rate_with_vision_error"],
                                           r.get("episodes")),
                "required_steps": required,
            }
            if "sim_success_rate" in r:
                row["sim"] = (f"{rate_cell(r['sim_success_rate'], r.get('sim_episodes'))} success "
                              f"({percent(r['sim_success_within_5'])} "
                              f"within 5 steps), median {r['sim_required_steps_median']:g}, "
                              f"max {r['sim_required_steps_max']} steps" + counting_failures(r, "sim_"))
                row["sim_missing"] = None
            else:
                row["sim"] = None
                row["sim_missing"] = Missing(f"PyBullet evaluation of '{name}'", bench_rl_command([name])).as_dict()
            if name in over_seeds:
                row["ours"], row["sim"] = add_seeds(row["ours"], over_seeds[name], row["sim"])
            row["missing"] = None
            row["stale"] = _stale(root, name, r)
            data = read_json(root / MODELS_DIR / name / "data.json")
            row["source"] = data.get("source") if isinstance(data, dict) else None
        rows.append(row)
    return rows, missing


def _stale(root: Path, name: str, row: dict) -> str | None:
    """Whether the model was retrained since its rl.json row was measured."""
    summary = read_json(root / MODELS_DIR / name / "training_summary.json")
    if isinstance(summary, dict) and summary.get("learning_steps") != row.get("learning_steps"):
        return (f"models/{name} now reports {summary.get('learning_steps')} learning steps, the row "
                f"{row.get('learning_steps')}: measure it again with `{bench_rl_command([name])}`")
    return None


# ----------------------------------------------------------------------------- Table 3


def read_benchmark(path: Path) -> list[dict]:
    """The complete rows of a benchmark's runs.csv, read only: unlike bench.optimizers.read_rows, a
    last line being written by a running benchmark is skipped, never cut from the file."""
    if not path.is_file():
        return []
    try:
        return parse_rows(path, path.read_text())[0]
    except TaskTuneError as exc:
        raise ValueError(str(exc)) from None


def benchmark_dirs(root: Path, given: list[Path] | None = None) -> list[Path]:
    """The optimizer benchmarks to show: the given ones, or benchmarks/results/optimizers (always,
    missing or not) and every benchmarks/results/optimizers-* beside it (the assembly's, ...)."""
    if given:
        return [d if d.is_absolute() else root / d for d in given]
    base = root / OPTIMIZERS_DIR
    others = sorted(d for d in base.parent.glob(base.name + "-*") if d.is_dir()) if base.parent.is_dir() else []
    return [base] + others


def is_rl_entry(entry: str) -> bool:
    """A trained model takes part: `rl`, `rl+bobyqa:stages`, `rl@DIR+...`, or `parts+...` (per-action models)."""
    return entry.startswith(("rl", "parts+")) or "rl+" in entry


def rerun_command(bench: dict, entries: list[str]) -> str:
    """The `bench optimizers` command that adds `entries` to a benchmark directory with its own settings:
    the models the entries need, and its judge."""
    command = (f"tasktune bench optimizers --task {bench['task']} --runs {bench['runs']} --budget {bench['budget']} "
               f"--seed {bench['scenario_seed']} --optimizers {','.join(entries)} --out {bench['directory']}")
    if any(is_rl_entry(e) and "@" not in e and not e.startswith("parts+") for e in entries):
        command += " --model models/position"
    if any(e.startswith("parts+") for e in entries):
        command += " --action-models " + ACTION_MODELS.get(bench["task"], "ACTION=DIR,...")
    judge = bench.get("judge", "truth")
    return command + ("" if judge == "truth" else f" --judge {judge}")


def optimizer_benchmark(directory: Path, root: Path) -> dict:
    """Table 3 of one benchmark directory: its rows (of one setting), entries, budget and table."""
    try:
        label = str(directory.relative_to(root))
    except ValueError:
        label = str(directory)
    slug = "".join(c if c.isalnum() else "-" for c in directory.name).strip("-") or "optimizers"
    csv_path = directory / "runs.csv"
    result = {"directory": label, "slug": slug, "rows": [], "entries": [], "missing": None, "error": None,
              "plot": None, "plot_error": None, "dropped": 0}
    try:
        rows = read_benchmark(csv_path)
    except (ValueError, OSError, csv.Error) as exc:  # a CSV of another version: say so, keep the section
        rows = []
        result["error"] = str(exc)
    if not rows:  # the command that makes it: the default Table 3, or the assembly's
        task = "assembly" if "assembly" in directory.name else "peg-in-hole"
        command = f"tasktune bench optimizers --model models/position --out {label}"
        if task != "peg-in-hole":
            command = f"tasktune bench optimizers --task {task} --out {label}"
        result["missing"] = Missing(f"{label}/runs.csv", command, "Table 3 (the optimizer benchmark)").as_dict()
        result["command"] = command
        return result
    settings = Counter((r["task"], r["task_hash"], r["budget"], r["scenario_seed"]) for r in rows)
    (task, task_hash, budget, scenario_seed), _ = settings.most_common(1)[0]
    kept = [r for r in rows if (r["task"], r["task_hash"], r["budget"], r["scenario_seed"]) ==
            (task, task_hash, budget, scenario_seed)]
    entries = entry_order(directory, kept)
    budget = int(budget)
    markdown = summary_table(kept, entries, budget)
    table = markdown_table(markdown)
    runs = len({r["run"] for r in kept})
    judge = row_judge(kept[0])
    command = rerun_command({"task": task, "runs": runs, "budget": budget, "scenario_seed": scenario_seed,
                             "directory": label, "judge": judge}, entries)
    result.update(judge=judge, rows=kept, entries=entries, budget=budget, task=task, scenario_seed=scenario_seed, runs=runs,
                  markdown=markdown, header=table["header"], table=table["rows"], notes=table["notes"],
                  dropped=len(rows) - len(kept), command=command)
    return result


# ----------------------------------------------------------------------------- section IV-C


def _scenario(row: dict) -> tuple:
    return row["scenario_seed"], row["task_hash"], row["vision_error"], row["programming_error"]


# Where tasktune's saving over the paper's hill climber comes from: each step changes one thing, on the
# same scenarios (for the assembly the optimizer and the stages come together: no BOBYQA by actions runs).
DECOMPOSITION = {
    "peg-in-hole": [("the paper's TOF hill climber", "hill-climb"), ("the optimizer: BOBYQA", "bobyqa"),
                    ("the decomposition: by stages (a place stage told the squared distance)", "bobyqa:stages"),
                    ("the learning: the Position model's warm start", "rl+bobyqa:stages")],
    "assembly": [("the TOF hill climber by actions", "hill-climb:actions"),
                 ("the optimizer: BOBYQA by actions", "bobyqa:actions"),
                 ("the decomposition: by stages (a pick told the grasp's squared distance, a place its seat's)",
                  "bobyqa:stages"),
                 ("the learning: the parts' insertion models", "parts+bobyqa:stages")],
}


def decomposition(bench: dict) -> dict:
    """The saving step by step: per step the median executions, the paired per-scenario ratio to the step
    before (median, 95 % interval) and its share of the whole saving, by logs of the medians' ratios
    (shares of a product add up). Missing entries leave the chain, with the command that adds them."""
    chain = DECOMPOSITION.get(bench.get("task"), [])
    rows, budget = bench["rows"], bench.get("budget")
    by_entry = {entry: {r["run"]: r for r in rows if r["optimizer"] == entry} for _, entry in chain}
    present = [(label, entry) for label, entry in chain if by_entry[entry]]
    absent = [entry for _, entry in chain if not by_entry[entry]]
    steps, previous = [], None
    for label, entry in present:
        median = float(np.median(_counts(list(by_entry[entry].values()), "executions_to_success", budget)))
        step = {"label": label, "entry": entry, "median": median, "ratio": None, "interval": None, "share": None}
        if previous is not None:
            pair = _paired(by_entry[entry], by_entry[previous["entry"]], budget)
            if pair is not None:
                step["ratio"] = 1 - pair["paired_median"]  # ours / theirs, per scenario
                step["interval"] = [1 - pair["paired_interval"][1], 1 - pair["paired_interval"][0]]
        steps.append(step)
        previous = step
    total = np.log(steps[0]["median"] / steps[-1]["median"]) if len(steps) > 1 else 0.0
    for before, step in zip(steps, steps[1:]):
        step["share"] = float(np.log(before["median"] / step["median"]) / total) if total > 0 else None
    return {"steps": steps, "absent": absent, "command": rerun_command(bench, absent) if absent else None,
            "saving": float(1 - steps[-1]["median"] / steps[0]["median"]) if len(steps) > 1 else None}


def _paired(mine: dict, reference: dict, budget: int) -> dict | None:
    """An entry's processes against a reference's on the same scenarios (run index and errors): success
    rates, medians, means, the efficiencies 1 - ours / theirs, and the paired one with its 95 % interval."""
    runs = sorted((k for k in mine if k in reference and _scenario(mine[k]) == _scenario(reference[k])), key=int)
    if not runs:
        return None
    ours = _counts([mine[k] for k in runs], "executions_to_success", budget)
    theirs = _counts([reference[k] for k in runs], "executions_to_success", budget)
    per = 1.0 - ours / theirs
    return {
        "scenarios": len(runs), "reference_entry": reference[runs[0]]["optimizer"],
        "success_rate": float(np.mean([mine[k]["success"] == "True" for k in runs])),
        "reference_success_rate": float(np.mean([reference[k]["success"] == "True" for k in runs])),
        "median": float(np.median(ours)), "reference_median": float(np.median(theirs)),
        "mean": float(ours.mean()), "reference_mean": float(theirs.mean()),
        "efficiency_median": float(1.0 - np.median(ours) / np.median(theirs)),
        "efficiency_mean": float(1.0 - ours.mean() / theirs.mean()),
        "paired_median": float(np.median(per)), "paired_mean": float(per.mean()),
        "paired_interval": [float(v) for v in median_interval(per)],
        "fewer": int((ours < theirs).sum()), "equal": int((ours == theirs).sum()), "more": int((ours > theirs).sum()),
    }


def efficiency(bench: dict, table2_rows: list[dict] | None = None, measured: dict | None = None) -> dict:
    """Section IV-C on one benchmark: each RL or hybrid entry against the TOF hill climber
    (`hill-climb`, joint: Algorithm 1) on the same scenarios (same run index, same programming and
    vision errors). Counted: executions to full success of each optimization process; a process that
    never succeeded counts as the budget (as in Table 3)."""
    rows, budget = bench["rows"], bench.get("budget")
    reference_entry = TASK_REFERENCES.get(bench.get("task"), REFERENCE)
    out = {"reference": reference_entry, "paper": paper.EFFICIENCY, "paper_text": paper.EFFICIENCY_TEXT,
           "budget": budget, "comparisons": [], "best": None, "missing": None, "not_applicable": None}
    reference = {r["run"]: r for r in rows if r["optimizer"] == reference_entry}
    candidates = [e for e in bench["entries"] if is_rl_entry(e)]
    if not rows:
        return out
    if not reference and not candidates:  # an ablation of training-free entries: nothing is missing from it
        out["not_applicable"] = ("no TOF hill climber and no RL or hybrid entry here: these entries are set "
                                 "against each other in the table above, and against the task's own benchmark")
        return out
    if not reference or not candidates:
        lacking = [] if reference else [reference_entry]
        lacking += [] if candidates else [TASK_HYBRIDS.get(bench.get("task"), "rl+bobyqa:stages")]
        out["missing"] = Missing(f"{' and '.join(lacking)} in {bench['directory']}/runs.csv",
                                 rerun_command(bench, lacking),
                                 "the comparison needs the TOF hill climber and an RL or hybrid entry").as_dict()
        return out
    free = [e for e in bench["entries"] if not is_rl_entry(e) and e != reference_entry]
    medians = {e: np.median(_counts([r for r in rows if r["optimizer"] == e], "executions_to_success", budget))
               for e in free}
    out["training_free"] = min(free, key=medians.get) if free else None  # the RL's own share is against it
    training_free = {r["run"]: r for r in rows if r["optimizer"] == out["training_free"]}
    for entry in candidates:
        mine = {r["run"]: r for r in rows if r["optimizer"] == entry}
        comparison = _paired(mine, reference, budget)
        if comparison is None:
            continue
        comparison["entry"] = entry
        comparison["against_training_free"] = _paired(mine, training_free, budget)
        out["comparisons"].append(comparison)
    if out["comparisons"]:
        out["best"] = min(out["comparisons"], key=lambda c: (c["median"], c["mean"]))
    # The paper's own way: a trained model's steps per process (Table 2) against the hill climber's
    # executions. Not on the same scenarios: each model's evaluation episodes are its own.
    tof_median = float(np.median(_counts(list(reference.values()), "executions_to_success", budget)))
    models = []
    for name, r in (measured or {}).items():
        for where, prefix in (("fictitious", ""), ("PyBullet", "sim_")):
            key = f"{prefix}required_steps_median"
            if r.get(key) is not None:
                success = r.get(f"{prefix}success_rate")
                capped = r.get(f"{prefix}required_steps_median_counting_failures")
                vision = False if where == "fictitious" else bool(r.get("sim_vision_error"))
                models.append({"model": name, "where": where, "steps": float(r[key]), "success_rate": success,
                               "success": rate_cell(success, r.get(f"{prefix}episodes")), "vision_errors": vision,
                               "efficiency": 1.0 - float(r[key]) / tof_median,
                               "steps_counting_failures": capped,
                               "efficiency_counting_failures": None if capped is None else
                               1.0 - float(capped) / tof_median})
    out["models"] = models
    out["reference_median_all"] = tof_median
    return out


# ----------------------------------------------------------------------------- other artefacts


PRODUCTION = paths.RESULTS / "production"
# (title, the report's JSON, the command that makes it, a picture the benchmark draws beside it or None)
OTHER_REPORTS = [
    ("Production: tuning once against the spiral search every cycle", PRODUCTION / "production.json",
     "tasktune bench production", PRODUCTION / "robot-time.png"),
    ("How hard each model's environment is: baselines that learned nothing", paths.RESULTS / "baselines.json",
     "tasktune bench baselines --sim --workers 2", None),
    ("Required steps in four conditions: fictitious and PyBullet, with and without vision errors",
     paths.RESULTS / "conditions.json", "tasktune bench conditions --sim-episodes 100", None),
    ("One execution: speed and physics agreement", paths.SIM_JSON, "tasktune bench sim", None),
    ("Simulator faults: the soak test", paths.SOAK_JSON, "tasktune bench soak --executions 10000", None),
    ("A standard client: RL Zoo", paths.ZOO / "report.json", "tasktune bench zoo", None),
    ("A standard client: RL Zoo's SAC, from the same typed hyperparameters", paths.ZOO_SAC / "report.json",
     "tasktune bench zoo --algo sac", None),
    ("Ablation: RL Zoo on the raw eq. (6), without the reward offset", paths.ZOO_RAW_EQ6 / "report.json",
     f"tasktune bench zoo --reward-offset 0 --out {paths.ZOO_RAW_EQ6}", None),
    ("Ablations: each model's design choice against a control trained with the shipped hyperparameters",
     paths.ABLATIONS / "ablations.json", "tasktune bench ablations", paths.ABLATIONS / "ablations.png"),
    ("Table 2 over training seeds: each model trained again with seeds 0, 1 and 2", paths.SEEDS / "seeds.json",
     "tasktune bench seeds", paths.SEEDS / "seeds.png"),
    ("The assembly's difficulty order: what makes each insertion hard here", paths.DIFFICULTY_JSON,
     "tasktune bench difficulty", None),
    ("The generalist insertion model on task files it never saw (the paper's future work)",
     paths.RESULTS / "generalist.json", "tasktune bench generalist", None),
    ("Force recordings: wall time", paths.RECORDINGS_JSON, "tasktune bench record", None),
    ("The observable judge against the truth judge", paths.RESULTS / "judges.json", "tasktune bench judges", None),
    ("Transfer: PyBullet's answers in franka-sim (franky-sim's MuJoCo, through franky)",
     paths.RESULTS / "transfer" / "transfer.json", "tasktune bench transfer", None),
]


PROBES = paths.RESULTS / "probes"


def probe_rows(root: Path) -> list[dict]:
    """Each training kept under probes/ (a lever tried and not shipped), against the shipped hyperparameters
    and the same seed's shipped-settings training (seeds/MODEL/sS), from the evaluations it ships."""
    rows = []
    for evaluations in sorted((root / PROBES).glob("**/evaluations.npz")):
        run = evaluations.parent
        config = from_file(yaml.safe_load((run / "config.yaml").read_text()), str(run / "config.yaml")).model_dump()
        shipped = load_hyperparameters(config["model"]).model_dump()
        changed = [f"{k}: {v}" for k, v in config["env_kwargs"].items() if shipped["env_kwargs"].get(k) != v]
        changed += [f"{k}: {v}" for k, v in config.items()
                    if k not in ("model", "seed", "env_kwargs", "total_timesteps") and shipped.get(k) != v]
        summary = learning_summary(run)
        steps, rates = summary["eval_timesteps"], summary["eval_success_rate"]
        learned = summary["learning_steps"]
        control = root / paths.SEEDS / config["model"] / f"s{config['seed']}"
        control_at = {}
        if (control / "evaluations.npz").is_file():
            c = learning_summary(control)
            control_at = dict(zip(c["eval_timesteps"], c["eval_success_rate"]))
        rows.append({
            "probe": str(run.relative_to(root / PROBES)), "model": config["model"], "seed": config["seed"],
            "changed": ", ".join(changed) or "none (the shipped settings)",
            "trained": f"{steps[-1]:,}" + ("" if steps[-1] >= config["total_timesteps"]
                                           else f" of {config['total_timesteps']:,} (stopped)"),
            "learning_steps": f"{learned:,}" if learned else f"> {steps[-1]:,}",
            "last": percent(rates[-1]), "best": percent(max(rates)),
            "control_last": percent(control_at[steps[-1]]) if steps[-1] in control_at else "-"})
    return rows


def probes_section(root: Path) -> dict:
    rows = probe_rows(root)
    lines = ["| probe | model | seed | changed | steps trained | learning steps | success at the last evaluation | "
             "best evaluation | the same seed with the shipped settings, at that step |",
             "|---|---|---|---|---|---|---|---|---|"]
    lines += [f"| {r['probe']} | {r['model']} | {r['seed']} | {r['changed']} | {r['trained']} | "
              f"{r['learning_steps']} | {r['last']} | {r['best']} | {r['control_last']} |" for r in rows]
    lines += ["", "Each probe's own evaluations (100 fresh episodes of its model's environment every eval_freq steps), "
              "as `tasktune train MODEL --seed S --set KEY=VALUE --out benchmarks/results/probes/NAME/sS` wrote them; "
              "changed: what its config.yaml sets apart from hyperparams.yaml. Learning steps: the first evaluation "
              "from which every later one succeeded fully. The control: bench seeds' training of the same model "
              "and seed."]
    section = {"title": "Probes: levers tried and not shipped, with their evaluations", "path": str(PROBES),
               "command": "tasktune train MODEL --seed S --set KEY=VALUE", "missing": None, "picture_source": None,
               "picture": None}
    return section | markdown_table("\n".join(lines)) if rows else section | {"blocks": []}


def other_reports(root: Path) -> tuple[list[dict], list[Missing]]:
    sections, missing = [], []
    for title, path, command, picture in OTHER_REPORTS:
        data = read_json(root / path)
        section = {"title": title, "path": str(path), "command": command, "missing": None, "blocks": [],
                   "picture_source": root / picture if picture and (root / picture).is_file() else None,
                   "picture": None}
        if isinstance(data, dict) and isinstance(data.get("markdown"), str):
            section.update(markdown_table(data["markdown"]))
        else:
            hint = Missing(str(path), command)
            missing.append(hint)
            section["missing"] = hint.as_dict()
        sections.append(section)
    return sections + [probes_section(root)], missing


def recordings(root: Path) -> tuple[list[dict], list[Missing]]:
    """The force recordings (HDF5): points done and simulation time, from their headers."""
    found: dict[str, Path] = {}
    for base in RECORDING_DIRS:
        for path in sorted((root / base).glob("*.h5")):
            found.setdefault(path.name, path)
    rows, missing = [], []
    blank = {"path": None, "kind": "?", "task": None, "points": None, "done": None, "axes": "", "simulation_time": "-",
             "dimensions": None, "paper": "-", "missing": None, "error": None}
    for kind, paper_time in PAPER_RECORDINGS.items():
        if f"peg-in-hole-{kind}.h5" not in found:
            hint = Missing(f"recordings/peg-in-hole-{kind}.h5", f"tasktune record {kind} --workers 2",
                           f"the {kind} force recording")
            missing.append(hint)
            rows.append({**blank, "name": f"peg-in-hole-{kind}.h5", "kind": kind, "missing": hint.as_dict(),
                         "paper": paper_time})
    for name, path in sorted(found.items()):
        row = {**blank, "name": name, "path": path}
        try:
            with open_recording(path) as f:
                header = read_header(f, str(path))
                done = f["done"][:]
                wall = f["wall_time"][:]
            row.update(kind=header.kind, task=header.task, points=int(header.grid.size), done=int(done.sum()),
                       axes=", ".join(header.grid.parameters), simulation_time=_minutes(float(wall[done].sum())),
                       dimensions=len(header.grid.parameters),
                       paper=PAPER_RECORDINGS.get(header.kind, "-") if header.task == "peg-in-hole" else "-")
        except (TaskTuneError, OSError, KeyError, ValueError) as exc:  # an unreadable file: its row says so
            row.update(kind="?", error=f"{exc.__class__.__name__}: {exc}", paper="-")
        rows.append(row)
    return rows, missing
