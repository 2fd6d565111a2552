"""`tasktune bench difficulty`: the success region is the recording's seated points, and "one look" measures
whether a wrench tells the offset: a recorded wrench does (its nearest wrench is an adjacent point), a wrench
that does not depend on the offset does not."""

import copy
import json
from pathlib import Path

import numpy as np

from cli_helpers import json_output, tasktune_here
from tasktune.bench.difficulty import CONFUSED_MM, one_look_error
from tasktune.bench.intervals import steps_text
from tasktune.forces.field import ForceField
from tasktune.forces.recording import summarize
from tasktune.rl.force_envs import shipped_recording

ROOT = Path(__file__).resolve().parents[1]


def test_the_recorded_wrench_tells_the_offset_and_a_constant_one_does_not():
    field = ForceField(shipped_recording("assembly", "container-insertion"))
    recorded = one_look_error(field) * 1000
    assert np.median(recorded) <= 1.0 + 1e-9 and np.mean(recorded > CONFUSED_MM) < 0.1

    constant = copy.copy(field)  # what the field gives at the correct position, wherever it is asked
    constant.__class__ = type("Constant", (ForceField,),
                              {"at": lambda self, offsets: field.at(np.zeros((len(offsets), 2)))})
    blind = one_look_error(constant) * 1000
    assert np.mean(blind > CONFUSED_MM) > 0.9  # every offset feels alike: the nearest wrench is anywhere


def test_bench_difficulty_reports_each_parts_seated_region_from_its_recording(tmp_path):
    out = tmp_path / "difficulty.json"
    report = json_output(tasktune_here("bench", "difficulty", "--out", str(out), "--json"))
    rows = {r["part"]: r for r in report["rows"]}
    assert set(rows) >= {"container", "hexagon", "lid"}
    for part in ("container", "hexagon", "lid"):
        seated = summarize(shipped_recording("assembly", f"{part}-insertion"))["outcomes"]["success"]
        assert rows[part]["success_region_mm2"] == seated * 1.0  # a 1 mm grid: one mm² per seated point
        assert rows[part]["model"] == f"assembly-{part}-insertion"
    assert out.is_file() and "| container |" in report["markdown"]
    # the order over training seeds, beside the shipped model's: one training can misstate it
    seeds = {r["model"]: r for r in json.loads((ROOT / "benchmarks/results/seeds/seeds.json").read_text())["rows"]}
    for part, row in rows.items():
        assert row["seeds_learning_steps"] == seeds[row["model"]]["learning_steps"], part
        assert row["seeds_sim_success_rate"] == seeds[row["model"]]["sim_success_rate"], part
        line = next(line for line in report["markdown"].splitlines() if line.startswith(f"| {part} |"))
        assert f"| {steps_text(row['seeds_learning_steps'], seeds[row['model']]['steps'])} |" in line, part
