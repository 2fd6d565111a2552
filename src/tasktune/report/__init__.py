"""`tasktune report`: one self-contained page (index.html, and report.md with the same tables) with the
paper's tables and figures beside ours, from the artefacts the other commands produce."""

from .build import build_report

__all__ = ["build_report"]
