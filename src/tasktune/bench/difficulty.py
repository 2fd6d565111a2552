"""`tasktune bench difficulty`: what makes each of the assembly's insertions hard here, beside the paper's
order (its hexagon needs four times the container's and the lid's learning steps: the report's Table 2).

Two properties of each part's shipped 1 mm insertion recording, and its model's measured figures: over its
training seeds (seeds.json: the order itself, which one training can misstate) and the shipped model's (rl.json):
- the success region: how many square millimetres of offsets seat the part, and how far their centre lies
  from the nominal offset (an off-centre region is one the programmed parameters start beside);
- what one look tells: the offset of the recorded point whose wrench history, in the features the force
  models observe, is nearest to each point's own (leave one out), against the true offset. A small error
  means the wrench of one execution says where the part is; a large one, that different offsets feel alike.
Reads files only (a second or two).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from ..forces.field import ForceField
from ..paths import RL_JSON, SEEDS
from ..rl.force_envs import HISTORY_LENGTH, wrench_features
from ..rl.in_hand import shipped_recording
from .intervals import rate_cell, spread_text, steps_text

# part -> its recording (task, kind) and its model; the peg's insertion for scale
PARTS = {"container": ("assembly", "container-insertion", "assembly-container-insertion"),
         "hexagon": ("assembly", "hexagon-insertion", "assembly-hexagon-insertion"),
         "lid": ("assembly", "lid-insertion", "assembly-lid-insertion"),
         "peg-in-hole's peg": ("peg-in-hole", "insertion", "insertion-forces")}


ROWS_AT_ONCE = 64  # grid points whose distances to all others are computed together
CONFUSED_MM = 1.5  # a nearest wrench farther than the 8 adjacent points of the 1 mm grid: offsets that feel alike


def look_features(field: ForceField) -> np.ndarray:
    """Every grid point's wrench histories as a force model sees them (force_envs.wrench_features, noise-free)."""
    return wrench_features(field, *field.at(field.grid.offsets()), HISTORY_LENGTH)


def one_look_error(field: ForceField) -> np.ndarray:
    """Per grid point, how far (m) the offset of its nearest neighbour in wrench features lies from its own."""
    features, offsets = look_features(field), field.grid.offsets()
    nearest = np.empty(len(features), dtype=int)
    for start in range(0, len(features), ROWS_AT_ONCE):  # all pairs at once: 4 GB for a 1,600-point grid
        block = features[start:start + ROWS_AT_ONCE]
        distances = ((block[:, None, :] - features[None, :, :]) ** 2).sum(axis=-1)
        distances[np.arange(len(block)), np.arange(start, start + len(block))] = np.inf
        nearest[start:start + len(block)] = distances.argmin(axis=1)
    return np.linalg.norm(offsets[nearest] - offsets, axis=1)


def part_row(part: str, measured: dict[str, Any], seeds: dict[str, Any]) -> dict[str, Any]:
    task, kind, model = PARTS[part]
    measured, over_seeds = measured.get(model, {}), seeds.get(model, {})
    field = ForceField(shipped_recording(task, kind))
    step = field.grid.step
    success = field.outcomes["success"].astype(bool)
    error = one_look_error(field) * 1000
    return {
        "part": part, "model": model,
        "success_region_mm2": round(float(success.sum() * (step * 1000) ** 2), 1),
        "success_centre_mm": [round(float(v) * 1000, 2) for v in field.success_centre()],
        "one_look_error_median_mm": round(float(np.median(error)), 2),
        "one_look_confused": round(float(np.mean(error > CONFUSED_MM)), 3),
        "learning_steps": measured.get("learning_steps"),
        "success_with_vision_error": measured.get("success_rate_with_vision_error"),
        "episodes": measured.get("episodes"),
        "sim_success_rate": measured.get("sim_success_rate"), "sim_episodes": measured.get("sim_episodes"),
        "seeds": over_seeds.get("seeds"), "seeds_budget": over_seeds.get("steps"),
        "seeds_learning_steps": over_seeds.get("learning_steps"),
        "seeds_sim_success_rate": over_seeds.get("sim_success_rate"),
    }


def run_difficulty(root: Path = Path(".")) -> dict[str, Any]:
    rl = json.loads((root / RL_JSON).read_text()) if (root / RL_JSON).is_file() else {"models": []}
    measured = {r["model"]: r for r in rl["models"]}
    seeds_path = root / SEEDS / "seeds.json"
    seeds = {r["model"]: r for r in json.loads(seeds_path.read_text())["rows"]} if seeds_path.is_file() else {}
    rows = [part_row(part, measured, seeds) for part in PARTS]
    report = {"rows": rows}
    report["markdown"] = markdown(report)
    return report


def _rate(value, trials: int | None) -> str:
    return "-" if value is None else rate_cell(value, trials)


def markdown(report: dict[str, Any]) -> str:
    lines = ["| part | success region | its centre | one look: offset error, median / share confused | "
             "learning steps over seeds | PyBullet success over seeds | shipped model: learning steps | "
             "shipped model: success with vision errors, fictitious / PyBullet |",
             "|---|---|---|---|---|---|---|---|"]
    for r in report["rows"]:
        centre = ", ".join(f"{v:+.1f}" for v in r["success_centre_mm"])
        steps = f"{r['learning_steps']:,}" if r["learning_steps"] else "not reached"
        seeds = steps_text(r["seeds_learning_steps"], r["seeds_budget"]) if r["seeds_learning_steps"] else "-"
        lines.append(f"| {r['part']} | {r['success_region_mm2']:g} mm² | ({centre}) mm | "
                     f"{r['one_look_error_median_mm']:g} mm / {100 * r['one_look_confused']:.1f} % | {seeds} | "
                     f"{spread_text(r['seeds_sim_success_rate'], 100, ' %')} | {steps} | "
                     f"{_rate(r['success_with_vision_error'], r['episodes'])} / "
                     f"{_rate(r['sim_success_rate'], r['sim_episodes'])} |")
    lines.append("")
    lines.append("Success region: the offsets of the part's 1 mm insertion recording that seat it. One look: the "
                 "offset of the recorded point whose wrench history (the force models' features) is nearest to "
                 "each point's own, against the true offset; confused: farther than the adjacent points of the 1 mm grid. "
                 "Over seeds: the median over the model's training seeds, their range in brackets (seeds.json; "
                 "beyond the budget: never stayed at 100 %). The shipped model: rl.json, with Wilson 95 % intervals.")
    return "\n".join(lines)
