"""A shipped benchmark reproduces: rows of benchmarks/results/ rerun from this checkout give the same
executions, outcomes and best reward, to the last digit written (only the wall times may differ). With
the locked install (test_install.py), this is what a colleague's fresh clone gets next year."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from tasktune.bench.optimizers import run_benchmark

RESULTS = Path(__file__).resolve().parents[1] / "benchmarks" / "results"
TIMING = ("wall_time_s", "wall_time_to_success_s")


def shipped(directory: str, entry: str, runs: int) -> list[dict]:
    with open(RESULTS / directory / "runs.csv") as f:
        rows = [r for r in csv.DictReader(f) if r["optimizer"] == entry and int(r["run"]) < runs]
    return sorted(rows, key=lambda r: int(r["run"]))


@pytest.mark.parametrize("directory, task, entry, runs", [
    ("optimizers", "peg-in-hole", "bobyqa:stages", 2),
    ("optimizers", "peg-in-hole", "hill-climb", 2),
    ("optimizers-assembly", "assembly", "bobyqa:stages", 1),
])
def test_shipped_benchmark_rows_rerun_bit_for_bit(directory, task, entry, runs, tmp_path):
    expected = shipped(directory, entry, runs)
    assert len(expected) == runs, f"{directory}/runs.csv has no {runs} rows of {entry}"
    budget, seed = int(expected[0]["budget"]), int(expected[0]["scenario_seed"])
    run_benchmark([entry], runs=runs, budget=budget, seed=seed, workers=1, out=tmp_path, task_name=task,
                  progress=False)
    with open(tmp_path / "runs.csv") as f:
        rerun = sorted(csv.DictReader(f), key=lambda r: int(r["run"]))
    strip = lambda rows: [{k: v for k, v in r.items() if k not in TIMING} for r in rows]  # noqa: E731
    assert strip(rerun) == strip(expected)
