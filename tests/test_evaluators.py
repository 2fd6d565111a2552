"""R4, determinism: serial, process-pool and Ray evaluators give bit-identical trajectories on the real
cell, with optimizers whose next proposal depends on what the last executions returned."""

import dataclasses
import os

import pytest

from tasktune.optim.evaluators import PoolEvaluator, RayEvaluator, SerialEvaluator
from tasktune.optim.run import Optimization, Phase, RunSpec
from tasktune.scenario import Scenario

# (optimizer, mode, executions in flight): sequential methods, and batch methods with 2 at once
OPTIMIZERS = [("hill-climb", "joint", 1), ("cma", "joint", 1), ("bobyqa", "stages", 1),
              ("cma", "joint", 2), ("hill-climb-batch", "joint", 2), ("tpe", "stages", 2), ("gp", "stages", 2)]


def spec(optimizer, mode, parallel):
    scenario = Scenario((0.002, -0.001), {"grasp.x": 0.004, "insert.x": 0.006, "grasp.y": -0.003}).as_dict()
    return RunSpec(task="peg-in-hole", phases=[Phase(optimizer, mode)], seed=3, budget=14, until="budget",
                   scenario=scenario, parallel=parallel)


def trajectory(evaluator, task, optimizer, mode, parallel):
    summary = Optimization(spec(optimizer, mode, parallel), evaluator, task=task).run()
    return [(r.params, dataclasses.replace(r.task, wall_time_s=0.0)) for r in summary.records]


@pytest.fixture(scope="module")
def serial(peg_task):
    evaluator = SerialEvaluator(peg_task)
    yield {o: trajectory(evaluator, peg_task, *o) for o in OPTIMIZERS}
    evaluator.close()


@pytest.fixture(scope="module")
def ray_evaluator(peg_task, tmp_path_factory):
    ray = pytest.importorskip("ray")
    os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"  # every Ray socket on 127.0.0.1
    os.environ.setdefault("RAY_TMPDIR", str(tmp_path_factory.mktemp("ray")))
    evaluator = RayEvaluator(peg_task, workers=2)
    yield evaluator
    evaluator.close()
    ray.shutdown()


LISTENING = """
import json, os, subprocess
import ray  # imported before tasktune sets the variable, as a caller's script may
from tasktune.optim.processes import connect_ray
connect_ray(1)
parents = {}
for entry in os.listdir("/proc"):
    if entry.isdigit():
        try:
            parents[int(entry)] = int(open(f"/proc/{entry}/stat").read().rsplit(")", 1)[1].split()[1])
        except OSError:
            pass
ours, grown = {os.getpid()}, True
while grown:
    new = {pid for pid, parent in parents.items() if parent in ours} - ours
    ours |= new
    grown = bool(new)
listing = subprocess.run(["ss", "-ltnpH"], capture_output=True, text=True, check=True).stdout
print(json.dumps([l.split()[3] for l in listing.splitlines() if any(f"pid={pid}," in l for pid in ours)]))
ray.shutdown()
"""


def test_a_local_ray_listens_on_loopback_only():
    """connect_ray keeps a local Ray on 127.0.0.1 even when ray was imported before the variable was
    set (Ray reads it at import; set after, its daemons listened on every interface)."""
    import json
    import subprocess
    import sys

    pytest.importorskip("ray")
    import shutil
    import tempfile

    scratch = tempfile.mkdtemp(prefix="ray", dir="/tmp")  # short: Ray's socket paths have a length limit
    env = {k: v for k, v in os.environ.items() if k != "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"}
    env["RAY_TMPDIR"] = scratch
    try:
        done = subprocess.run([sys.executable, "-c", LISTENING], env=env, capture_output=True, text=True, timeout=120)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    assert done.returncode == 0, done.stderr[-2000:]
    addresses = json.loads(done.stdout.strip().splitlines()[-1])
    assert addresses, "no listening socket of the local Ray found"
    assert all(a.startswith(("127.0.0.1:", "[::ffff:127.0.0.1]:")) for a in addresses), addresses


def test_the_trajectories_depend_on_the_feedback(serial):
    """Not a test of evaluators: a check that these optimizers do move on what they are told."""
    for optimizer in OPTIMIZERS:
        params = [p for p, _ in serial[optimizer]]
        assert len({tuple(sorted(p.items())) for p in params}) > 5, optimizer


def test_a_batch_method_plans_for_the_executions_in_flight(serial):
    """With 2 in flight, CMA-ES's population is a multiple of 2 and the batch hill climber asks 2 at once:
    another trajectory than one at a time, the same on every evaluator."""
    assert serial[("cma", "joint", 2)] != serial[("cma", "joint", 1)]


