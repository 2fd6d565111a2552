"""A real Ray cluster, started on its own (`ray start --head`) on loopback: `tasktune optimize` and
`tasktune record` run on it exactly as serially; every Ray socket listens on 127.0.0.1 only; the
cluster is stopped by its own processes' ids (never `ray stop`, which ends every Ray on the machine)."""

import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from cli_helpers import json_output, tasktune
from tools import require_command, require_module

require_module("ray", "the Ray extra: pip install 'tasktune[ray]'")
RAY = Path(sys.executable).with_name("ray")
LOOPBACK = {"RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER": "0"}  # otherwise Ray binds the machine's address


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def group_pids(pgid: int) -> set[int]:
    pids = set()
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if os.getpgid(int(entry.name)) == pgid:
                    pids.add(int(entry.name))
            except (ProcessLookupError, PermissionError):
                pass
    return pids


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """`ray start --head --block` in a process group of its own: its daemons and workers are that group."""
    require_command("ss", "iproute2", "the cluster's sockets are checked with it")
    temp = tmp_path_factory.mktemp("ray")
    port = free_port()
    env = {**os.environ, **LOOPBACK, "RAY_USAGE_STATS_ENABLED": "0", "HOME": str(temp)}
    # Ray's token authentication: the cluster's token, in this HOME, for the head and its clients
    subprocess.run([str(RAY), "get-auth-token", "--generate"], env=env, capture_output=True, check=True)
    head = subprocess.Popen([str(RAY), "start", "--head", "--block", "--node-ip-address", "127.0.0.1", "--port", str(port),
                             "--num-cpus", "2", "--temp-dir", str(temp), "--include-dashboard", "false",
                             "--disable-usage-stats"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    address = f"127.0.0.1:{port}"
    deadline = time.monotonic() + 90
    while True:
        assert head.poll() is None, "ray start exited"
        assert time.monotonic() < deadline, "the Ray head did not come up"
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0 and (temp / "session_latest" / "logs" / "raylet.out").exists():
                break
        time.sleep(0.5)
    time.sleep(2)
    yield {"address": address, "pgid": head.pid, "env": {**LOOPBACK, "HOME": str(temp)}}
    os.killpg(head.pid, signal.SIGTERM)
    try:
        head.wait(timeout=5)  # a head that ignores SIGTERM is killed below, with the rest of its group
    except subprocess.TimeoutExpired:
        pass
    for _ in range(10):
        if not group_pids(head.pid):
            break
        time.sleep(0.2)
    for pid in group_pids(head.pid):  # what did not stop in time: only ours, by id
        os.kill(pid, signal.SIGKILL)


def test_every_ray_socket_listens_on_loopback_only(cluster):
    listing = subprocess.run(["ss", "-ltnpH"], capture_output=True, text=True, check=True).stdout
    ours = group_pids(cluster["pgid"])
    addresses = [line.split()[3] for line in listing.splitlines()
                 if any(f"pid={pid}," in line for pid in ours)]
    assert addresses, "no listening socket of the cluster found"
    loopback = ("127.0.0.1:", "[::ffff:127.0.0.1]:")  # the second: the IPv4 loopback on an IPv6 socket
    assert all(a.startswith(loopback) for a in addresses), addresses


def test_an_optimization_on_the_cluster_is_the_serial_one(cluster, tmp_path, peg_task):
    from tasktune.optim.evaluators import SerialEvaluator
    from tasktune.optim.run import Optimization, RunSpec
    from tasktune.optim.runlog import RunLog

    run = tmp_path / "ray"
    out = json_output(tasktune("optimize", "-o", "cma", "--seed", "3", "--budget", "20", "--until", "budget",
                               "--workers", "2", "--ray-address", cluster["address"], "--out", str(run), "--json",
                               env=cluster["env"]))
    header, entries = RunLog(run).read()
    spec = RunSpec.from_dict(header)
    assert spec.batch is None and len(entries) == out["executions"] == 20  # the plan: no trace of the workers
    serial = Optimization(spec, SerialEvaluator(peg_task), task=peg_task).run()
    assert [r.params for r in serial.records] == [e["params"] for e in entries]
    assert [r.task.reward for r in serial.records] == [e["task"]["reward"] for e in entries]


ON_THE_CLUSTER = """
import json, sys
from pathlib import Path
from runlogs import every_log
from tasktune.optim.evaluators import RayEvaluator
from tasktune.spec.loader import load_task
task = load_task("peg-in-hole")
evaluator = RayEvaluator(task, workers=2, address=sys.argv[1])
logs = every_log(evaluator, task, Path(sys.argv[2]))
evaluator.close()
print(json.dumps(logs))
"""


def test_every_optimizer_on_the_cluster_runs_as_it_runs_serially(cluster, serial_logs, tmp_path):
    """Two Ray actors of a separately started cluster against one process: the same run logs, execution for
    execution, for each kind of optimizer (sequential, asked ahead, a generation, a batch of 2)."""
    import json

    tests = Path(__file__).resolve().parent  # where runlogs is, for the driver the cluster runs
    done = subprocess.run([sys.executable, "-c", ON_THE_CLUSTER, cluster["address"], str(tmp_path)],
                          env={**os.environ, **cluster["env"], "PYTHONPATH": str(tests)}, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    remote = json.loads(done.stdout.strip().splitlines()[-1])
    assert remote.keys() == serial_logs.keys()
    for plan, log in serial_logs.items():
        assert len(log) == 15 and remote[plan] == log, plan  # the header and 14 executions


def test_a_recording_on_the_cluster_is_the_serial_one(cluster, tmp_path):
    from tasktune.forces.recording import record

    small = ["--set", "forces.recordings.insertion.points=4"]
    done = json_output(tasktune("record", "insertion", *small, "--ray-address", cluster["address"],
                                "--out", str(tmp_path / "ray.h5"), "--json", env=cluster["env"]))
    assert done["complete"] and done["workers"] == 2
    record("insertion", "peg-in-hole", tmp_path / "serial.h5", progress=False, overrides=[small[1]])
    with h5py.File(tmp_path / "ray.h5", "r") as a, h5py.File(tmp_path / "serial.h5", "r") as b:
        for name in ("offsets", "done", "forces/insertion", "durations/insertion", "outcome/inserted"):
            assert np.array_equal(a[name][...], b[name][...]), name
