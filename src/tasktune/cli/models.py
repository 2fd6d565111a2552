"""The trained models' commands: `train`, `evaluate`, `plot`, `ship` and `calibrate` (the fictitious cell)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from ..rl.ids import EVALUATION_SEED
from .options import (CELL_HELP, CellFile, JsonOut, Robot, cell_choice, cell_name, output_directory, output_file,
                      print_json, show)


def train(
    model: str = typer.Argument(..., help="A model of rl/hyperparams.yaml, e.g. position, insertion-forces "
                                "(an unknown name lists them all)."),
    steps: Optional[int] = typer.Option(None, "--steps", min=1, help="Learning steps (default: the YAML's)."),
    seed: Optional[int] = typer.Option(None, "--seed", min=0, help="Seed of a new run (default 0; a resume keeps its own)."),
    out: Optional[Path] = typer.Option(None, "--out", callback=output_directory,
                                       help="Run directory (default runs/train/<model>-s<seed>)."),
    set_: list[str] = typer.Option([], "--set", help="Override a hyperparameter, e.g. learning_rate=0.0005."),
) -> None:
    """Train a TD3 model; an interrupted run resumes from its last checkpoint in the same --out."""
    from .. import paths
    from ..rl.hyperparams import parse_overrides
    from ..rl.train import train as run_training
    from .present import console, training_lines

    overrides = parse_overrides(model, set_)
    out = out or paths.training_dir(model, seed or 0)
    summary = run_training(model, out, steps=steps, seed=seed, overrides=overrides)
    for line in training_lines(summary, out):
        console().print(line)


def evaluate(
    run_dir: Path = typer.Argument(..., help="A training run directory."),
    episodes: int = typer.Option(100, "--episodes", min=1),
    seed: int = typer.Option(EVALUATION_SEED, "--seed", min=0),
    sim: bool = typer.Option(False, "--sim", help="Execute in the PyBullet cell instead of the fictitious one."),
    vision_error: Optional[bool] = typer.Option(None, "--vision-error/--no-vision-error",
                                                help="Episodes with vision errors (default: as trained)."),
    task: Optional[str] = typer.Option(None, "--task", help="With --sim, for the generalist "
                                       "(models/generic-insertion-forces): execute this task file's insertion "
                                       "(a built-in name or a path)."),
    cell: str = typer.Option("pybullet", "--cell", callback=cell_name, help="With --sim: " + CELL_HELP),
    cell_file: CellFile = None,
    robot: Robot = None,
    json_out: JsonOut = False,
) -> None:
    """Success rate and required steps of a trained model on fresh seeded episodes."""
    from ..rl.evaluate import evaluate as run_evaluation
    from .present import evaluation_table

    report = run_evaluation(run_dir, episodes, seed, sim, vision_error, progress=not json_out,
                            cell=cell_choice(cell, cell_file, robot), task=task)
    show(report, json_out, lambda r: evaluation_table(r, f"{run_dir} on {r['env_id']}"))


def plot(
    path: Path = typer.Argument(..., help="A training run directory, or a recording (.h5)."),
    out: Optional[Path] = typer.Option(None, "--out", callback=output_directory, help="Directory for the pictures "
                                       "(default: beside PATH; for a run, RUN-learning.png)."),
) -> None:
    """A training run: success rate, episode length and reward against learning steps (Figures 5-12).
    A recording: heat maps of peak lateral force, peak torque and outcome over its grid, with how
    observable each offset axis is from the histories; of a grasp, also where the part is held (the
    flat-finger question)."""
    from .present import console, picture_lines

    if path.suffix == ".h5":
        from ..forces.pictures import draw

        drawn = draw(path, out)
    else:
        from ..rl.plot import plot_training

        if out is not None:
            out.mkdir(parents=True, exist_ok=True)
        drawn = [(plot_training(path, out / f"{path.name}-learning.png" if out else None), {}, "")]
    for line in picture_lines(drawn):
        console().print(line)


def ship(
    run_dir: Path = typer.Argument(..., help="A training run directory (tasktune train --out)."),
    out: Path = typer.Option(..., "--out", callback=output_directory,
                             help="Where the model ships (models/NAME); may be RUN_DIR itself."),
) -> None:
    """Ship a trained model: its best model made small for inference (actor kept, critics zeroed,
    optimizer moments dropped, deflated; predictions checked identical), with its config,
    evaluations, training summary, logs and learning curve."""
    from ..rl.ship import ship as ship_model
    from .present import console

    shipped = ship_model(run_dir, out)
    console().print(f"{shipped['model']}: {shipped['bytes'] / 1e6:.2f} MB (from {shipped['bytes_before'] / 1e6:.2f} MB)")


def calibrate(
    cases: int = typer.Option(600, "--cases", min=50, help="PyBullet executions to fit on, and as many to check."),
    seed: int = typer.Option(0, "--seed", min=0),
    write: bool = typer.Option(False, "--write", help="Save the fitted constants as the package's calibration "
                               "(or to --calibration)."),
    calibration: Optional[Path] = typer.Option(
        None, "--calibration", callback=output_file, help="The file --write saves the constants to (default: the "
        "package's rl/calibration.yaml, the one the fictitious cell loads); another file leaves the package's untouched."),
    from_cases: Optional[Path] = typer.Option(None, "--from-cases", help="Refit on saved PyBullet outcomes."),
    cases_out: Optional[Path] = typer.Option(None, "--cases-out", callback=output_file,
                                             help="Also save the PyBullet outcomes collected (JSON, for --from-cases)."),
    json_out: JsonOut = False,
) -> None:
    """Fit the fictitious cell to PyBullet and report their agreement on grasped / collided / inserted."""
    from ..rl.calibrate import calibrate as run_calibration
    from .present import calibration_lines, console

    report = run_calibration(cases, cases, seed, progress=not json_out, write=write, out=calibration,
                             cases_out=cases_out, cases_in=from_cases)
    if json_out:
        print_json(report)
        return
    for line in calibration_lines(report):
        console().print(line)
