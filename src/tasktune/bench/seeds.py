"""`tasktune bench seeds`: a model's training repeated over seeds, so that its Table 2 figures are a median
with their range over seeds and not one seed's luck.

Every seed trains with the same hyperparameters and code (rl/hyperparams.yaml, at their steps unless
told fewer), then is measured as `tasktune bench rl` measures a model: learning steps (the first
evaluation from which every later one succeeded in every episode), success in fictitious episodes with
and without vision errors, and in PyBullet. Each seed's indices are kept beside its training, so an
interrupted benchmark measures only what is missing. Only what the report reads ships: each training's
config.yaml, evaluations.npz, training_summary.json and indices.json.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import TaskTuneError
from ..paths import SEEDS as OUT
from ..rl.hyperparams import load_hyperparameters, model_names
from .rl_models import model_indices, replace_rows
from .intervals import spread_text, steps_text, time_spread, time_text
from .trainings import Training, curve, in_workers, plot_curves, train_missing

INDICES = "indices.json"
# the figures summarized over seeds, with how each is read off a seed's indices
FIGURES = {
    "learning_steps": "learning steps (first evaluation from which every later one is 100 %)",
    "success_rate": "fictitious success, no vision error",
    "success_rate_with_vision_error": "fictitious success, vision errors",
    "required_steps_median_counting_failures": "fictitious required steps, no vision error, median",
    "vision_required_steps_median_counting_failures": "fictitious required steps, vision errors, median",
    "learning_time_s": "learning time (min)",
    "sim_success_rate": "PyBullet success",
    "sim_required_steps_median_counting_failures": "PyBullet required steps, median, failures at the cap",
}


def seed_dir(out: Path, model: str, seed: int) -> Path:
    return out / model / f"s{seed}"


def _indices(directory: Path, episodes: int, sim_episodes: int) -> dict[str, Any]:
    """A seed's Table 2 row, measured once for these episode counts and this training, kept beside it."""
    path = directory / INDICES
    trained = json.loads((directory / "training_summary.json").read_text()).get("timesteps")
    key = {"episodes": episodes, "sim_episodes": sim_episodes, "timesteps": trained}
    if path.is_file():
        kept = json.loads(path.read_text())
        if kept.get("measured_with") == key:
            return kept["row"]
    row = model_indices(directory, episodes, sim_episodes)
    path.write_text(json.dumps({"measured_with": key, "row": row}, indent=1))
    return row


def run_seeds(models: tuple[str, ...], seeds: tuple[int, ...] = (0, 1, 2), steps: int | None = None,
              episodes: int = 200, sim_episodes: int = 100, workers: int = 2, out: Path = OUT,
              progress: bool = True) -> dict[str, Any]:
    unknown = [m for m in models if m not in model_names()]
    if unknown:
        raise TaskTuneError(f"--models: unknown model '{unknown[0]}' (known: {', '.join(model_names())})")
    budgets = {m: steps or load_hyperparameters(m).total_timesteps for m in models}
    train_missing([Training(m, seed_dir(out, m, s), budgets[m], s) for m in models for s in seeds], workers, progress)
    keys = [(m, s) for m in models for s in seeds]
    measured = dict(zip(keys, in_workers("measurements", _indices, [
        (seed_dir(out, m, s), episodes, sim_episodes) for m, s in keys], workers, progress)))
    rows = [summarize(m, budgets[m], {s: measured[m, s] for s in seeds}, out) for m in models]
    report = {"seeds": list(seeds), "episodes": episodes, "sim_episodes": sim_episodes, "rows": _merged(out, rows)}
    report["markdown"] = markdown(report)
    (out / "seeds.json").write_text(json.dumps(report, indent=1))
    plot(report, out / "seeds.png")
    return report


def _merged(out: Path, rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The models measured now replace their old rows; the others' stay, so models can be run one by one."""
    path = out / "seeds.json"
    return replace_rows(json.loads(path.read_text())["rows"] if path.is_file() else [], rows)


def summarize(model: str, steps: int, per_seed: dict[int, dict[str, Any]], out: Path) -> dict[str, Any]:
    """A model's figures over its seeds: each seed's value, their median and range, the median seed (the one
    a model directory should ship), and the learning curves."""
    seeds = sorted(per_seed)
    row: dict[str, Any] = {"model": model, "steps": steps, "seeds": seeds,
                           "sim_episodes": per_seed[seeds[0]].get("sim_episodes", 0)}
    for figure in FIGURES:
        values = [per_seed[s].get(figure) for s in seeds]
        if figure == "learning_steps":  # a seed that never stayed at 100 % counts as beyond its budget
            values = [steps + 1 if v is None else v for v in values]
        if figure == "learning_time_s":  # a seed that never learned has no time: kept as None, ranked last
            row[figure] = time_spread(values)
            continue
        if any(v is None for v in values):
            continue
        row[figure] = {"values": values, "median": float(np.median(values)), "min": min(values), "max": max(values)}
    curves = [curve(seed_dir(out, model, s), steps) for s in seeds]
    row["curves"] = {"timesteps": curves[0][0], "success": [c[1] for c in curves]}
    row["median_seed"] = median_seed(seeds, per_seed, steps)
    return row


def median_seed(seeds: list[int], per_seed: dict[int, dict[str, Any]], steps: int) -> int:
    """The seed in the middle when seeds are ordered from worst to best: success in PyBullet (else with
    vision errors), then fewer learning steps."""
    def quality(seed: int) -> tuple[float, float]:
        row = per_seed[seed]
        success = row["sim_success_rate"] if "sim_success_rate" in row else row["success_rate_with_vision_error"]
        return success, -(row["learning_steps"] or steps + 1)
    ordered = sorted(seeds, key=quality)
    return ordered[(len(ordered) - 1) // 2]


def markdown(report: dict[str, Any]) -> str:
    lines = ["| model | steps | " + " | ".join(FIGURES.values()) + " | PyBullet episodes per seed | median seed |",
             "|---|---|" + "---|" * len(FIGURES) + "---|---|"]
    for r in report["rows"]:
        cells = [steps_text(r["learning_steps"], r["steps"])]
        cells += [spread_text(r.get(f), 100, " %") for f in ("success_rate", "success_rate_with_vision_error")]
        cells += [spread_text(r.get(f)) for f in ("required_steps_median_counting_failures",
                                                  "vision_required_steps_median_counting_failures")]
        cells.append(time_text(r.get("learning_time_s")))
        cells.append(spread_text(r.get("sim_success_rate"), 100, " %"))
        cells.append(spread_text(r.get("sim_required_steps_median_counting_failures")))
        cells.append(str(r["sim_episodes"]))
        lines.append(f"| {r['model']} | {r['steps']:,} | " + " | ".join(cells) + f" | {r['median_seed']} |")
    lines.append("")
    seeds = ", ".join(map(str, report["seeds"]))
    lines.append(f"The median over training seeds {seeds}, their range in brackets; fictitious success on "
                 f"{report['episodes']} fresh episodes, PyBullet on the row's episodes in each model's own "
                 "environment (vision errors for the force models, none for Position); required steps count failed "
                 "episodes at the step cap. Learning steps beyond the budget: never stayed at 100 %; learning time is "
                 "the wall time to the learning steps, \"not reached\" for a seed that never got there.")
    return "\n".join(lines)


def plot(report: dict[str, Any], path: Path) -> None:
    """Each model's learning curve over its seeds: the median, the range shaded."""
    plot_curves([(r["model"], [("median over seeds", r["curves"]["timesteps"], r["curves"]["success"])])
                 for r in report["rows"]], path)
