"""Console entry point: keeps stdout clean and turns user errors into one line and exit code 2.

PyBullet's C library prints banners on stdout; they are sent to stderr so that `--json`
output stays parseable. This module must not import pybullet before the redirect.
"""

from __future__ import annotations

import os
import sys


def _route_c_stdout_to_stderr() -> None:
    try:
        sys.stdout.flush()
        saved = os.dup(1)
        os.dup2(2, 1)
        sys.stdout = os.fdopen(saved, "w", buffering=1)
    except (OSError, ValueError):  # no real file descriptors (embedded use): leave as is
        pass


def main(argv: list[str] | None = None, route_c_stdout: bool = True) -> int:
    """The `tasktune` command; `route_c_stdout=False` leaves the process's file descriptors alone
    (for calling it inside another program, such as the tests)."""
    if route_c_stdout:
        _route_c_stdout_to_stderr()
    try:  # typer >= 0.20 vendors click, with Abort and Exit in typer.exceptions
        from typer._click.exceptions import UsageError
        from typer.exceptions import Abort, Exit
    except ImportError:  # pragma: no cover - an older typer on plain click
        from click.exceptions import Abort, Exit, UsageError

    from .errors import TaskTuneError

    try:
        from .cli import app

        result = app(args=argv, prog_name="tasktune", standalone_mode=False)
    except UsageError as exc:
        where = f" ({exc.ctx.command_path})" if exc.ctx is not None else ""
        print(f"error{where}: {exc.format_message()}", file=sys.stderr)
        return _exit(2)
    except TaskTuneError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return _exit(2)
    except (KeyboardInterrupt, Abort):
        print("interrupted", file=sys.stderr)
        return _exit(130)
    except Exit as exc:
        return _exit(exc.exit_code)
    return _exit(result if isinstance(result, int) else 0)


def _exit(code: int) -> int:
    sys.stdout.flush()
    sys.exit(code)
