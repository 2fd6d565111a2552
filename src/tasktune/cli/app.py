"""The `tasktune` command line: thin; every command parses its options, calls one library function and
presents what it returns. One module per command group; the library is imported inside the commands,
so `tasktune --help` starts fast."""

from __future__ import annotations

import os

import typer

from ..cell import VERBOSE_ENV
from . import bench, bench_cells, models, optimize, record, report, run  # noqa: F401 (bench_cells adds commands)

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="Find the execution parameters of robot tasks by trial and error in simulation.")
app.add_typer(bench.bench_app, name="bench")
for command in (run.run, optimize.optimize, optimize.optimizers, run.cells, optimize.demo, models.train,
                models.evaluate, models.plot, models.ship, models.calibrate, record.record, report.report):
    app.command()(command)

@app.callback()
def main_options(verbose: bool = typer.Option(False, "--verbose", help="Show PyBullet's own output.")) -> None:
    if verbose:
        os.environ[VERBOSE_ENV] = "1"  # worker processes inherit it
