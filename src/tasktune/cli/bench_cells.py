"""`tasktune bench ...` for cells and robot time: the judges, the transfer to franka-sim, production
against the spiral search, and the search itself."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from .. import paths
from ..errors import TaskTuneError
from .bench import bench_app, listed
from .options import JsonOut, output_directory, output_file, publish_report, show


@bench_app.command("judges")
def bench_judges(
    executions: int = typer.Option(500, "--executions", min=1, help="Random executions on the boundary of success."),
    seed: int = typer.Option(0, "--seed", min=0),
    out: Path = typer.Option(paths.RESULTS / "judges.json", "--out", callback=output_file,
                             help="Where the report is written."),
    json_out: JsonOut = False,
) -> None:
    """The observable judge (a real cell's senses) against the truth judge (PyBullet's ground truth)."""
    from ..bench.judges import run_judge_agreement

    publish_report(run_judge_agreement(executions, seed, progress=not json_out), out, json_out)


@bench_app.command("transfer")
def bench_transfer(
    scenarios: int = typer.Option(10, "--scenarios", min=1, help="Seeded peg-in-hole scenarios (Table 3's list)."),
    budget: int = typer.Option(40, "--budget", min=1, help="Maximum executions of a BOBYQA process."),
    force_budget: int = typer.Option(12, "--force-budget", min=1, help="Maximum executions of the force model."),
    dynamics: str = typer.Option("0.2,0.5", "--dynamics", help="Dynamics factors the robot time is measured at."),
    seed: int = typer.Option(2024, "--seed", min=0),
    out: Path = typer.Option(paths.RESULTS / "transfer", "--out", callback=output_directory,
                             help="Where rows.csv, transfer.json and table.md go."),
    json_out: JsonOut = False,
) -> None:
    """PyBullet's answers in franka-sim (franky-sim's MuJoCo, through franky), and tuning there directly
    (about 7 s of wall time per franka-sim execution: some 30 min for the default 10 scenarios)."""
    from ..bench.transfer import run_transfer

    factors = tuple(float(f) for f in listed(dynamics, "--dynamics") if _factor(f, "--dynamics"))
    report = run_transfer(scenarios, budget, force_budget, seed, factors, out, progress=not json_out)
    show(report, json_out, lambda r: r["markdown"])


def _factor(text: str, option: str) -> bool:
    try:
        value = float(text)
    except ValueError:
        raise TaskTuneError(f"{option}: expected numbers in (0, 1], got '{text}'") from None
    if not 0 < value <= 1:
        raise TaskTuneError(f"{option}: expected numbers in (0, 1], got '{text}'")
    return True


@bench_app.command("production")
def bench_production(
    parts: int = typer.Option(10, "--parts", min=1, help="Parts made per scenario."),
    runs: int = typer.Option(20, "--runs", min=1, help="Seeded scenarios (Table 3's list)."),
    noise: float = typer.Option(0.0005, "--noise", min=0.0, max=0.005,
                                help="Per-part noise on the calibration offset after the first part (m, +- per axis)."),
    budget: int = typer.Option(200, "--budget", min=1, help="Maximum tuning executions on the first part."),
    entries: Optional[str] = typer.Option(None, "--entries", help="Comma-separated, of: programmed, search, "
                                          "bobyqa:stages, bobyqa-linear:stages, search+bobyqa:stages, rl+bobyqa:stages "
                                          "(default all)."),
    seed: int = typer.Option(2024, "--seed", min=0, help="Seed of the scenarios and of the per-part noise."),
    workers: int = typer.Option(2, "--workers", min=1, help="Entries x scenarios run in parallel."),
    out: Path = typer.Option(paths.RESULTS / "production", "--out", callback=output_directory,
                             help="Where rows.csv, production.json, table.md and robot-time.png go."),
    json_out: JsonOut = False,
) -> None:
    """Make N parts per scenario: tuned once (BOBYQA, the RL hybrid) against the spiral search every cycle
    (about 6 min on 2 workers for the defaults; an interrupted run resumes)."""
    from ..bench.production import ENTRIES, run_production

    chosen = listed(entries, "--entries", tuple(ENTRIES)) if entries is not None else tuple(ENTRIES)
    report = run_production(parts, runs, noise, budget, seed, chosen, workers, out, progress=not json_out)
    show(report, json_out, lambda r: r["markdown"])


@bench_app.command("search")
def bench_search(
    error: float = typer.Option(0.004, "--error", min=0.0, max=0.05, help="The vision error's size (m)."),
    scenarios: int = typer.Option(20, "--scenarios", min=1, help="Seeded directions of the error."),
    seed: int = typer.Option(2024, "--seed", min=0),
    out: Path = typer.Option(paths.RESULTS / "search.json", "--out", callback=output_file,
                             help="Where the report is written."),
    json_out: JsonOut = False,
) -> None:
    """The spiral search in one execution against a vision error of a given size (about 1 min)."""
    from ..bench.search import run_search_benchmark

    show(run_search_benchmark(error, scenarios, seed, out, progress=not json_out), json_out, lambda r: r["markdown"])
