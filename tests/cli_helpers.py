import contextlib
import io
import json
import os
import signal
import subprocess
import sys
import time
import traceback
from pathlib import Path

ENTRY = [sys.executable, "-c", "import sys; from tasktune.console import main; sys.exit(main())"]


def tasktune(*args, cwd=None, timeout=300, env=None):
    """Run the installed console entry point as a user would."""
    full_env = {**os.environ, **(env or {})}
    return subprocess.run([*ENTRY, *args], capture_output=True, text=True, cwd=cwd, timeout=timeout, env=full_env)


def tasktune_in_process(argv, cwd: Path) -> tuple[int, str, str]:
    """Run the console entry point in this process (as a user would, but faster than a subprocess),
    without a display (so that --gui is refused, not opened)."""
    from tasktune.console import main

    out, err = io.StringIO(), io.StringIO()
    previous, display = os.getcwd(), os.environ.pop("DISPLAY", None)
    os.chdir(cwd)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(list(argv), route_c_stdout=False)
            except SystemExit as exc:
                code = exc.code
            except Exception:  # what a user would see: the traceback, and Python's exit code 1
                traceback.print_exc()
                code = 1
    finally:
        os.chdir(previous)
        if display is not None:
            os.environ["DISPLAY"] = display
    return code, out.getvalue(), err.getvalue()


def tasktune_here(*args, cwd=".") -> subprocess.CompletedProcess:
    """`tasktune ARGS` in this process, answered as `tasktune` answers (returncode, stdout, stderr)."""
    return subprocess.CompletedProcess(args, *tasktune_in_process(args, Path(cwd)))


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
