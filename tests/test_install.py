"""A locked install: constraints.txt pins every package `make demo` and `make test` install, with exact
versions, and what is installed here is exactly that (a shipped benchmark reproduces next year only if
Optuna, cma, SB3, numpy... are the versions that made it)."""

from __future__ import annotations

import re
import sysconfig
from importlib import metadata
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LOCK = ROOT / "constraints.txt"


def canonical(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def locked() -> dict[str, str]:
    versions = {}
    for number, line in enumerate(LOCK.read_text().splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        name, sep, version = line.partition("==")
        assert sep and name and version and not re.search(r"[<>=!~;@ ]", version), \
            f"constraints.txt line {number}: '{line}' is not NAME==VERSION"
        versions[canonical(name)] = version
    return versions


def installed() -> dict[str, str]:
    """What pip installed into this environment (Ray puts its vendored psutil and colorama on sys.path once
    imported: those are Ray's files, not installs)."""
    site = {Path(p).resolve() for p in (sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"])}
    versions = {canonical(d.metadata["Name"]): d.version for d in metadata.distributions()
                if Path(d.locate_file("")).resolve() in site}
    versions.pop("tasktune", None)
    return versions


def test_every_installed_package_is_the_locked_version():
    lock, here = locked(), installed()
    differ = {name: f"{version} installed, {lock.get(name, 'not in the lock')} locked"
              for name, version in here.items() if lock.get(name) != version}
    assert not differ, differ
    assert not set(lock) - set(here), f"locked but not installed: {sorted(set(lock) - set(here))}"


def test_the_lock_pins_what_the_project_asks_for():
    """Each dependency of pyproject.toml, extras included, is in the lock; torch is the CPU build."""
    import tomllib

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    wanted = project["dependencies"] + [d for extra in project["optional-dependencies"].values() for d in extra]
    names = {canonical(re.split(r"[<>=!~\[; ]", d, maxsplit=1)[0]) for d in wanted}
    assert names <= set(locked()), sorted(names - set(locked()))
    assert locked()["torch"].startswith("2.13.0")


def test_the_makefile_installs_with_the_lock():
    """Every pip install of the set-up target goes through the constraints file."""
    makefile = (ROOT / "Makefile").read_text()
    setup = makefile.split("$(STAMP):", 1)[1].split("\n\n", 1)[0]
    installs = [line for line in setup.splitlines() if "pip install" in line]
    assert installs and all("-c $(LOCK)" in line for line in installs), installs
    assert re.search(r"^LOCK := constraints\.txt$", makefile, re.M)
