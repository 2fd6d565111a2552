"""`tasktune bench seeds`, small: a model trained with each seed and measured as `bench rl` measures it, its
figures summarized over the seeds from what each seed's files say, and nothing redone on a rerun."""

import json
from pathlib import Path

import numpy as np
import yaml

from cli_helpers import json_output, tasktune_here
from tasktune.bench.intervals import time_spread, time_text
from tasktune.bench.seeds import median_seed
from tasktune.rl.hyperparams import from_file

ROOT = Path(__file__).resolve().parents[1]


def test_bench_seeds_trains_every_seed_and_summarizes_their_measured_figures(tmp_path):
    out = tmp_path / "seeds"
    args = ["bench", "seeds", "--models", "position", "--seeds", "0,1", "--steps", "100", "--episodes", "10",
            "--sim-episodes", "1", "--out", str(out), "--json"]
    report = json_output(tasktune_here(*args))
    directories = [out / "position" / f"s{s}" for s in (0, 1)]
    for seed, directory in enumerate(directories):
        config = from_file(yaml.safe_load((directory / "config.yaml").read_text()), str(directory))
        assert config.seed == seed and config.total_timesteps == 100
    first, second = (np.load(d / "evaluations.npz")["results"] for d in directories)
    assert not np.array_equal(first, second)  # the seeds trained different policies

    (row,) = report["rows"]
    measured = [json.loads((d / "indices.json").read_text())["row"] for d in directories]
    for figure in ("success_rate", "success_rate_with_vision_error", "sim_success_rate"):
        values = [m[figure] for m in measured]
        assert row[figure] == {"values": values, "median": float(np.median(values)), "min": min(values),
                               "max": max(values)}
    assert all(m["sim_success_rate"] is not None for m in measured)  # measured in PyBullet too
    assert row["learning_steps"]["values"] == [101, 101]  # 100 steps never reach full success: beyond the budget
    assert "> 100" in report["markdown"] and row["median_seed"] in (0, 1)
    assert len(row["curves"]["success"]) == 2 and row["curves"]["timesteps"] == [100]
    assert (out / "seeds.png").stat().st_size > 5_000

    stamps = {d: (d / "indices.json").stat().st_mtime_ns for d in directories}
    again = json_output(tasktune_here(*args))  # finished trainings and measurements are read, not redone
    assert again["rows"] == report["rows"]
    assert {d: (d / "indices.json").stat().st_mtime_ns for d in directories} == stamps


def test_the_median_seed_is_the_middle_one_by_success_then_learning_steps():
    rows = {0: {"sim_success_rate": 0.9, "learning_steps": 5000},
            1: {"sim_success_rate": 1.0, "learning_steps": 9000},
            2: {"sim_success_rate": 0.5, "learning_steps": 2500}}
    assert median_seed([0, 1, 2], rows, 10_000) == 0
    rows[0]["sim_success_rate"] = 1.0  # two at 100 %: the one that learned faster is the better
    assert median_seed([0, 1, 2], rows, 10_000) == 1
    rows[1]["learning_steps"] = None  # never stayed at 100 %: worse than any that did
    assert median_seed([0, 1, 2], rows, 10_000) == 1
    plain = {s: {"success_rate_with_vision_error": r["sim_success_rate"], "learning_steps": r["learning_steps"]}
             for s, r in rows.items()}  # not measured in PyBullet: success with vision errors decides
    assert median_seed([0, 1, 2], plain, 10_000) == 1


def figure(*values):
    return {"values": list(values), "median": float(np.median(values)), "min": min(values), "max": max(values)}


