"""`tasktune report`: the reproduction page, built from the artefacts."""

from __future__ import annotations

from pathlib import Path

import typer

from .. import paths
from .options import output_directory


def report(
    out: Path = typer.Option(paths.REPORT, "--out", callback=output_directory,
                             help="Directory of the page: index.html, report.md, img/."),
    root: Path = typer.Option(Path("."), "--root", help="Where the artefacts are read from (benchmarks/, models/, ...)."),
    benchmark: list[Path] = typer.Option(
        [], "--benchmark", help="An optimizer benchmark directory (repeatable; default: "
        "benchmarks/results/optimizers and every benchmarks/results/optimizers-* beside it)."),
    no_sim: bool = typer.Option(False, "--no-sim", help="Leave out Figure 3 and the demo GIF (the only parts "
                                "that execute the simulator, a few seconds)."),
) -> None:
    """The paper's tables and figures beside ours on one self-contained page (DIR/index.html, and
    DIR/report.md with the same tables); recomputes nothing expensive."""
    from ..report import build_report
    from .present import report_lines

    for line in report_lines(build_report(out, root, benchmarks=benchmark or None, simulate=not no_sim)):
        typer.echo(line)
