"""The one place pybullet is imported: its C library prints banners (`pybullet build time`,
`argv[0]=`) straight to the process's file descriptors, which would land in every command's
output. They are silenced unless TASKTUNE_VERBOSE is set (`tasktune --verbose`, or `--gui`)."""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys

from .. import VERBOSE_ENV


def verbose() -> bool:
    return os.environ.get(VERBOSE_ENV, "") not in ("", "0")


def _flush_c_stdio() -> None:
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):  # no C library to ask (not Linux/macOS): nothing buffered there
        pass


@contextlib.contextmanager
def c_output_silenced(enabled: bool = True):
    """Point file descriptors 1 and 2 at /dev/null while the block runs (C-level output only)."""
    if not enabled or verbose():
        yield
        return
    try:
        sys.stdout.flush()
        sys.stderr.flush()
        saved = (os.dup(1), os.dup(2))
    except (OSError, ValueError):  # no real descriptors (embedded use): leave output alone
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        _flush_c_stdio()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


with c_output_silenced():
    import pybullet as pb  # noqa: E402  (prints its build time on import)
    import pybullet_data  # noqa: E402
    from pybullet_utils.bullet_client import BulletClient  # noqa: E402

__all__ = ["pb", "pybullet_data", "BulletClient", "c_output_silenced", "verbose"]
