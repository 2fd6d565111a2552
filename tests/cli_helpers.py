import json
import os
import signal
import subprocess
import sys
import time

ENTRY = [sys.executable, "-c", "import sys; from tasktune.console import main; sys.exit(main())"]


def tasktune(*args, cwd=None, timeout=300, env=None):
    """Run the installed console entry point as a user would."""
    full_env = {**os.environ, **(env or {})}
    return subprocess.run([*ENTRY, *args], capture_output=True, text=True, cwd=cwd, timeout=timeout, env=full_env)


def kill_when(args, ready, cwd=None, timeout=120, niceness=19):
    """Start `tasktune ARGS` in its own process group and SIGKILL the group once `ready()` holds. Niced, so
    that on a busy machine the run cannot race past the point this process polls for (a real-time
    robot server is run with niceness 0: starved, it would miss its control periods)."""
    proc = subprocess.Popen(["nice", "-n", str(niceness), *ENTRY, *args], cwd=cwd, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + timeout
    while not ready():
        assert proc.poll() is None, "the run ended before it could be killed"
        assert time.monotonic() < deadline, "the run never got far enough to be killed"
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()


def json_output(proc) -> dict:
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


def assert_one_line_error(proc, *fragments):
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    lines = [l for l in proc.stderr.splitlines() if l.startswith("error")]
    assert len(lines) == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