@pytest.fixture(scope="module")
def pool(peg_task):
    evaluator = PoolEvaluator(peg_task, workers=2)  # its workers build their cells once, for every test
    yield evaluator
    evaluator.close()


@pytest.mark.parametrize("optimizer", OPTIMIZERS, ids=lambda o: f"{o[0]}-x{o[2]}")
def test_a_process_pool_gives_the_serial_trajectory(optimizer, peg_task, serial, pool):
    assert trajectory(pool, peg_task, *optimizer) == serial[optimizer]


@pytest.mark.parametrize("optimizer", OPTIMIZERS, ids=lambda o: f"{o[0]}-x{o[2]}")
def test_ray_gives_the_serial_trajectory(optimizer, peg_task, serial, ray_evaluator):
    assert trajectory(ray_evaluator, peg_task, *optimizer) == serial[optimizer]


def test_a_local_ray_for_one_process_at_a_time_has_one_cpu():
    """`bench optimizers --ray --workers 1` runs one process at a time, as the pool does: the local
    Ray it starts has one CPU (it had all of the machine's, which made a 1-worker baseline a 2-worker one)."""
    pytest.importorskip("ray")
    import subprocess
    import sys
    import tempfile

    code = ("import os; from tasktune.optim.processes import processes; p = processes(1, ray=True); "
            "print(p.workers); p.ray.shutdown()")
    with tempfile.TemporaryDirectory(prefix="ray", dir="/tmp") as scratch:  # Ray's socket paths must be short
        env = {**os.environ, "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER": "0", "RAY_TMPDIR": scratch}
        env.pop("RAY_ADDRESS", None)
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert out.returncode == 0, out.stderr[-500:]
    assert out.stdout.strip().splitlines()[-1] == "1"


def test_random_search_asked_ahead_stops_where_one_at_a_time_stops(peg_task, pool, ray_evaluator):
    """With 2 workers random search asks 16 candidates at once (its proposals need no results), yet the run
    is the one-at-a-time run: the same executions, ending at the same first success."""
    def run(evaluator, parallel):
        scenario = Scenario((0.002, -0.001), {"grasp.x": 0.004}).as_dict()
        records = Optimization(RunSpec(task="peg-in-hole", phases=[Phase("random", "joint")], seed=0, budget=40,
                                       scenario=scenario, parallel=parallel), evaluator, task=peg_task).run().records
        return [(r.params, dataclasses.replace(r.task, wall_time_s=0.0)) for r in records]

    one_at_a_time = run(SerialEvaluator(peg_task), 1)
    assert 8 < len(one_at_a_time) < 40 and one_at_a_time[-1][1].success
    assert not any(task.success for _, task in one_at_a_time[:-1])
    assert run(pool, 2) == one_at_a_time
    assert run(ray_evaluator, 2) == one_at_a_time


def test_a_pool_starts_every_worker_before_the_first_execution(peg_task):
    """The executor spawns a process only when no worker is idle: a run starting with one execution got
    its second worker seconds into the run. Both must be up (and distinct) once the pool exists."""
    evaluator = PoolEvaluator(peg_task, workers=2)
    try:
        processes = list(evaluator.pool._processes.values())
        assert len(processes) == 2 and all(p.is_alive() for p in processes)
    finally:
        evaluator.close()


def test_one_worker_on_a_local_ray_is_one_actor_and_none_is_every_cpu():
    """`record --ray --workers 1` (the scaling baseline) had two actors on this 2-CPU machine."""
    pytest.importorskip("ray")
    import subprocess
    import sys
    import tempfile

    code = ("import sys; from tasktune.optim.evaluators import make_evaluator; from tasktune.spec.loader import "
            "load_task; import ray; n = None if sys.argv[1] == 'all' else int(sys.argv[1]); "
            "e = make_evaluator(load_task('peg-in-hole'), n, ray=True); print(e.workers, "
            "int(ray.cluster_resources()['CPU'])); e.close(); ray.shutdown()")
    for workers, expected in (("1", "1 1"), ("all", f"{os.cpu_count()} {os.cpu_count()}")):
        with tempfile.TemporaryDirectory(prefix="ray", dir="/tmp") as scratch:
            env = {**os.environ, "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER": "0", "RAY_TMPDIR": scratch}
            env.pop("RAY_ADDRESS", None)
            out = subprocess.run([sys.executable, "-c", code, workers], capture_output=True, text=True, env=env,
                                 timeout=120)
        assert out.returncode == 0, out.stderr[-500:]
        assert out.stdout.strip().splitlines()[-1] == expected
