"""The observable judge decides from what a real cell senses (the gripper's width, the depth a guarded
insertion reached, re-detected poses), never from a simulator's truth; on PyBullet it is checked against
the truth judge on random executions."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tasktune.spec.loader import load_task
from tasktune.task.execution import Executor
from tests.test_franka import run_cli

TASK = load_task("peg-in-hole")


def random_executions(count: int, seed: int):
    """Horizontal offsets of up to 3 mm and vision errors of up to 2 mm: on the boundary of success."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        params = {k: float(v + rng.uniform(-0.003, 0.003)) for k, v in TASK.space.defaults.items()
                  if not k.endswith(".z")}
        yield params, tuple(rng.uniform(-0.002, 0.002, 2))


def test_the_observable_judge_agrees_with_the_truth_on_random_executions():
    outcomes = []
    with Executor(TASK, judge="observable") as executor:
        for params, vision in random_executions(60, seed=3):
            result = executor.execute(params, vision)
            outcomes.append((result.success, result.truth_record()["success"]))
    observed, truth = np.array(outcomes).T
    assert 0.15 < truth.mean() < 0.85  # both outcomes are in the sample
    assert (observed == truth).mean() >= 0.98


def test_the_observable_judge_reads_no_truth(monkeypatch):
    """With the truth's answers made wrong, the observable judge's verdict does not change."""
    params, vision = {"grasp.x": 0.0}, (0.0, 0.0)
    with Executor(TASK, judge="observable") as executor:
        honest = executor.execute(params, vision)
        truth = type(executor.cell)
        monkeypatch.setattr(truth, "held_by_both_fingers", lambda self, name: False)
        monkeypatch.setattr(truth, "tilt_deg", lambda self, name: 90.0)
        lied_to = executor.execute(params, vision)
    assert honest.success and lied_to.success  # the truth judge, lied to, says otherwise
    assert not lied_to.truth_record()["success"]


def test_run_judge_observable_keeps_the_keys_and_adds_the_truth(tmp_path):
    code, out = run_json(["run", "peg-in-hole", "--json"], tmp_path)
    plain = json.loads(out)
    code, out = run_json(["run", "peg-in-hole", "--json", "--judge", "observable"], tmp_path)
    observed = json.loads(out)
    assert set(plain) <= set(observed) and observed["truth"]["success"] == plain["success"]
    assert observed["judge"] == "observable" and observed["success"] == plain["success"]


def run_json(argv, cwd):
    from cli_helpers import tasktune_in_process

    code, out, _ = tasktune_in_process(argv, cwd)
    assert code == 0
    return code, out


@pytest.mark.parametrize("judge", ["sideways"])
def test_an_unknown_judge_is_one_line(judge, tmp_path):
    code, lines = run_cli(["run", "peg-in-hole", "--judge", judge], tmp_path)
    assert code == 2 and len(lines) == 1 and "--judge" in lines[0]


def test_a_real_cell_is_judged_by_its_senses_and_refuses_the_truth(tmp_path):
    """The backend declares whether it senses a ground truth: a simulator does, a real Franka does not."""
    import yaml

    from tasktune.cell.registry import CellChoice
    from tasktune.task.execution import default_judge

    assert [default_judge(name) for name in ("pybullet", "franka-sim", "franka")] == ["truth", "truth", "observable"]
    detections = tmp_path / "poses.json"
    detections.write_text(json.dumps({"objects": {"peg": {"position": [0.5, -0.15, 0.0]},
                                                  "hole": {"position": [0.5, 0.15, 0.07]}}}))
    cell_file = tmp_path / "cell.yaml"
    cell_file.write_text(yaml.safe_dump({"robot": "127.0.0.9", "sources": {"poses": "file", "reset": "prompt",
                                                                           "poses_file": str(detections)}}))
    dry = CellChoice.of("franka", cell_file=str(cell_file), dry_run=True)
    with Executor(TASK, cell=dry) as executor:
        assert executor.judge == "observable"
    argv = ["run", "peg-in-hole", "--cell", "franka", "--cell-file", str(cell_file), "--dry-run", "--json"]
    _, out = run_json(argv, tmp_path)
    assert json.loads(out)["commands"][0].startswith("move through")
    code, lines = run_cli(argv + ["--judge", "truth"], tmp_path)
    assert code == 2 and len(lines) == 1 and "senses no ground truth" in lines[0]
