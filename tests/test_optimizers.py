"""Every optimizer behind the same protocol: start first, bounds, determinism, progress."""

from pathlib import Path

import numpy as np
import pytest

from tasktune.optim import registry
from tasktune.optim.base import Trial
from tasktune.optim.registry import default_batch, make_optimizer
from tasktune.params import Parameter, ParameterSpace

SPACE = ParameterSpace([Parameter(f"p{i}", 0.0, -0.05, 0.05, 0.01) for i in range(3)])
TARGET = np.array([0.012, -0.008, 0.004])
START = np.array([-0.01, 0.01, 0.0])
NAMES = [n for n in registry.names() if not registry.required_options(n)]  # rl needs a model: test_training.py


def reward(x):
    d = np.linalg.norm(np.asarray(x) - TARGET)
    return Trial(1 - d, True, False, d < 0.002, d < 0.002, d < 0.002)


def drive(opt, evaluations, objective=reward):
    xs = []
    while len(xs) < evaluations:
        batch = opt.ask(default_batch(opt))
        opt.tell(batch, [objective(x) for x in batch])
        xs += batch
    return xs


def test_the_registry_lists_builtins_and_the_rl_plugin_without_importing_it():
    assert {"hill-climb", "cma", "bobyqa", "tpe", "gp", "random"} <= set(NAMES)
    assert "rl" in registry.names() and registry.required_options("rl") == ("model",)
    assert registry.default_mode("rl") == "joint" and registry.default_mode("bobyqa") == "stages"


@pytest.mark.parametrize("name", NAMES)
def test_first_candidate_is_the_start_and_all_are_in_bounds(name):
    opt = make_optimizer(name, SPACE, START, seed=1)
    xs = drive(opt, 25)
    assert np.allclose(xs[0], START)
    assert all(np.all(x >= SPACE.low) and np.all(x <= SPACE.high) for x in xs)


@pytest.mark.parametrize("name", NAMES)
def test_a_proposal_outside_the_bounds_is_clipped_and_named(name):
    """Started in a corner with the optimum outside it: whatever the optimizer proposes past a bound
    comes back clipped, and `last_clipped` names exactly the parameters that were."""
    corner = SPACE.high.copy()
    opt = make_optimizer(name, SPACE, corner, seed=3)
    raw_proposals = []
    original = opt._ask

    def recording_ask(n):
        out = original(n)
        raw_proposals.extend(np.asarray(x, dtype=float).copy() for x in out)
        return out

    opt._ask = recording_ask
    beyond = lambda x: Trial(float(np.sum(x)), True, False, False, False, False)  # noqa: E731 - better past the bound
    for _ in range(30):
        batch = opt.ask(default_batch(opt))
        raws = raw_proposals[-len(batch):] if opt.last_clipped != [[]] else [corner]
        for x, raw, names in zip(batch, raws, opt.last_clipped):
            assert np.all(x >= SPACE.low) and np.all(x <= SPACE.high)
            outside = [n for n, v, lo, hi in zip(SPACE.names, raw, SPACE.low, SPACE.high) if not lo <= v <= hi]
            assert names == outside
        opt.tell(batch, [beyond(x) for x in batch])


@pytest.mark.parametrize("name", NAMES)
def test_same_seed_same_trajectory(name):
    a = drive(make_optimizer(name, SPACE, START, seed=7), 20)
    b = drive(make_optimizer(name, SPACE, START, seed=7), 20)
    c = drive(make_optimizer(name, SPACE, START, seed=8), 20)
    assert np.array_equal(np.array(a), np.array(b))
    if name != "bobyqa":  # a deterministic trust-region method: its seed only matters once it gives up
        assert not np.array_equal(np.array(a), np.array(c))


@pytest.mark.parametrize("name", NAMES)
def test_improves_on_the_start(name):
    opt = make_optimizer(name, SPACE, START, seed=2)
    drive(opt, 60)
    _, best = opt.best
    assert best.reward > reward(START).reward + 0.005


def test_a_benchmark_csv_from_before_the_per_action_column_is_read_and_extended(tmp_path):
    import csv

    from tasktune.bench.optimizers import COLUMNS, read_rows
    from tasktune.report.artefacts import read_benchmark

    old = [c for c in COLUMNS if c != "executions_to_action_success"]
    path = tmp_path / "runs.csv"
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, old)
        writer.writeheader()
        writer.writerow({c: "1" for c in old})
    before = path.read_text()
    assert read_benchmark(path)[0]["executions_to_action_success"] == ""  # the report reads it too ...
    assert path.read_text() == before  # ... and never writes
    rows = read_rows(path)
    assert rows[0]["executions_to_action_success"] == "" and rows[0]["optimizer"] == "1"
    assert path.read_text().splitlines()[0].split(",") == COLUMNS  # appending now matches the header
    with open(path, "w", newline="") as f:
        f.write("optimizer,something_else\nx,y\n")
    with pytest.raises(Exception, match="columns differ"):
        read_rows(path)


def test_bench_rl_updates_its_report_model_by_model(tmp_path):
    """A rerun of one model replaces its row in place; another model's row is appended; a file that
    is not such a report is refused in one line."""
    import json

    from tasktune.bench.rl_models import merge_report
    from tasktune.errors import TaskTuneError

    shipped = json.loads((Path(__file__).parents[1] / "benchmarks/results/rl.json").read_text())["models"]
    a, b = (dict(r) for r in shipped[:2])
    path = tmp_path / "rl.json"
    merge_report(path, [a, b])
    faster = {**a, "learning_steps": 1234}
    report = merge_report(path, [faster])
    assert [r["model"] for r in report["models"]] == [a["model"], b["model"]]
    assert report["models"][0]["learning_steps"] == 1234 and "1234" in (tmp_path / "rl.md").read_text()
    other = {**b, "model": "another"}
    assert [r["model"] for r in merge_report(path, [other])["models"]] == [a["model"], b["model"], "another"]
    path.write_text("[1, 2]")
    with pytest.raises(TaskTuneError, match="not a report"):
        merge_report(path, [a])
