"""R4, determinism: serial, process-pool and Ray evaluators give bit-identical run logs on the real cell,
with optimizers whose next proposal depends on what the last executions returned. The batch plan is the
run's own (--batch), so how many workers run it decides its speed, never its result. Every plan on Ray's
actors is checked on a cluster, in test_ray_cluster; a local Ray here runs the asked-ahead search."""

import json
import os

import pytest

from tasktune.optim.evaluators import PoolEvaluator, RayEvaluator, SerialEvaluator
from tasktune.optim.run import Optimization, Phase, RunSpec
from tasktune.spec.scenario import Scenario
from runlogs import OPTIMIZERS, name, run_log, without_timing
from tools import require_command, require_module


@pytest.fixture(scope="module")
def serial(serial_logs):
    return {o: serial_logs[name(o)] for o in OPTIMIZERS}


@pytest.fixture(scope="module")
def ray_evaluator(peg_task, tmp_path_factory):
    ray = require_module("ray", "the Ray extra: pip install 'tasktune[ray]'")
    os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"  # every Ray socket on 127.0.0.1
    os.environ.setdefault("RAY_TMPDIR", str(tmp_path_factory.mktemp("ray")))
    evaluator = RayEvaluator(peg_task, workers=2)
    yield evaluator
    evaluator.close()
    ray.shutdown()


LOCAL_RAY = """
import json, os, subprocess, sys
import ray  # imported before tasktune sets the variable, as a caller's script may
from tasktune.optim.evaluators import make_evaluator
from tasktune.optim.pools import processes
from tasktune.spec.loader import load_task
n = None if sys.argv[1] == "all" else int(sys.argv[1])
pool = processes(n, ray=True).workers
evaluator = make_evaluator(load_task("peg-in-hole"), n, ray=True)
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
listening = [l.split()[3] for l in listing.splitlines() if any(f"pid={pid}," in l for pid in ours)]
print(json.dumps({"sizes": [pool, evaluator.workers, int(ray.cluster_resources()["CPU"])], "listening": listening}))
evaluator.close()
ray.shutdown()
"""


