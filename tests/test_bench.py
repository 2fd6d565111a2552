"""`tasktune bench sim` and `tasktune bench scaling`, run small: what their reports say, checked against
executions of this test's own and against the arithmetic of their numbers."""

import json

import pytest

from cli_helpers import json_output, tasktune


def test_bench_sim_times_executions_and_compares_them_with_the_fine_reference(tmp_path, executor):
    """3 timed executions per kind, 10 boundary offsets, 2 scenarios and 2 mixed cases against the fine
    reference: the counts asked for, timing statistics in order, the nominal execution's simulation
    steps and the boundary offsets' insertions as this test's own executor gives them."""
    from tasktune.bench.sim_speed import boundary_offsets

    report = json_output(tasktune("bench", "sim", "--runs", "3", "--offsets", "10", "--cases", "2",
                                  "--out", str(tmp_path / "sim.json"), "--json", timeout=600))
    assert json.loads((tmp_path / "sim.json").read_text()) == report
    for kind in ("full_execution", "grasp_execution"):
        timing = report[kind]
        assert timing["runs"] == 3 and 0 < timing["min_s"] <= timing["median_s"] <= timing["p90_s"]
    assert report["grasp_execution"]["median_s"] < report["full_execution"]["median_s"]  # picks, never inserts
    assert report["full_sim_steps"] == executor.execute().sim_steps
    cases = {"agreement_boundary": 10, "agreement_scenarios": 2, "agreement_mixed": 2}
    for name, count in cases.items():
        a = report[name]
        assert a["cases"] == count
        assert a["outcome_agreement"] <= min(a["grasped_agreement"], a["inserted_agreement"])
        assert a["inserted_fast"] <= count and a["inserted_reference"] <= count
    inserted = sum(executor.execute(params).inserted for params in boundary_offsets(10, 0))
    assert report["agreement_boundary"]["inserted_fast"] == inserted
    assert f"| simulation steps of a full execution | {report['full_sim_steps']} |" in report["markdown"]


def test_bench_scaling_measures_each_workload_on_1_and_2_workers(tmp_path):
    """The process pool, small workloads (4 executions of random search, 1 benchmark process of at most
    4, a 2^4-point recording): a row per workload and number of workers, the same work on both (the
    result does not depend on the workers), rates that are executions over wall time, efficiency = rate /
    (1-worker rate x workers); start-up measured per worker count; no Ray, no projection."""
    report = json_output(tasktune("bench", "scaling", "--backends", "pool", "--executions", "4", "--runs", "1",
                                  "--budget", "4", "--points", "2", "--out", str(tmp_path / "scaling.json"),
                                  "--json", timeout=600))
    assert json.loads((tmp_path / "scaling.json").read_text()) == report
    rows = report["rows"]
    assert [(r["backend"], r["workers"]) for r in rows] == [("pool", 1), ("pool", 2)] * 3
    workloads = [r["workload"] for r in rows[::2]]
    assert workloads == ["one batched optimization (random, 4 executions)",
                         "optimizer benchmark (hill-climb:stages, 1 processes)",
                         "recording (peg-in-hole, 16 whole executions)"]
    one, two = rows[0::2], rows[1::2]
    assert [r["executions"] for r in one] == [r["executions"] for r in two]
    assert one[0]["executions"] == 4 and one[2]["executions"] == 16 and 1 <= one[1]["executions"] <= 4
    for r in rows:
        assert r["executions_per_s"] == pytest.approx(r["executions"] / r["wall_time_s"], rel=0.02, abs=0.01)
    for a, b in zip(one, two):
        assert a["efficiency"] == 1.0
        assert b["efficiency"] == pytest.approx(b["executions_per_s"] / a["executions_per_s"] / 2, rel=0.02, abs=0.002)
    assert set(report["startup_s"]) == {"pool, 1 worker(s)", "pool, 2 worker(s)"}
    assert all(v > 0 for v in report["startup_s"].values())
    assert report["projection"] == {}
    assert len([line for line in report["markdown"].splitlines() if line.startswith("| ") and "pool" in line]) == 6
