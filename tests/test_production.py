"""`tasktune bench production`: parts made with tuned parameters against the spiral search every cycle,
on the scenarios' systematic errors with a per-part noise; resumable row by row."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tasktune.bench.intervals import rate_cell
from tasktune.bench.production import break_even, part_errors, read_rows, run_production
from tasktune.spec.loader import load_task
from tasktune.spec.scenario import scenarios

from cli_helpers import assert_one_line_error, tasktune_here

CASE = scenarios(load_task("peg-in-hole"), 3, 2024)[1]


def test_the_first_part_carries_the_systematic_error_and_later_ones_a_fresh_bounded_noise():
    errors = part_errors(CASE, 1, 2024, 6, 0.0005)
    assert errors[0].vision_error == CASE.vision_error
    jitter = np.array([e.vision_error for e in errors[1:]]) - np.array(CASE.vision_error)
    assert np.all(np.abs(jitter) <= 0.0005) and np.all(np.abs(jitter) > 0)
    assert len({e.vision_error for e in errors}) == 6  # each part its own noise
    assert all(e.programming_error == CASE.programming_error for e in errors)
    again = part_errors(CASE, 1, 2024, 6, 0.0005)  # the same for every entry: a paired comparison
    assert [e.vision_error for e in again] == [e.vision_error for e in errors]
    assert part_errors(CASE, 2, 2024, 6, 0.0005)[1].vision_error != errors[1].vision_error


def test_break_even_counts_the_parts_where_tuning_once_pays_for_itself():
    peer = {"first_part_robot_time_s": 8.0, "cycle_time_s": [7.0, 8.0, 9.0]}
    tuned = {"first_part_robot_time_s": 30.0, "cycle_time_s": [3.0, 3.5, 4.0]}
    # 30 + 3.5 (n-1) < 8 + 8 (n-1)  <=>  n - 1 > 22 / 4.5 = 4.9
    assert break_even(tuned, peer) == 6
    assert break_even({"first_part_robot_time_s": 30.0, "cycle_time_s": [9.0, 9.0, 9.0]}, peer) is None
    assert break_even(tuned, None) is None


@pytest.fixture(scope="module")
def produced(tmp_path_factory):
    out = tmp_path_factory.mktemp("production")
    report = run_production(parts=3, runs=1, budget=60, entries=("bobyqa:stages", "programmed"), workers=1, out=out,
                            progress=False)
    return out, report


def test_tuning_on_the_first_part_makes_the_parts_the_programmed_parameters_miss(produced):
    out, report = produced
    rows = {r["entry"]: r for r in read_rows(out / "rows.csv")}
    assert json.loads(rows["programmed"]["part_success"]) == [False, False, False]
    made = json.loads(rows["bobyqa:stages"]["part_success"])
    # the first part is made by tuning; tuning stops on the edge of the success region, so a later part's
    # fresh noise (up to 0.5 mm) may miss it, as the second part does here; most are made with what it found
    assert made[0] and sum(made) >= 2
    tuned = report["entries"]["bobyqa:stages"]
    assert tuned["parts_made"] == pytest.approx(sum(made) / 3, abs=1e-3)
    assert report["entries"]["programmed"]["parts_made"] == 0.0
    executions = int(rows["bobyqa:stages"]["executions_to_first_success"])
    assert 1 < executions <= 60
    times = json.loads(rows["bobyqa:stages"]["part_robot_time_s"])
    # the first part pays the tuning's executions, each later part one execution of a few seconds
    assert times[0] > 2 * max(times[1:]) and all(1.0 < t < 10.0 for t in times[1:])
    assert float(rows["bobyqa:stages"]["robot_time_s"]) == pytest.approx(sum(times), abs=0.02)
    share = f"| bobyqa:stages | {rate_cell(sum(made) / 3, 3)} |"  # of the 3 parts tried, its Wilson interval
    assert (out / "robot-time.png").stat().st_size > 10_000 and share in report["markdown"]


def test_an_interrupted_production_resumes_without_redoing_its_rows(produced):
    out, _ = produced
    path = out / "rows.csv"
    text = path.read_text()
    first, second = text.splitlines()[1:3]
    path.write_text(text.splitlines()[0] + "\n" + first + "\n" + second[:25])  # killed while writing row 2
    run_production(parts=3, runs=1, budget=60, entries=("bobyqa:stages", "programmed"), workers=1, out=out,
                   progress=False)
    lines = path.read_text().splitlines()
    assert lines == [text.splitlines()[0], first, second]  # the cut row redone, to the same figures


def test_an_unknown_entry_is_one_line_naming_the_known_ones(tmp_path):
    proc = tasktune_here("bench", "production", "--entries", "spiral", "--out", str(tmp_path), cwd=tmp_path)
    assert_one_line_error(proc, "--entries", "search+bobyqa:stages")
    assert not (tmp_path / "rows.csv").exists()


def test_a_rows_file_from_before_rows_named_their_models_is_read_and_extended_once(produced, tmp_path):
    """An older rows.csv (no `models` column) is read with the column empty and its header rewritten, so
    that rows appended later line up with their columns."""
    out, _ = produced
    rows = read_rows(out / "rows.csv")
    old = tmp_path / "rows.csv"
    columns = [c for c in rows[0] if c != "models"]
    old.write_text(",".join(columns) + "\n" + "".join(
        ",".join(f'"{r[c]}"' if "," in r[c] else r[c] for c in columns) + "\n" for r in rows))
    read = read_rows(old)
    assert [r["models"] for r in read] == ["", ""] and old.read_text().splitlines()[0].endswith(",models")
    assert [{k: v for k, v in r.items() if k != "models"} for r in read] == \
        [{k: v for k, v in r.items() if k != "models"} for r in rows]
