"""Cell backends by name: each registers under the `tasktune.cells` entry-point group (tasktune's own
PyBullet cell included), so a new backend is a package with an entry point and no change here.

A backend is a class `Backend(spec, gui=False, visual=False, **options)` that implements the protocol
(protocol.Cell); it is imported only when it is asked for.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib.metadata import entry_points
from typing import Any

from ..errors import TaskTuneError
from ..spec.schema import TaskSpec

ENTRY_POINT_GROUP = "tasktune.cells"
DEFAULT = "pybullet"


@dataclass(frozen=True)
class CellChoice:
    """Where every execution of a command goes and how it is judged: a backend's name, its options (a
    cell file, a robot's address, a dry run) and the judge (None: the backend's default). Picklable, so a
    pool's or Ray's workers open the same cell."""

    name: str = DEFAULT
    options: tuple[tuple[str, Any], ...] = ()
    judge: str | None = None

    @classmethod
    def of(cls, cell: "str | CellChoice", judge: str | None = None, **options: Any) -> "CellChoice":
        if isinstance(cell, CellChoice):
            return cell
        return cls(cell, tuple(sorted((k, v) for k, v in options.items() if v is not None and v is not False)), judge)


def _backends() -> dict[str, Any]:
    return {ep.name: ep for ep in entry_points(group=ENTRY_POINT_GROUP)}


def names() -> list[str]:
    """Every backend that can be asked for (listed, not imported)."""
    return sorted(_backends(), key=lambda n: (n != DEFAULT, n))


def check(name: str) -> str:
    """The name, or a one-line error naming the known ones."""
    if name not in _backends():
        raise TaskTuneError(f"--cell: unknown cell '{name}' (known: {', '.join(names())})")
    return name


def describe(name: str) -> str:
    """The first line of the backend's docstring."""
    try:
        doc = (check(name) and _backends()[name].load().__doc__) or ""
    except ImportError as exc:
        return f"(not installed: {exc.name}; pip install 'tasktune[franka]')"
    return doc.strip().splitlines()[0] if doc.strip() else ""


def senses_truth(name: str) -> bool:
    """Whether the backend has a ground truth to judge by (a simulator), as its class declares."""
    return bool(_backends()[check(name)].load().senses_truth)


def open_cell(name: str, spec: TaskSpec, **options: Any):
    """A cell of backend `name` for a task (options: gui, visual, and the backend's own)."""
    return _backends()[check(name)].load()(spec, **options)
