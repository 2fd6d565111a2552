"""Benchmark row files (CSV, one row appended per finished piece of work): read so that a row cut by a
kill is dropped, and the next rerun appends after the last complete one."""

from __future__ import annotations

from pathlib import Path


def complete_lines(text: str) -> str:
    """`text` up to its last complete line (a process killed while writing leaves a partial one)."""
    return text if not text or text.endswith("\n") else text[: text.rfind("\n") + 1]


def finished_text(path: Path) -> str:
    """A row file's complete lines ('' when there is none); a cut last line is dropped from the file too,
    so that the next appended row starts a line of its own."""
    if not path.is_file():
        return ""
    text = path.read_text()
    if (kept := complete_lines(text)) != text:
        path.write_text(kept)
    return kept


def matches(row: dict, settings: dict) -> bool:
    """Whether a row (read as text) was made with these settings."""
    return all(str(row[k]) == str(v) for k, v in settings.items())
