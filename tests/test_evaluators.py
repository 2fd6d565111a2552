"""Serial, process-pool and Ray evaluators give the same optimization trajectory on the real cell."""

import dataclasses
import os

import pytest

from tasktune.optim.evaluators import PoolEvaluator, RayEvaluator, SerialEvaluator
from tasktune.optim.run import Optimization, Phase, RunSpec
from tasktune.scenario import Scenario


def spec():
    scenario = Scenario((0.002, -0.001), {"grasp.x": 0.004, "insert.x": 0.006}).as_dict()
    return RunSpec(task="peg-in-hole", phases=[Phase("random", "joint")], seed=3, budget=6, until="budget", batch=3,
                   scenario=scenario)


def trajectory(evaluator, task):
    try:
        summary = Optimization(spec(), evaluator, task=task).run()
    finally:
        evaluator.close()
    return [(r.params, dataclasses.replace(r.task, wall_time_s=0.0)) for r in summary.records]


@pytest.fixture(scope="module")
def serial(peg_task):
    return trajectory(SerialEvaluator(peg_task), peg_task)


def test_pool_matches_serial(peg_task, serial):
    assert trajectory(PoolEvaluator(peg_task, workers=2), peg_task) == serial


def test_ray_matches_serial(peg_task, serial, tmp_path_factory):
    ray = pytest.importorskip("ray")
    os.environ.setdefault("RAY_TMPDIR", str(tmp_path_factory.mktemp("ray")))
    try:
        assert trajectory(RayEvaluator(peg_task, workers=2), peg_task) == serial
    finally:
        ray.shutdown()