def test_table2_sets_the_seeds_median_and_range_beside_the_shipped_model(tmp_path):
    from tasktune.report.artefacts import table2

    results = tmp_path / "benchmarks" / "results"
    (results / "seeds").mkdir(parents=True)
    shipped = json.loads((ROOT / "benchmarks" / "results" / "rl.json").read_text())
    (results / "rl.json").write_text(json.dumps(shipped))
    row = {"model": "position", "steps": 30_000, "seeds": [0, 1, 2], "median_seed": 1,
           "learning_steps": figure(15_000, 30_001, 12_500), "success_rate": figure(1.0, 0.97, 1.0),
           "success_rate_with_vision_error": figure(0.4, 0.35, 0.38), "sim_success_rate": figure(1.0, 0.9, 0.95),
           "required_steps_median_counting_failures": figure(1, 2, 1),
           "vision_required_steps_median_counting_failures": figure(20, 20, 18),
           "learning_time_s": time_spread([90.0, None, 60.0])}
    (results / "seeds" / "seeds.json").write_text(json.dumps({"rows": [row]}))
    rows, _ = table2(tmp_path)
    ours = next(r for r in rows if r["model"] == "position")["ours"]
    assert ours["learning_steps"].endswith("3 seeds retrained: 15,000 [12,500, > 30,000]")
    assert ours["programming_error_goal"].endswith("3 seeds retrained: 100 % [97, 100]")
    assert ours["vision_error_goal"].endswith("3 seeds retrained: 38 % [35, 40]")
    assert ours["learning_time"].endswith("3 seeds retrained: 1.5 [1, not reached] min")
    assert ours["required_steps"].endswith("3 seeds retrained: median 1 [1, 2] counting failures, 20 [18, 20] "
                                           "with vision errors")
    others = next(r for r in rows if r["model"] == "insertion-forces")["ours"]
    assert "seeds" not in others["learning_steps"]  # a model not retrained keeps its one seed's figure


def test_a_time_over_seeds_ranks_a_seed_that_never_got_there_last():
    assert time_spread([90.0, None, 60.0]) == {"values": [90.0, None, 60.0], "median": 90.0, "min": 60.0, "max": None}
    assert time_spread([None, 60.0, None])["median"] is None
    assert time_spread([60.0, 120.0])["median"] == 90.0 and time_spread([60.0, None])["median"] is None
    assert time_text(time_spread([90.0, None, 60.0])) == "1.5 [1, not reached]"


def test_the_shipped_seeds_table_is_what_bench_seeds_makes_of_each_seed_s_stored_indices():
    """One source: every row of seeds.json is summarize() of the seeds' indices.json and evaluations.npz,
    so a figure edited by hand, or a seed re-measured without re-summarizing, fails here."""
    from tasktune.bench.seeds import INDICES, seed_dir, summarize

    seeds = ROOT / "benchmarks" / "results" / "seeds"
    for row in json.loads((seeds / "seeds.json").read_text())["rows"]:
        per_seed = {s: json.loads((seed_dir(seeds, row["model"], s) / INDICES).read_text())["row"]
                    for s in row["seeds"]}
        assert summarize(row["model"], row["steps"], per_seed, seeds) == row, row["model"]


def test_every_shipped_model_with_seeds_is_its_median_seed_s_training():
    """A model directory ships the median seed's training, not the best one: its evaluations are that seed
    run's, bit for bit. The TD3 hexagon is the exception the README states: its fresh seeds do not learn
    (2 % in PyBullet), so its earlier training stays."""
    kept_earlier = {"assembly-hexagon-insertion"}
    seeds = ROOT / "benchmarks" / "results" / "seeds"
    for row in json.loads((seeds / "seeds.json").read_text())["rows"]:
        model = row["model"]
        shipped = np.load(ROOT / "models" / model / "evaluations.npz")
        seed_run = np.load(seeds / model / f"s{row['median_seed']}" / "evaluations.npz")
        same = set(shipped.files) == set(seed_run.files) and all(
            np.array_equal(shipped[k], seed_run[k]) for k in seed_run.files)
        assert same == (model not in kept_earlier), f"{model}: the shipped model is not seed {row['median_seed']}'s"
