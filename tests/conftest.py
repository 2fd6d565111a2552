import os

import pytest

# Network tests stay on loopback: Ray reads this when it is first imported, by any test
os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")
# One OpenMP thread per process (this one and every process it starts): two test workers on two cores
# whose torch threads spin-wait on a contended core took 10 times as long (a GP test: 9 s, then 104 s)
os.environ.setdefault("OMP_NUM_THREADS", "1")

from tasktune.task.execution import Executor
from tools import ON_CI, missing, require_command
from tasktune.spec.loader import load_task


@pytest.fixture(scope="session")
def peg_task():
    return load_task("peg-in-hole")


@pytest.fixture(scope="session")
def executor(peg_task):
    with Executor(peg_task) as ex:
        yield ex


@pytest.fixture(scope="session")
def once_per_session(tmp_path_factory, worker_id):
    """`compute(name, make)`: a deterministic, JSON-able reference made once per test session, by the
    first xdist worker that asks (the others wait for it and read it), not once per worker."""
    import json

    from filelock import FileLock

    def compute(name: str, make):
        if worker_id == "master":  # no xdist: nobody to share with
            return make()
        path = tmp_path_factory.getbasetemp().parent / f"{name}.json"  # the session's, above every worker's
        with FileLock(f"{path}.lock"):
            if not path.is_file():
                path.write_text(json.dumps(make()))
            return json.loads(path.read_text())

    return compute


@pytest.fixture(scope="session")
def serial_logs(peg_task, tmp_path_factory, once_per_session):
    """Every plan's run log on the serial evaluator: the reference the pool's and Ray's must equal."""
    from tasktune.optim.evaluators import SerialEvaluator
    from runlogs import every_log

    def make():
        evaluator = SerialEvaluator(peg_task)
        try:
            return every_log(evaluator, peg_task, tmp_path_factory.mktemp("serial"))
        finally:
            evaluator.close()

    return once_per_session("evaluators-serial", make)


@pytest.fixture(scope="session")
def display():
    """A virtual X display (Xvfb) for the PyBullet GUI, started and stopped by this test session.

    Rendering in "human" mode opens the GUI, which needs a display; this machine has none, so the
    tests that check it run under Xvfb (skipped where it is missing; failed on CI, whose .ci/run installs it)."""
    import os
    import shutil
    import subprocess
    import time

    require_command("Xvfb", "xvfb", "the PyBullet GUI needs a display")
    for number in range(90, 140):
        if not os.path.exists(f"/tmp/.X11-unix/X{number}") and not os.path.exists(f"/tmp/.X{number}-lock"):
            break
    server = subprocess.Popen(["Xvfb", f":{number}", "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 10
    while not os.path.exists(f"/tmp/.X11-unix/X{number}"):
        if server.poll() is not None or time.monotonic() > deadline:
            missing(f"Xvfb did not start on display :{number}")
        time.sleep(0.05)
    previous = os.environ.get("DISPLAY")
    os.environ["DISPLAY"] = f":{number}"
    yield f":{number}"
    if previous is None:
        os.environ.pop("DISPLAY", None)
    else:
        os.environ["DISPLAY"] = previous
    server.terminate()
    server.wait(timeout=10)


def _skipped(config) -> int:
    reporter = config.pluginmanager.get_plugin("terminalreporter")
    return len(reporter.stats.get("skipped", [])) if reporter is not None else 0


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    """The skip count, always; on CI (CI=true) a skip fails the run."""
    skipped = _skipped(config)
    terminalreporter.write_line(f"skipped tests: {skipped}" + (" (CI=true: none allowed)" if ON_CI else ""))


def pytest_sessionfinish(session, exitstatus):
    if ON_CI and not hasattr(session.config, "workerinput") and _skipped(session.config) and exitstatus == 0:
        session.exitstatus = pytest.ExitCode.TESTS_FAILED
