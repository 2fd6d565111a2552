"""R2, simulator faults: whatever the physics does, an execution is a result with a reason."""

import json

import numpy as np

from tasktune.bench.soak import run_soak
from tasktune.task.execution import Executor
from tasktune.spec.loader import load_task

EXPLODING = ["physics.time_step=0.05", "physics.arm_position_gain=1.0", "objects.peg.mass=0.001"]
SINKING = ["physics.time_step=0.05", "physics.solver_iterations=1"]
# What an execution may end with (the failure reasons the skills and the simulator guard give)
FAILURE_KINDS = {"gripper closed on nothing", "collision", "target unreachable", "jammed", "timeout",
                 "no contact within 0.15 m", "simulation diverged"}


def test_an_exploding_simulation_is_a_failed_result_with_its_reason():
    with Executor(load_task("peg-in-hole", EXPLODING)) as ex:
        result = ex.execute()
    assert not result.success and "simulation diverged" in result.failure
    assert np.isfinite(result.reward) and -1.0 <= result.reward <= 1.0
    json.dumps(result.to_dict(), allow_nan=False)  # a result a program can read


def test_a_peg_that_falls_through_the_table_is_caught():
    with Executor(load_task("peg-in-hole", SINKING)) as ex:
        result = ex.execute({"grasp.z": 0.05})
    assert not result.success and "simulation diverged: peg fell through the table" in result.failure
    assert result.object_poses["peg"]["position"][2] < -0.05


def test_a_soak_of_random_variants_and_parameters_never_crashes():
    report = run_soak(executions=120, seed=1, workers=1, progress=False)
    assert report["crashes"] == []
    assert report["executions"] == 120 and report["variants"] >= 12
    assert sum(report["failures"].values()) + report["succeeded"] >= 120  # every one ended, with a reason
    assert set(report["failures"]) <= FAILURE_KINDS, report["failures"]  # ... one a skill or the guard gives



def test_bench_soak_reports_every_execution(tmp_path):
    """`bench soak`, small: 12 executions are two variants (ten executions a variant); none crashes,
    each ends in a success or a known failure reason, and the report is written to --out and printed."""
    from cli_helpers import json_output, tasktune_here

    report = json_output(tasktune_here("bench", "soak", "--executions", "12", "--workers", "1", "--seed", "3",
                                       "--out", str(tmp_path / "soak.json"), "--json"))
    assert json.loads((tmp_path / "soak.json").read_text()) == report
    assert report["executions"] == 12 and report["variants"] == 2 and report["crashes"] == []
    assert set(report["failures"]) <= FAILURE_KINDS, report["failures"]
    assert sum(report["failures"].values()) + report["succeeded"] >= 12
    refused = report["refused_variants"]
    assert f"| executions | 12 on 2 random task variants ({refused} more refused" in report["markdown"]
    assert f"| successful executions | {report['succeeded']} |" in report["markdown"]
