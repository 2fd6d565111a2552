"""Tests that need a tool outside Python (Xvfb, Chromium, `ss`) or an optional package (Ray, rl_zoo3,
playwright): skipped where it is missing, and failed instead under CI=true, where .ci/run installs
every one of them, so that CI can never go green by skipping."""

from __future__ import annotations

import importlib
import os
import shutil

import pytest

ON_CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")


def missing(reason: str):
    """Skip (a developer's machine), or fail (CI) because `reason`."""
    if ON_CI:
        pytest.fail(f"{reason}; under CI=true a missing tool fails the test instead of skipping it")
    pytest.skip(reason)


def require_command(name: str, package: str, why: str) -> str:
    """The path of a command, or a skip (a failure on CI) naming the Debian package that provides it."""
    path = shutil.which(name)
    if path is None:
        missing(f"{name} is not installed (apt-get install {package}): {why}")
    return path


def require_module(name: str, why: str):
    """An optional Python package, imported, or a skip (a failure on CI)."""
    try:
        return importlib.import_module(name)
    except ImportError:
        missing(f"{name} is not installed ({why})")
