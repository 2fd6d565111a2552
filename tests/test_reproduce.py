"""A shipped benchmark reproduces: rows of benchmarks/results/ rerun from this checkout give the same
executions, outcomes and best reward, to the last digit written (only the wall times may differ). With
the locked install (test_install.py), this is what a colleague's fresh clone gets next year."""

from __future__ import annotations

import csv
import shutil
from pathlib import Path

import pytest

from tasktune.bench.optimizers import ADDED_LATER, run_benchmark
from tasktune.bench.rows import models_fingerprint
from tasktune.cell.registry import CellChoice
from tasktune.errors import TaskTuneError
from tasktune.optim.plan import parse_entry, plan
from tasktune.spec.loader import load_task
from tasktune.spec.scenario import scenarios

RESULTS = Path(__file__).resolve().parents[1] / "benchmarks" / "results"
TIMING = ("wall_time_s", "wall_time_to_success_s")


def shipped(directory: str, entry: str, runs: int) -> list[dict]:
    with open(RESULTS / directory / "runs.csv") as f:
        rows = [r for r in csv.DictReader(f) if r["optimizer"] == entry and int(r["run"]) < runs]
    return sorted(rows, key=lambda r: int(r["run"]))


@pytest.mark.parametrize("directory, task, entry, runs", [
    ("optimizers", "peg-in-hole", "bobyqa:stages", 2),
    ("optimizers", "peg-in-hole", "hill-climb", 1),
    ("optimizers-assembly", "assembly", "bobyqa:stages", 1),
    ("optimizers-centred-pick", "examples/peg-in-hole-centred-pick.yaml", "bobyqa:stages", 2),  # a task file
])
def test_shipped_benchmark_rows_rerun_bit_for_bit(directory, task, entry, runs, tmp_path, monkeypatch):
    monkeypatch.chdir(RESULTS.parents[1])  # a task file's path, as its rows name it, is the repository's
    expected = shipped(directory, entry, runs)
    assert len(expected) == runs, f"{directory}/runs.csv has no {runs} rows of {entry}"
    budget, seed = int(expected[0]["budget"]), int(expected[0]["scenario_seed"])
    run_benchmark([entry], runs=runs, budget=budget, seed=seed, workers=1, out=tmp_path, task_name=task,
                  progress=False)
    with open(tmp_path / "runs.csv") as f:
        rerun = sorted(csv.DictReader(f), key=lambda r: int(r["run"]))
    # columns added after a row was written are empty in it: compared where the shipped row has them
    written = [{k for k, v in r.items() if k not in TIMING and not (k in ADDED_LATER and v == "")} for r in expected]
    assert [{k: r[k] for k in keys} for r, keys in zip(rerun, written)] == \
        [{k: r[k] for k in keys} for r, keys in zip(expected, written)]


def test_a_benchmark_run_adds_its_entries_to_the_table_and_keeps_one_judge_per_directory(tmp_path):
    """A run of one more entry into a directory keeps the earlier entries in table.md; rows of another
    judge are refused there (they would be read as this directory's)."""
    for entry in ("random:stages", "hill-climb:stages"):
        run_benchmark([entry], runs=1, budget=3, workers=1, out=tmp_path, progress=False)
    table = (tmp_path / "table.md").read_text()
    assert "| random:stages | 1 |" in table and "| hill-climb:stages | 1 |" in table
    rows = list(csv.DictReader((tmp_path / "runs.csv").read_text().splitlines()))
    assert [r["judge"] for r in rows] == ["truth", "truth"]
    assert all(float(r["cycle_time_s"]) > 0 for r in rows)
    with pytest.raises(TaskTuneError, match="judged by 'truth'"):
        run_benchmark(["random:stages"], runs=1, budget=3, workers=1, out=tmp_path, progress=False,
                      cell=CellChoice.of("pybullet", "observable"))


def test_rows_of_a_model_shipped_again_are_measured_again_and_the_same_model_s_are_reused(tmp_path):
    """A benchmark row names the content of the models it was measured with: a rerun with the very same
    model reuses the row (the file untouched); once the model changes (here its config.yaml) the row is
    measured again and replaces the old one, and a row that uses no model is kept as it was."""
    model = tmp_path / "model"
    shutil.copytree(RESULTS.parents[1] / "models" / "position", model)
    out, entries = tmp_path / "bench", [f"rl@{model}+bobyqa:stages", "random:stages"]

    def rows() -> dict[str, dict]:
        return {r["optimizer"]: r for r in csv.DictReader((out / "runs.csv").read_text().splitlines())}

    run_benchmark(entries, runs=1, budget=3, workers=1, out=out, progress=False)
    before, text = rows(), (out / "runs.csv").read_text()
    assert len(before[entries[0]]["models"]) == 16 and before["random:stages"]["models"] == ""
    run_benchmark(entries, runs=1, budget=3, workers=1, out=out, progress=False)
    assert (out / "runs.csv").read_text() == text  # nothing executed again: the wall times would differ
    with open(model / "config.yaml", "a") as f:
        f.write("# shipped again\n")
    run_benchmark(entries, runs=1, budget=3, workers=1, out=out, progress=False)
    after = rows()
    assert len((out / "runs.csv").read_text().splitlines()) == 3  # the header and one row per entry
    assert after[entries[0]]["models"] not in ("", before[entries[0]]["models"])
    assert after["random:stages"] == before["random:stages"]


def test_a_lookup_entry_is_fingerprinted_by_the_recordings_it_reads_not_by_its_name(tmp_path):
    """`nearest@NAME` proposes from NAME's recordings: its rows must be measured again when a recording is
    made again, though the name stays; a file counts by its bytes, wherever it lies."""
    task = load_task("peg-in-hole")
    spec = plan(task, "peg-in-hole", parse_entry("nearest@insertion-forces+bobyqa:stages"),
                scenarios(task, 1, 0)[0], seed=0)
    recordings = [Path(ref) for ref in spec.model_refs if ref.endswith(".h5")]
    assert [p.name for p in recordings] == ["peg-in-hole-insertion.h5"] and recordings[0].is_file()
    copy = tmp_path / "elsewhere" / recordings[0].name
    copy.parent.mkdir()
    shutil.copy(recordings[0], copy)
    settings = [ref for ref in spec.model_refs if not ref.endswith(".h5")]
    assert models_fingerprint([str(copy), *settings]) == models_fingerprint(spec.model_refs)
    with open(copy, "ab") as f:
        f.write(b"\0")  # recorded again
    assert models_fingerprint([str(copy), *settings]) != models_fingerprint(spec.model_refs)
    other = plan(task, "peg-in-hole", parse_entry("nearest@peg-in-hole-forces"), scenarios(task, 1, 0)[0], seed=0)
    assert models_fingerprint(other.model_refs) != models_fingerprint(spec.model_refs)
