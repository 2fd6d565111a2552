"""The `tasktune` command line: thin; every command is a call into the library."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import numpy as np
import typer
from rich.console import Console
from rich.table import Table

from .errors import TaskTuneError

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="Find the execution parameters of robot tasks by trial and error in simulation.")
bench_app = typer.Typer(no_args_is_help=True, help="Benchmarks (speed, agreement, optimizers).")
app.add_typer(bench_app, name="bench")

TASK_HELP = "A built-in task name (peg-in-hole, peg-grasp) or a path to a task file."
SET_HELP = "Override a parameter (grasp.x=0.004) or a task-file field (objects.hole.radius=0.031)."


def console() -> Console:
    return Console(highlight=False)


def parse_pair(text: str, option: str) -> tuple[float, float]:
    parts = text.split(",")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        values = ()
    if len(values) != 2 or not all(np.isfinite(values)):
        raise TaskTuneError(f"{option}: expected X,Y in metres, got '{text}'")
    return values  # type: ignore[return-value]


def print_json(data: dict) -> None:
    typer.echo(json.dumps(data))


def result_table(title: str, result) -> Table:
    table = Table(title=title, show_header=False, title_justify="left")
    table.add_column("field", style="bold")
    table.add_column("value")
    flags = {"grasped": result.grasped, "collided": result.collided, "centered": result.centered,
             "inserted": result.inserted}
    for name, value in flags.items():
        table.add_row(name, "[green]yes[/]" if value else "[red]no[/]")
    table.add_row("reward (eq. 6)", f"{result.reward:+.4f}")
    table.add_row("failure", result.failure or "-")
    table.add_row("parameters", "  ".join(f"{k}={v:+.4f}" for k, v in result.params.items()))
    table.add_row("vision error", f"{result.vision_error[0]:+.4f}, {result.vision_error[1]:+.4f} m")
    d = result.distances
    table.add_row("distances", f"d_go={d.d_go:.4f} d_hgo={d.d_hgo:.4f} d_fo={d.d_fo:.4f} d_ot={d.d_ot:.4f} m")
    for name, pose in result.object_poses.items():
        table.add_row(f"{name} final", "x={:+.4f} y={:+.4f} z={:+.4f} m".format(*pose["position"]))
    table.add_row("simulation", f"{result.sim_steps} steps, {result.sim_time_s:.2f} s simulated, "
                                f"{result.wall_time_s:.3f} s wall")
    return table


@app.command()
def run(
    task: str = typer.Argument(..., help=TASK_HELP),
    set_: list[str] = typer.Option([], "--set", help=SET_HELP),
    vision_error: Optional[str] = typer.Option(
        None, "--vision-error", help="Detected minus true object position X,Y (m), or 'sample' to draw it."),
    seed: int = typer.Option(0, "--seed", help="Seed of a sampled vision error."),
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object."),
    forces: bool = typer.Option(False, "--forces", help="With --json, include the force/torque histories."),
    gui: bool = typer.Option(False, "--gui", help="Watch in the PyBullet GUI."),
    video: Optional[Path] = typer.Option(None, "--video", help="Write an animated GIF of the execution."),
) -> None:
    """Execute a task once and report what happened."""
    from .execution import Executor
    from .scenario import sample_scenario
    from .sim.camera import GifCamera
    from .task.loader import load_task

    definition = load_task(task, set_)
    if vision_error == "sample":
        vision = sample_scenario(definition, np.random.default_rng(seed)).vision_error
    else:
        vision = parse_pair(vision_error, "--vision-error") if vision_error else (0.0, 0.0)
    if video is not None and video.suffix.lower() != ".gif":
        raise TaskTuneError(f"--video: expected a .gif file, got '{video}'")
    camera = GifCamera(definition.spec.camera) if video else None
    with Executor(definition, gui=gui) as executor:
        result = executor.execute(vision_error=vision, camera=camera)
    if camera is not None:
        camera.save(video)
    if json_out:
        print_json(result.to_dict(include_forces=forces))
    else:
        console().print(result_table(f"{definition.name}: one execution", result))
        if video:
            console().print(f"video: {video}")


@app.command()
def demo() -> None:
    """The main job on the built-in peg-in-hole: a programming error and a vision error, then corrected."""
    from .demo import run_demo

    run_demo(console())


@bench_app.command("sim")
def bench_sim(
    runs: int = typer.Option(20, min=3, help="Executions timed per kind."),
    offsets: int = typer.Option(120, min=10, help="Boundary offsets compared against the fine reference."),
    seed: int = typer.Option(0),
    json_out: bool = typer.Option(False, "--json"),
) -> None:
    """Median wall time of a full and a grasp-only execution, and agreement with a fine reference."""
    from .bench.sim_speed import run_sim_benchmark

    report = run_sim_benchmark(runs=runs, offsets=offsets, seed=seed, progress=not json_out)
    if json_out:
        print_json(report)
    else:
        console().print(report["markdown"])
