"""R2, simulator faults: whatever the physics does, an execution is a result with a reason."""

import json

import numpy as np

from tasktune.bench.soak import run_soak
from tasktune.execution import Executor
from tasktune.spec.loader import load_task

EXPLODING = ["physics.time_step=0.05", "physics.arm_position_gain=1.0", "objects.peg.mass=0.001"]
SINKING = ["physics.time_step=0.05", "physics.solver_iterations=1"]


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
    report = run_soak(executions=200, seed=1, workers=1, progress=False)
    assert report["crashes"] == []
    assert report["executions"] == 200 and report["variants"] >= 20
    assert sum(report["failures"].values()) + report["succeeded"] >= 200  # every one ended, with a reason