def test_a_local_ray_has_the_cpus_asked_for_and_listens_on_loopback_only():
    """`record --ray --workers 1` (the scaling baseline) had two actors on this 2-CPU machine, and
    `bench optimizers --ray --workers 1` ran two processes at a time: the local Ray a run of one worker
    starts has one CPU, its pool of processes one process, its evaluator one actor; with no number, every
    CPU. And connect_ray keeps that local Ray on 127.0.0.1 even when ray was imported before the variable
    was set (Ray reads it at import; set after, its daemons listened on every interface)."""
    import subprocess
    import sys
    import tempfile

    require_module("ray", "the Ray extra: pip install 'tasktune[ray]'")
    require_command("ss", "iproute2", "the local Ray's sockets are listed with it")
    cpus = os.cpu_count()
    for workers, expected in (("1", [1, 1, 1]), ("all", [cpus] * 3)):
        with tempfile.TemporaryDirectory(prefix="ray", dir="/tmp") as scratch:  # Ray's socket paths must be short
            env = {k: v for k, v in os.environ.items() if k not in ("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "RAY_ADDRESS")}
            env["RAY_TMPDIR"] = scratch
            done = subprocess.run([sys.executable, "-c", LOCAL_RAY, workers], capture_output=True, text=True,
                                  env=env, timeout=120)
        assert done.returncode == 0, done.stderr[-2000:]
        report = json.loads(done.stdout.strip().splitlines()[-1])
        assert report["sizes"] == expected, workers
        assert report["listening"], "no listening socket of the local Ray found"
        assert all(a.startswith(("127.0.0.1:", "[::ffff:127.0.0.1]:")) for a in report["listening"]), report


def test_the_trajectories_depend_on_the_feedback(serial):
    """Not a test of evaluators: a check that these optimizers do move (so that equal logs mean something)."""
    for optimizer, log in serial.items():
        params = [json.dumps(e["params"], sort_keys=True) for e in log[1:]]
        assert len(log) == 15 and len(set(params)) > 5, optimizer


def test_the_batch_is_the_plan_and_the_log_records_it(serial):
    """--batch 2 is another plan (a CMA-ES population that is a multiple of 2, the batch hill climber asking 2
    at once): another trajectory, and the header says which plan made it."""
    assert serial[("cma", "joint", 2)][1:] != serial[("cma", "joint", None)][1:]
    assert serial[("hill-climb-batch", "joint", 2)][0]["batch"] == 2
    assert serial[("cma", "joint", None)][0]["batch"] is None and "parallel" not in serial[("cma", "joint", None)][0]


@pytest.fixture(scope="module")
def pool(peg_task):
    evaluator = PoolEvaluator(peg_task, workers=2)  # its workers build their cells once, for every test
    yield evaluator
    evaluator.close()


@pytest.mark.parametrize("optimizer", OPTIMIZERS, ids=name)
def test_two_workers_in_a_process_pool_write_the_serial_run_log(optimizer, peg_task, serial, pool, tmp_path):
    assert run_log(pool, peg_task, tmp_path, *optimizer) == serial[optimizer]


def test_the_assembly_by_actions_is_the_same_on_every_evaluator(tmp_path):
    """Three actions, each tuned in turn (the later ones not executed): serial = pool = the same log."""
    from tasktune.spec.loader import load_task

    task = load_task("assembly")
    logs = []
    for kind, evaluator in (("serial", SerialEvaluator(task)), ("pool", PoolEvaluator(task, workers=2))):
        try:
            logs.append(run_log(evaluator, task, tmp_path / kind, "hill-climb", "actions", None, task="assembly",
                                budget=10))
        finally:
            evaluator.close()
    assert len(logs[0]) == 11 and logs[0] == logs[1]


def test_random_search_asked_ahead_stops_where_one_at_a_time_stops(peg_task, pool, ray_evaluator):
    """With 2 workers random search asks 16 candidates at once (its proposals need no results), yet the run
    is the one-at-a-time run: the same executions, ending at the same first success."""
    class Counting:
        """The evaluator, with the size of every batch of jobs it is handed."""

        def __init__(self, evaluator):
            self.evaluator, self.workers, self.sizes = evaluator, evaluator.workers, []

        def stream(self, jobs):
            self.sizes.append(len(jobs))
            return self.evaluator.stream(jobs)

    def run(evaluator):
        scenario = Scenario((0.002, -0.001), {"grasp.x": 0.004}).as_dict()
        records = Optimization(RunSpec(task="peg-in-hole", phases=[Phase("random", "joint")], seed=0, budget=40,
                                       scenario=scenario), evaluator, task=peg_task).run().records
        return [(r.params, without_timing(r.task.as_dict())) for r in records]

    serial, pooled = Counting(SerialEvaluator(peg_task)), Counting(pool)
    one_at_a_time = run(serial)
    assert run(pooled) == one_at_a_time and run(ray_evaluator) == one_at_a_time
    assert set(serial.sizes) == {1} and pooled.sizes[1] == 16  # after the programmed parameters
    serial.evaluator.close()
    assert 8 < len(one_at_a_time) < 40 and one_at_a_time[-1][1]["success"]
    assert not any(task["success"] for _, task in one_at_a_time[:-1])


def test_a_pool_starts_every_worker_before_the_first_execution(peg_task):
    """The executor spawns a process only when no worker is idle: a run starting with one execution got
    its second worker seconds into the run. Both must be up (and distinct) once the pool exists."""
    evaluator = PoolEvaluator(peg_task, workers=2)
    try:
        processes = list(evaluator.pool._processes.values())
        assert len(processes) == 2 and all(p.is_alive() for p in processes)
    finally:
        evaluator.close()
