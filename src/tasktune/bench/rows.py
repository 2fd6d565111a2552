"""Benchmark row files (CSV, one row appended per finished piece of work): read so that a row cut by a
kill is dropped, and the next rerun appends after the last complete one."""

from __future__ import annotations

import csv
import hashlib
from collections import Counter
from pathlib import Path

from ..errors import TaskTuneError

# what in a model directory decides its proposals (the logs, curves and timings do not)
MODEL_FILES = ("best_model.zip", "model.zip", "config.yaml")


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


def parse_row_file(path: Path, text: str, columns: list[str], added_later: set[str]) -> tuple[list[dict], bool]:
    """The complete rows of a row file's text, and whether its header is an older one: a header lacking only
    columns added later gets them, empty, in every row; any other header is another version's file."""
    lines = complete_lines(text).splitlines()
    header = next(csv.reader(lines[:1]), None)
    rows = list(csv.DictReader(lines))
    if header is None or header == columns:
        return rows, False
    if set(columns) - set(header) <= added_later and set(header) <= set(columns):
        return [{**dict.fromkeys(columns, ""), **r} for r in rows], True
    raise TaskTuneError(f"{path}: written by another version of the benchmark (columns differ); "
                        "move it away or choose another --out")


def read_row_file(path: Path, columns: list[str], added_later: set[str]) -> list[dict]:
    """The finished rows of a row file (a last line cut by a kill is dropped, from the file too); an older
    header is rewritten once with the new columns, so that the rows appended next line up with it."""
    rows, older = parse_row_file(path, finished_text(path), columns, added_later)
    if older:
        rewrite_rows(path, columns, rows)
    return rows


def rewrite_rows(path: Path, columns: list[str], rows: list[dict]) -> None:
    """The row file written anew: its header (these columns) and these rows."""
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, columns)
        writer.writeheader()
        writer.writerows(rows)


def models_fingerprint(refs: list[str]) -> str:
    """The content of the trained models a row was measured with ('' for none), so that a row is reused only
    with the very same models: a model shipped again has its rows measured again, never mixed with old ones.
    A directory counts by its model files' bytes (wherever it lies), a file by its bytes, anything else (a
    lookup's settings) by its text."""
    if not refs:
        return ""
    digest = hashlib.sha256()
    for ref in sorted(refs):
        path = Path(ref)
        if path.is_dir():
            for name in MODEL_FILES:
                if (path / name).is_file():
                    digest.update(name.encode() + b"\0" + (path / name).read_bytes())
        elif path.is_file():
            digest.update(path.name.encode() + b"\0" + path.read_bytes())
        else:
            digest.update(ref.encode())
        digest.update(b"\0")
    return digest.hexdigest()[:16]


def drop_other_models(path: Path, rows: list[dict], columns: list[str], entry_column: str, models: dict[str, str],
                      settings: dict, progress: bool) -> list[dict]:
    """`rows` without those of these entries and settings measured with other models than `models` (per
    entry, its fingerprint), the file rewritten without them: they are measured again, not mixed in."""
    def stale(row: dict) -> bool:
        entry = row[entry_column]
        return entry in models and row.get("models", "") != models[entry] and matches(row, settings)

    kept = [r for r in rows if not stale(r)]
    if len(kept) == len(rows):
        return rows
    rewrite_rows(path, columns, kept)
    if progress:
        for entry, count in Counter(r[entry_column] for r in rows if stale(r)).items():
            print(f"{path}: {count} rows of {entry} were measured with other models (or before models were "
                  "fingerprinted): measuring them again", flush=True)
    return kept
