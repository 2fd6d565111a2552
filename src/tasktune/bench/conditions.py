"""`tasktune bench conditions`: every model's success and required steps in the four conditions a reviewer
asks for, its fictitious env and its PyBullet twin, each with and without vision errors, with every failed
episode counted at the episode cap (and, the paper's way, the successes only, beside it).

Three of the four are Table 2's own (rl.json: the fictitious env in both conditions, PyBullet in the one the
model was trained for); this measures the fourth, PyBullet in the other condition, on as many seeded episodes
as rl.json's PyBullet figure (the same seeds), and writes the four side by side. A model already measured
with those episodes is read, not measured again, so an interrupted run resumes."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ..errors import TaskTuneError
from ..paths import MODELS, RESULTS, RL_JSON
from ..rl.evaluate import evaluate
from ..rl.ids import EVALUATION_SEED
from .intervals import number, rate_cell
from .rl_models import measured_in_pybullet
from .trainings import each_done

OUT = RESULTS / "conditions.json"
SEED = EVALUATION_SEED  # the models' own evaluation episodes, as bench rl measured them in PyBullet
FIGURES = ("success_rate", "required_steps_median", "required_steps_median_counting_failures", "step_cap")


def from_table_2(row: dict[str, Any]) -> list[dict[str, Any]]:
    """The three conditions rl.json measured, as condition records."""
    fictitious_cap = row["step_cap"]
    return [
        {"where": "fictitious", "vision_error": False, "episodes": row["episodes"], "success_rate": row["success_rate"],
         "required_steps_median": row["required_steps_median"], "step_cap": fictitious_cap,
         "required_steps_median_counting_failures": row["required_steps_median_counting_failures"]},
        {"where": "fictitious", "vision_error": True, "episodes": row["episodes"],
         "success_rate": row["success_rate_with_vision_error"],
         "required_steps_median": row["vision_required_steps_median"], "step_cap": fictitious_cap,
         "required_steps_median_counting_failures": row["vision_required_steps_median_counting_failures"]},
        {"where": "PyBullet", "vision_error": bool(row["sim_vision_error"]), "episodes": row["sim_episodes"],
         "success_rate": row["sim_success_rate"], "required_steps_median": row["sim_required_steps_median"],
         "step_cap": row["sim_step_cap"],
         "required_steps_median_counting_failures": row["sim_required_steps_median_counting_failures"]},
    ]


def other_condition(run_dir: str, episodes: int, vision_error: bool) -> dict[str, Any]:
    """The model in its PyBullet twin with vision errors on or off (a worker's call)."""
    result = evaluate(Path(run_dir), episodes=episodes, seed=SEED, sim=True, vision_error=vision_error)
    return {"where": "PyBullet", "vision_error": vision_error, "episodes": episodes,
            **{key: result[key] for key in FIGURES}}


def run_conditions(models: list[str] | None = None, sim_episodes: int | None = None, workers: int = 2,
                   root: Path = MODELS, out: Path = OUT, rl_json: Path = RL_JSON,
                   progress: bool = True) -> dict[str, Any]:
    """`sim_episodes`: PyBullet episodes in the other condition; by default as many as rl.json's, on the same
    seeds, and fewer are the first of those."""
    table_2 = measured_in_pybullet(rl_json)
    names = list(table_2) if models is None else models
    unknown = [name for name in names if name not in table_2]
    if unknown:
        raise TaskTuneError(f"--models: '{unknown[0]}' has no PyBullet figure in {rl_json} "
                            f"(measured there: {', '.join(table_2)})")
    old = {r["model"]: r for r in json.loads(out.read_text())["rows"]} if out.is_file() else {}
    rows = {name: r for name, r in old.items() if name not in names or _current(r, table_2[name], sim_episodes)}
    todo = [name for name in names if name not in rows]
    calls = [(str(root / name), sim_episodes or table_2[name]["sim_episodes"], not table_2[name]["sim_vision_error"])
             for name in todo]
    for k, fourth in each_done(f"models in PyBullet ({len(names) - len(todo)} of {len(names)} already done)",
                               other_condition, calls, workers, progress):
        name = todo[k]
        rows[name] = {"model": name, "conditions": sorted(from_table_2(table_2[name]) + [fourth], key=_order)}
        _write(out, rows, table_2)  # each model as it finishes: an interruption keeps every one written
    return _write(out, rows, table_2)


def _current(row: dict[str, Any], measured: dict[str, Any], episodes: int | None) -> bool:
    """A row made from the rl.json row as it is now (its three conditions), its fourth on the episodes asked."""
    three = from_table_2(measured)
    fourth = [c for c in row["conditions"] if c not in three]
    return (all(c in row["conditions"] for c in three) and len(fourth) == 1
            and fourth[0]["episodes"] == (episodes or measured["sim_episodes"]))


def _order(condition: dict[str, Any]) -> tuple[bool, bool]:
    return condition["where"] == "PyBullet", condition["vision_error"]


def _write(out: Path, rows: dict[str, dict[str, Any]], table_2: dict[str, dict[str, Any]]) -> dict[str, Any]:
    ordered = [rows[name] for name in table_2 if name in rows] + [r for n, r in rows.items() if n not in table_2]
    report = {"seed": SEED, "rows": ordered}
    report["markdown"] = markdown(report)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=1))
    return report


def cell(condition: dict[str, Any]) -> str:
    """'97 % [94, 99]: 4 (4 of the successes)'."""
    return (f"{rate_cell(condition['success_rate'], condition['episodes'])}: "
            f"{condition['required_steps_median_counting_failures']:g} "
            f"({number(condition['required_steps_median'])} of the successes)")


def markdown(report: dict[str, Any]) -> str:
    lines = ["| model | fictitious, no vision errors | fictitious, vision errors | PyBullet, no vision errors | "
             "PyBullet, vision errors | PyBullet episodes |", "|---|---|---|---|---|---|"]
    for r in report["rows"]:
        by = {(c["where"], c["vision_error"]): c for c in r["conditions"]}
        cells = [cell(by[key]) if key in by else "-" for key in
                 (("fictitious", False), ("fictitious", True), ("PyBullet", False), ("PyBullet", True))]
        episodes = {c["episodes"] for c in r["conditions"] if c["where"] == "PyBullet"}
        lines.append(f"| {r['model']} | " + " | ".join(cells) + f" | {', '.join(map(str, sorted(episodes)))} |")
    lines += ["", "Each cell: the success rate with its Wilson 95 % interval, then the median of the required steps "
              "with every failed episode counted at the episode cap (20 steps, 21 where the first look costs an "
              "execution), and in brackets the paper's way, the median of the successful episodes only. The "
              "fictitious env: 500 seeded episodes per condition, and PyBullet in the condition the model was "
              "trained for, are Table 2's (rl.json); PyBullet in the other condition is measured here on the same "
              f"seeded episodes (seed {report['seed']} onwards). The Position models are trained without vision "
              "errors, which they cannot see; the force models with them."]
    return "\n".join(lines)
