"""The optimization loop: goals, decomposition, run log, resume (with a fast analytic evaluator)."""

import json

import numpy as np
import pytest

from tasktune.errors import TaskTuneError
from tasktune.optim.base import Trial
from tasktune.optim.evaluators import Evaluation
from tasktune.optim.run import Optimization, Phase, RunSpec
from tasktune.optim.runlog import RunLog
from tasktune.spec.scenario import Scenario

TARGET = {"grasp.x": -0.002, "grasp.y": 0.001, "grasp.z": 0.085, "insert.x": -0.002, "insert.y": 0.0, "insert.z": 0.1}


class AnalyticEvaluator:
    """Stands in for the simulator: grasped within 8 mm of the grasp target, inserted within 4 mm."""

    workers = 1

    def __init__(self):
        self.calls = 0

    def evaluate(self, jobs):
        out = []
        for params, *_ in jobs:
            self.calls += 1
            g = np.linalg.norm([params[k] - TARGET[k] for k in ("grasp.x", "grasp.y", "grasp.z")])
            i = np.linalg.norm([params[k] - TARGET[k] for k in ("insert.x", "insert.y")])
            grasped, inserted = g < 0.008, g < 0.008 and i < 0.004
            reward = (1 - i) if grasped else (-0.3 - g)
            t = Trial(reward, grasped, False, inserted, inserted, inserted)
            out.append(Evaluation(dict(params), t, (t,)))
        return out

    def close(self):
        pass


def spec(**kw):
    scenario = Scenario((0.0, 0.0), {"grasp.x": 0.01, "insert.y": -0.008}).as_dict()
    phase = Phase(kw.pop("optimizer", "hill-climb"), kw.pop("mode", "joint"))
    return RunSpec(task="peg-in-hole", phases=[phase], seed=kw.pop("seed", 1), budget=kw.pop("budget", 300),
                   scenario=scenario, **kw)


@pytest.mark.parametrize("mode", ["joint", "actions", "stages"])
def test_runs_until_success_and_counts_executions(mode, peg_task):
    ev = AnalyticEvaluator()
    summary = Optimization(spec(mode=mode), ev, task=peg_task).run()
    assert summary.success
    assert summary.executions == ev.calls == summary.executions_to_success
    assert summary.records[0].params["grasp.x"] == pytest.approx(0.01)  # the programmed guess first
    assert summary.records[-1].task.success


def test_stages_tune_the_pick_first(peg_task):
    summary = Optimization(spec(mode="stages"), AnalyticEvaluator(), task=peg_task).run()
    first_grasp = next(r.index for r in summary.records if r.task.grasped)
    before = [r for r in summary.records if r.index <= first_grasp]
    assert all(r.params["insert.x"] == before[0].params["insert.x"] for r in before)  # place untouched


def test_budget_mode_runs_every_execution(peg_task):
    summary = Optimization(spec(until="budget", budget=25), AnalyticEvaluator(), task=peg_task).run()
    assert summary.executions == 25


def test_log_holds_every_execution_and_resume_continues_without_redoing(tmp_path, peg_task):
    full = Optimization(spec(budget=40, until="budget", optimizer="cma"), AnalyticEvaluator(), task=peg_task).run()

    log = RunLog(tmp_path / "run")
    Optimization(spec(budget=17, until="budget", optimizer="cma"), AnalyticEvaluator(), log, task=peg_task).run()
    header, entries = log.read()
    assert header["phases"][0]["optimizer"] == "cma" and len(entries) == 17
    # a crash cut the last line in half
    text = log.path.read_text()
    log.path.write_text(text[: len(text) - 40])
    ev = AnalyticEvaluator()
    resumed = Optimization(spec(budget=40, until="budget", optimizer="cma"), ev, log, task=peg_task).resume()
    assert ev.calls == 40 - 16  # the cut execution is redone, the 16 complete ones are not
    assert [r.params for r in resumed.records] == [r.params for r in full.records]
    _, entries = log.read()
    assert [e["i"] for e in entries] == list(range(1, 41))


def test_resume_refuses_a_log_the_optimizer_would_not_produce(tmp_path, peg_task):
    log = RunLog(tmp_path / "run")
    Optimization(spec(budget=5, until="budget"), AnalyticEvaluator(), log, task=peg_task).run()
    lines = log.path.read_text().splitlines()
    entry = json.loads(lines[3])
    entry["params"]["grasp.x"] += 0.001
    lines[3] = json.dumps(entry)
    log.path.write_text("\n".join(lines) + "\n")
    with pytest.raises(TaskTuneError, match="cannot resume: execution 3"):
        Optimization(spec(budget=8, until="budget"), AnalyticEvaluator(), log, task=peg_task).resume()


def test_a_stage_that_starts_with_no_budget_left_ends_cleanly(peg_task):
    class GraspedInTheLastBatch(AnalyticEvaluator):
        """Only execution 10 grasps: CMA-ES's last batch (9-12) grasps in its middle."""

        def evaluate(self, jobs):
            out = []
            for job in jobs:
                self.calls += 1
                t = Trial(0.5, True, False, False, False, False) if self.calls == 10 else \
                    Trial(-0.5, False, False, False, False, False)
                out.append(Evaluation(dict(job[0]), t, (t,)))
            return out

    summary = Optimization(spec(mode="stages", budget=12, optimizer="cma"), GraspedInTheLastBatch(),
                           task=peg_task).run()
    assert summary.executions == 12 and not summary.success
