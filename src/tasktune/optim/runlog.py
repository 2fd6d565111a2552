"""The run log: one JSON line per execution, appended and flushed to disk as it finishes.

The first line is a header with everything needed to resume the run; a line cut by a crash
is ignored on reading, so at most the execution being written is lost.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from ..errors import TaskTuneError

LOG_NAME = "runlog.jsonl"


class RunLog:
    def __init__(self, path: str | Path):
        path = Path(path)
        self.path = path / LOG_NAME if path.is_dir() or path.suffix != ".jsonl" else path

    @property
    def directory(self) -> Path:
        return self.path.parent

    def exists(self) -> bool:
        return self.path.is_file() and self.path.stat().st_size > 0

    def create(self, header: dict[str, Any]) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with open(self.path, "x") as f:
            f.write(json.dumps({"type": "header", **header}) + "\n")
            f.flush()
            os.fsync(f.fileno())

    def append(self, entries: list[dict[str, Any]]) -> None:
        with open(self.path, "a") as f:
            for entry in entries:
                f.write(json.dumps({"type": "execution", **entry}) + "\n")
            f.flush()
            os.fsync(f.fileno())

    def read(self) -> tuple[dict[str, Any], list[dict[str, Any]]]:
        if not self.exists():
            raise TaskTuneError(f"{self.path}: no run log to resume")
        header, entries = None, []
        with open(self.path) as f:
            lines = f.read().split("\n")
        offset = 0  # bytes up to the current line
        for number, line in enumerate(lines, 1):
            if line.strip():
                try:
                    record = json.loads(line)
                except json.JSONDecodeError:
                    if number < len(lines) - 1:
                        raise TaskTuneError(f"{self.path}: line {number} is not valid JSON") from None
                    with open(self.path, "r+") as f:  # the last line, cut by a crash: drop it
                        f.truncate(offset)
                    break
                if not isinstance(record, dict):
                    raise TaskTuneError(f"{self.path}: line {number} is not a run-log entry")
                if record.get("type") == "header":
                    header = record
                elif record.get("type") == "execution":
                    entries.append(record)
            offset += len(line.encode()) + 1
        if header is None:
            raise TaskTuneError(f"{self.path}: no header line")
        return header, entries
