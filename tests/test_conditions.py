"""`tasktune bench conditions`: Table 2's three conditions (rl.json) beside PyBullet's fourth, measured: a
model trained with vision errors is executed in PyBullet without them, and still inserts the part."""

import json
from pathlib import Path

from cli_helpers import assert_one_line_error, json_output, tasktune_here

ROOT = Path(__file__).resolve().parents[1]
MODEL = "insertion-forces-cloned"  # the cheapest force model in PyBullet (a median of 2 executions)


def test_bench_conditions_measures_pybullet_in_the_other_condition_and_reads_a_finished_model(tmp_path):
    out = tmp_path / "conditions.json"
    args = ["bench", "conditions", "--models", MODEL, "--sim-episodes", "3", "--workers", "1", "--out", str(out)]
    report = json_output(tasktune_here(*args, "--json"))
    (row,) = report["rows"]
    table_2 = next(r for r in json.loads((ROOT / "benchmarks/results/rl.json").read_text())["models"]
                   if r["model"] == MODEL)
    by = {(c["where"], c["vision_error"]): c for c in row["conditions"]}
    assert list(by) == [("fictitious", False), ("fictitious", True), ("PyBullet", False), ("PyBullet", True)]
    assert by["fictitious", True]["success_rate"] == table_2["success_rate_with_vision_error"]
    assert by["PyBullet", True]["success_rate"] == table_2["sim_success_rate"]  # trained so: rl.json's
    measured = by["PyBullet", False]  # the fourth, measured now: no vision errors, the same seeds
    assert measured["episodes"] == 3 and measured["success_rate"] >= 2 / 3  # the part goes in
    assert measured["required_steps_median"] <= measured["required_steps_median_counting_failures"] <= 21
    assert f"| {MODEL} |" in report["markdown"]

    stored = json.loads(out.read_text())
    stored["rows"][0]["conditions"][2]["success_rate"] = 0.5  # a marker: a finished model is read, not measured
    out.write_text(json.dumps(stored))
    again = json_output(tasktune_here(*args, "--json"))
    assert again["rows"][0]["conditions"][2]["success_rate"] == 0.5
    assert_one_line_error(tasktune_here("bench", "conditions", "--models", "no-such-model", "--out", str(out)),
                          "--models: 'no-such-model' has no PyBullet figure")
