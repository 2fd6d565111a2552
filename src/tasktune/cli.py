"""The `tasktune` command line: thin; every command parses its options and calls the library."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Optional

import numpy as np
import typer

from .errors import TaskTuneError
from .present import console

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="Find the execution parameters of robot tasks by trial and error in simulation.")
bench_app = typer.Typer(no_args_is_help=True, help="Benchmarks (speed, agreement, optimizers, models, soak).")
app.add_typer(bench_app, name="bench")

DEFAULT_OPTIMIZER = "bobyqa"  # the fastest training-free method in `tasktune bench optimizers`
TASK_HELP = "A built-in task name (peg-in-hole, peg-grasp) or a path to a task file."
SET_HELP = "Override a parameter (grasp.x=0.004) or a task-file field (objects.hole.radius=0.031)."
WARM_EXECUTIONS = 3


@app.callback()
def main_options(verbose: bool = typer.Option(False, "--verbose", help="Show PyBullet's own output.")) -> None:
    if verbose:
        from .sim import VERBOSE_ENV

        os.environ[VERBOSE_ENV] = "1"  # worker processes inherit it


def print_json(data: dict) -> None:
    typer.echo(json.dumps(data))


def publish_report(report: dict, out: Path, json_out: bool) -> None:
    """A benchmark's report: written to `out` as JSON, printed as JSON or as its Markdown table."""
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=2))
    if json_out:
        print_json(report)
    else:
        console().print(report["markdown"])


def _blocking_file(path: Path, itself: bool) -> Path | None:
    """The existing file that keeps `path` from being written (a file where a directory must be)."""
    for part in ([path] if itself else []) + list(path.parents):
        if part.exists() and not part.is_dir():
            return part
    return None


def output_directory(path: Optional[Path]) -> Optional[Path]:
    """An --out directory: checked before anything runs, so a long run cannot fail at its end."""
    if path is not None and (blocking := _blocking_file(path, itself=True)) is not None:
        raise typer.BadParameter(f"{blocking} is a file, not a directory")
    return path


def output_file(path: Optional[Path]) -> Optional[Path]:
    """An --out file: its directory must be one (or creatable)."""
    if path is not None and (blocking := _blocking_file(path, itself=False)) is not None:
        raise typer.BadParameter(f"{blocking} is a file, not a directory")
    if path is not None and path.is_dir():
        raise typer.BadParameter(f"{path} is a directory, not a file")
    return path


def parse_pair(text: str, option: str) -> tuple[float, float]:
    parts = text.split(",")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        values = ()
    if len(values) != 2 or not all(np.isfinite(values)):
        raise TaskTuneError(f"{option}: expected X,Y in metres, got '{text}'")
    return values  # type: ignore[return-value]


VISION_HELP = ("Detected minus true position, X,Y in metres (the task's vision object) or NAME=X,Y (repeat it for "
               "several objects); 'sample' or 'none'.")


def parse_vision(items: list[str], objects) -> str | dict:
    """--vision-error values: 'sample', 'none', or errors given as X,Y and NAME=X,Y."""
    if len(items) == 1 and items[0] in ("sample", "none"):
        return items[0]
    errors: dict = {}
    for item in items:
        if item in ("sample", "none"):
            raise TaskTuneError(f"--vision-error: '{item}' cannot be combined with given errors")
        name, sep, pair = item.rpartition("=")
        if sep and name not in objects:
            raise TaskTuneError(f"--vision-error: unknown object '{name}' (known: {', '.join(objects)})")
        key = name if sep else None
        if key in errors:
            raise TaskTuneError(f"--vision-error: {name or 'the vision object'} is given twice")
        errors[key] = parse_pair(pair, "--vision-error")
    return errors


def vision_choice(items: list[str], definition):
    parsed = parse_vision(items, definition.spec.objects)
    if isinstance(parsed, dict):  # a bare X,Y is the task's vision object's
        return {(definition.vision_object if k is None else k): v for k, v in parsed.items()}
    return parsed


def action_models(items: list[str], definition, option: str) -> dict[str, str]:
    """ACTION=DIR pairs (comma-separated, repeatable) -> {action: model directory}, validated."""
    models = {}
    for item in items:
        for part in filter(None, (p.strip() for p in item.split(","))):
            action, sep, directory = part.partition("=")
            if not sep or not directory:
                raise TaskTuneError(f"{option}: expected ACTION=DIR, got '{part}'")
            if action not in [a.name for a in definition.spec.actions]:
                known = ", ".join(a.name for a in definition.spec.actions)
                raise TaskTuneError(f"{option}: unknown action '{action}' in {definition.name} (actions: {known})")
            models[action] = directory
    return models


def parse_programming_error(text: str, space):
    if text in ("sample", "none"):
        return text
    errors = {}
    for item in filter(None, (p.strip() for p in text.split(","))):
        name, sep, value = item.partition("=")
        if not sep:
            raise TaskTuneError(f"--programming-error: expected NAME=VALUE[,NAME=VALUE...], got '{item}'")
        if name not in space:
            raise TaskTuneError(f"--programming-error: unknown parameter '{name}' (known: {', '.join(space.names)})")
        try:
            errors[name] = float(value)
        except ValueError:
            raise TaskTuneError(f"--programming-error: {name}: expected a number, got '{value}'") from None
        if not np.isfinite(errors[name]):
            raise TaskTuneError(f"--programming-error: {name}: expected a finite number, got '{value}'")
    return errors


def choice(value: str, allowed: tuple[str, ...], option: str) -> str:
    if value not in allowed:
        raise TaskTuneError(f"{option}: expected {' or '.join(repr(a) for a in allowed)}, got '{value}'")
    return value


@app.command()
def run(
    task: str = typer.Argument(..., help=TASK_HELP),
    set_: list[str] = typer.Option([], "--set", help=SET_HELP),
    vision_error: list[str] = typer.Option([], "--vision-error", help=VISION_HELP),
    seed: int = typer.Option(0, "--seed", min=0, help="Seed of a sampled vision error."),
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object."),
    forces: bool = typer.Option(False, "--forces", help="With --json, include the force/torque histories."),
    gui: bool = typer.Option(False, "--gui", help="Watch in the PyBullet GUI."),
    video: Optional[Path] = typer.Option(None, "--video", help="Write an animated GIF of the execution."),
    stills: Optional[Path] = typer.Option(None, "--stills", help="Write stills of the execution side by side (PNG)."),
    after: list[str] = typer.Option([], "--after", help="With --stills, a skill after which a still is taken "
                                    "(repeatable; default: the end of every action)."),
) -> None:
    """Execute a task once and report what happened."""
    from .execution import Executor
    from .present import result_table
    from .scenario import resolve_scenario
    from .sim.camera import GifCamera
    from .spec.loader import load_task
    from .stills import outcome_title, still_camera

    definition = load_task(task, set_)
    vision = resolve_scenario(definition, vision_choice(vision_error or ["none"], definition), "none",
                              seed).localization(definition)
    if video is not None and video.suffix.lower() != ".gif":
        raise TaskTuneError(f"--video: expected a .gif file, got '{video}'")
    if stills is not None and stills.suffix.lower() != ".png":
        raise TaskTuneError(f"--stills: expected a .png file, got '{stills}'")
    if after and stills is None:
        raise TaskTuneError("--after: only with --stills")
    gif = GifCamera(definition.spec.camera) if video else None
    still = still_camera(definition, after) if stills else None
    with Executor(definition, gui=gui) as executor:
        result = executor.execute(vision_error=vision, camera=[c for c in (gif, still) if c is not None])
    if gif is not None:
        gif.save(video)
    if still is not None:
        still.save(stills, outcome_title(definition, result))
    if json_out:
        print_json(result.to_dict(include_forces=forces))
        return
    console().print(result_table(f"{definition.name}: one execution", result))
    for kind, path in (("video", video), ("stills", stills)):
        if path:
            console().print(f"{kind}: {path}")


@app.command()
def optimize(
    task: str = typer.Argument("peg-in-hole", help=TASK_HELP),
    optimizer: str = typer.Option(DEFAULT_OPTIMIZER, "--optimizer", "-o", help="Optimizer (see `tasktune optimizers`)."),
    seed: int = typer.Option(0, "--seed", min=0, help="Seeds the optimizer and a sampled scenario."),
    budget: Optional[int] = typer.Option(None, "--budget", min=1,
                                         help="Maximum number of executions (default 500; with --resume, a raise)."),
    vision_error: list[str] = typer.Option(["sample"], "--vision-error", help=VISION_HELP),
    programming_error: str = typer.Option(
        "sample", "--programming-error", help="NAME=VALUE,... added to the defaults, 'sample' or 'none'."),
    until: str = typer.Option("success", "--until", help="'success': stop at the first full success; 'budget'."),
    mode: Optional[str] = typer.Option(
        None, "--mode", help="'joint': all parameters at once; 'actions': action by action; 'stages': "
        "each action stage by stage (pick until held as the fit allows, then place). Default: the "
        "optimizer's (stages)."),
    batch: Optional[int] = typer.Option(None, "--batch", min=1, help="Candidates per ask, the run's plan (default: "
                                        "the optimizer's: a CMA-ES generation, one for the others)."),
    workers: int = typer.Option(1, "--workers", min=1, help="Executions at once, on a local process pool (or on Ray): "
                                "speed only, the same result whatever it is."),
    ray: bool = typer.Option(False, "--ray", help="Evaluate on Ray (local, or RAY_ADDRESS)."),
    ray_address: Optional[str] = typer.Option(None, "--ray-address", help="Join this Ray cluster."),
    set_: list[str] = typer.Option([], "--set", help=SET_HELP),
    out: Optional[Path] = typer.Option(None, "--out", callback=output_directory, help="Run directory (default runs/<task>-<optimizer>-s<seed>)."),
    resume: Optional[Path] = typer.Option(None, "--resume", help="Continue the run in this directory."),
    model: Optional[Path] = typer.Option(None, "--model", help="A trained model's directory (for -o rl)."),
    warm_start: Optional[Path] = typer.Option(
        None, "--warm-start", help=f"A trained model proposes the first {WARM_EXECUTIONS} executions, "
        "then the optimizer goes on from the best of them."),
    action_model: list[str] = typer.Option(
        [], "--action-model", help="ACTION=DIR: that action's own model (an insertion model) proposes the first "
        "executions of its place stage (repeatable; with --mode actions or stages)."),
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Find parameters that make the task succeed, from a programming error and a vision error."""
    from .bench.optimizers import action_warm_starts
    from .optim import registry
    from .optim.run import Phase, RunSpec
    from .optim.session import new_run, reopen_run, run_optimization
    from .present import optimization_table
    from .scenario import resolve_scenario
    from .spec.loader import load_task

    if resume is not None:
        spec, log, definition = reopen_run(resume, budget)
    else:
        registry.factory(optimizer)  # an unknown name fails here, naming the known ones
        choice(until, ("success", "budget"), "--until")
        mode = choice(mode or registry.default_mode(optimizer), registry.MODES, "--mode")
        options = {"model": str(model)} if model is not None else {}
        if model is not None and "model" not in registry.required_options(optimizer):
            raise TaskTuneError(f"--model: optimizer '{optimizer}' uses no trained model (did you mean --warm-start?)")
        registry.check(optimizer, options, {"model": "--model DIR (train one with `tasktune train position`)"})
        phases = [Phase(optimizer, mode, options)]
        if warm_start is not None:
            phases.insert(0, Phase("rl", "joint", {"model": str(warm_start)}, WARM_EXECUTIONS))
        definition = load_task(task, set_)
        scenario = resolve_scenario(definition, vision_choice(vision_error, definition),
                                    parse_programming_error(programming_error, definition.space), seed)
        if workers > 1 and not batch and registry.parallel_kind(optimizer) == "sequential":
            typer.echo(f"note: {optimizer} is sequential (each proposal needs the last result): it runs one "
                       f"execution at a time whatever --workers says", err=True)
        elif workers > 1 and not batch and optimizer != "cma" and not registry.feedback_free(optimizer):
            typer.echo(f"note: {optimizer} asks one candidate at a time unless --batch N says otherwise; "
                       "--workers only decides how many run at once, never the result", err=True)
        spec = RunSpec(task=task, phases=phases, seed=seed, budget=budget or 500, until=until, batch=batch,
                       overrides=list(set_), scenario=scenario.as_dict(),
                       action_warm_starts=action_warm_starts(action_models(action_model, definition,
                                                                           "--action-model")))
        log, definition = new_run(spec, out)
    report = run_optimization(spec, log, definition, resume=resume is not None, workers=workers, ray=ray,
                              ray_address=ray_address, progress=not json_out)
    if json_out:
        print_json(report)
    else:
        console().print(optimization_table(report, definition.name))


@app.command()
def optimizers() -> None:
    """List the optimizers."""
    from .optim import registry

    for name in registry.names():
        typer.echo(name)


@app.command()
def demo() -> None:
    """The main job: optimize the built-in peg-in-hole from a programming error and a vision error."""
    from .demo import run_demo

    run_demo(console())


@app.command()
def train(
    model: str = typer.Argument(..., help="A model of rl/hyperparams.yaml, e.g. position, insertion-forces (an unknown name lists them all)."),
    steps: Optional[int] = typer.Option(None, "--steps", min=1, help="Learning steps (default: the YAML's)."),
    seed: Optional[int] = typer.Option(None, "--seed", min=0, help="Seed of a new run (default 0; a resume keeps its own)."),
    out: Optional[Path] = typer.Option(None, "--out", callback=output_directory, help="Run directory (default runs/train/<model>-s<seed>)."),
    set_: list[str] = typer.Option([], "--set", help="Override a hyperparameter, e.g. learning_rate=0.0005."),
) -> None:
    """Train a TD3 model; an interrupted run resumes from its last checkpoint in the same --out."""
    from .present import training_lines
    from .rl.hyperparams import parse_overrides
    from .rl.train import train as run_training

    overrides = parse_overrides(model, set_)
    out = out or Path("runs") / "train" / f"{model}-s{seed or 0}"
    summary = run_training(model, out, steps=steps, seed=seed, overrides=overrides)
    for line in training_lines(summary, out):
        console().print(line)


@app.command()
def evaluate(
    run_dir: Path = typer.Argument(..., help="A training run directory."),
    episodes: int = typer.Option(100, "--episodes", min=1),
    seed: int = typer.Option(12345, "--seed", min=0),
    sim: bool = typer.Option(False, "--sim", help="Execute in the PyBullet cell instead of the fictitious one."),
    vision_error: Optional[bool] = typer.Option(None, "--vision-error/--no-vision-error",
                                                help="Episodes with vision errors (default: as trained)."),
    json_out: bool = typer.Option(False, "--json"),
) -> None:
    """Success rate and required steps of a trained model on fresh seeded episodes."""
    from .present import evaluation_table
    from .rl.evaluate import evaluate as run_evaluation

    report = run_evaluation(run_dir, episodes, seed, sim, vision_error, progress=not json_out)
    if json_out:
        print_json(report)
    else:
        console().print(evaluation_table(report, f"{run_dir} on {report['env_id']}"))


@app.command()
def plot(
    path: Path = typer.Argument(..., help="A training run directory, or a recording (.h5)."),
    out: Optional[Path] = typer.Option(None, "--out", callback=output_directory, help="Directory for the pictures (default: beside PATH; "
                                       "for a run, RUN-learning.png)."),
) -> None:
    """A training run: success rate, episode length and reward against learning steps (Figures 5-12).
    A recording: heat maps of peak lateral force, peak torque and outcome over its grid, with how
    observable each offset axis is from the histories; of a grasp, also where the part is held (the
    flat-finger question)."""
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".h5":
        from .forces.pictures import flat_finger_figure, heat_maps, is_grasp_recording

        picture, observable = heat_maps(path, out / f"{path.stem}.png" if out else None)
        console().print(str(picture))
        for name, value in observable.items():
            console().print(f"{name}: R² {value['r2']:.2f}, RMSE {value['rmse_mm']:.1f} mm from the history")
        if is_grasp_recording(path):
            picture, observable = flat_finger_figure(path, out / f"{path.stem}-observability.png" if out else None)
            console().print(str(picture))
            for name, value in observable["held"].items():
                console().print(f"{name}: R² {value['r2']:.2f}, RMSE {value['rmse_mm']:.1f} mm where the part is held")
        return
    from .rl.plot import plot_training

    console().print(str(plot_training(path, out / f"{path.name}-learning.png" if out else None)))


@app.command()
def ship(
    run_dir: Path = typer.Argument(..., help="A training run directory (tasktune train --out)."),
    out: Path = typer.Option(..., "--out", callback=output_directory, help="Where the model ships (models/NAME); may be RUN_DIR itself."),
) -> None:
    """Ship a trained model: its best model made small for inference (actor kept, critics zeroed,
    optimizer moments dropped, deflated; predictions checked identical), with its config,
    evaluations, training summary, logs and learning curve."""
    from .rl.ship import ship as ship_model

    shipped = ship_model(run_dir, out)
    console().print(f"{shipped['model']}: {shipped['bytes'] / 1e6:.2f} MB (from {shipped['bytes_before'] / 1e6:.2f} MB)")


@app.command()
def calibrate(
    cases: int = typer.Option(600, "--cases", min=50, help="PyBullet executions to fit on, and as many to check."),
    seed: int = typer.Option(0, "--seed", min=0),
    write: bool = typer.Option(False, "--write", help="Save the fitted constants as the package's calibration "
                               "(or to --calibration)."),
    calibration: Optional[Path] = typer.Option(
        None, "--calibration", help="The file --write saves the constants to (default: the package's "
        "rl/calibration.yaml, the one the fictitious cell loads); another file leaves the package's untouched."),
    from_cases: Optional[Path] = typer.Option(None, "--from-cases", help="Refit on saved PyBullet outcomes."),
    json_out: bool = typer.Option(False, "--json"),
) -> None:
    """Fit the fictitious cell to PyBullet and report their agreement on grasped / collided / inserted."""
    from .present import calibration_lines
    from .rl.calibrate import calibrate as run_calibration
    from .rl.calibrate import default_calibration_path

    if calibration is not None and not write:
        raise TaskTuneError("--calibration: only with --write")
    if calibration is not None and not calibration.parent.is_dir():
        raise TaskTuneError(f"--calibration: {calibration.parent}: no such directory")
    report = run_calibration(cases, cases, seed, progress=not json_out,
                             out=(calibration or default_calibration_path()) if write else None,
                             cases_out=Path("benchmarks/results/calibration_cases.json"), cases_in=from_cases)
    if json_out:
        print_json(report)
        return
    for line in calibration_lines(report):
        console().print(line)


@bench_app.command("sim")
def bench_sim(
    runs: int = typer.Option(20, min=3, help="Executions timed per kind."),
    offsets: int = typer.Option(120, min=10, help="Boundary offsets compared against the fine reference."),
    cases: Optional[int] = typer.Option(None, "--cases", min=1, help="Sampled scenarios, and as many training-like "
                                        "cases, compared against the reference (default: offsets/2 and offsets, "
                                        "at least 50 each); fewer for a quick check."),
    seed: int = typer.Option(0, min=0),
    out: Path = typer.Option(Path("benchmarks/results/sim.json"), "--out", callback=output_file, help="Where the report is written."),
    json_out: bool = typer.Option(False, "--json"),
) -> None:
    """Median wall time of a full and a grasp-only execution, and agreement with a fine reference."""
    from .bench.sim_speed import run_sim_benchmark

    publish_report(run_sim_benchmark(runs=runs, offsets=offsets, seed=seed, progress=not json_out, cases=cases),
                   out, json_out)


@bench_app.command("optimizers")
def bench_optimizers(
    task: str = typer.Option("peg-in-hole", "--task", help=TASK_HELP),
    runs: int = typer.Option(20, "--runs", min=1, help="Optimization processes per optimizer."),
    budget: int = typer.Option(500, "--budget", min=1, help="Maximum executions per process."),
    optimizers_: Optional[str] = typer.Option(None, "--optimizers",
                                              help="Comma-separated entries: a name, optionally ':joint', ':actions' "
                                                   "or ':stages', and 'rl+' before it for a warm start by the "
                                                   "--model (default: the task's list, bench/optimizers.py)."),
    seed: int = typer.Option(2024, "--seed", min=0, help="Seed of the scenario list (the same for every optimizer)."),
    workers: int = typer.Option(2, "--workers", min=1, help="Optimization processes run in parallel."),
    out: Optional[Path] = typer.Option(None, "--out", callback=output_directory, help="Where the CSV, table and plot go (default "
                                       "benchmarks/results/optimizers, for another task optimizers-TASK)."),
    model: Optional[Path] = typer.Option(None, "--model", help="The trained model the entries that need one use."),
    action_models_: list[str] = typer.Option([], "--action-models", help="ACTION=DIR,...: per-action models for "
                                             "'parts+' entries (each part's insertion model)."),
    ray: bool = typer.Option(False, "--ray", help="Run the processes as Ray tasks (local, or RAY_ADDRESS)."),
    ray_address: Optional[str] = typer.Option(None, "--ray-address", help="Join this Ray cluster."),
) -> None:
    """Table 3 of the paper, extended: executions to centering and to success on the same scenarios."""
    from .bench.optimizers import default_action_models, default_entries, default_out, run_benchmark
    from .optim import registry
    from .spec.loader import load_task

    entries = [e.strip() for e in (optimizers_ or default_entries(task)).split(",") if e.strip()]
    if not entries:
        raise TaskTuneError("--optimizers: give at least one entry")
    options = {name: {"model": str(model)} for name in registry.names()
               if model is not None and "model" in registry.required_options(name)}
    if not action_models_ and any(e.startswith("parts+") for e in entries):
        action_models_ = [default_action_models(task)]
    report = run_benchmark(entries, runs=runs, budget=budget, seed=seed, workers=workers,
                           out=out or default_out(task), task_name=task, options=options, ray=ray, ray_address=ray_address,
                           action_models=action_models(action_models_, load_task(task), "--action-models"))
    console().print(report["table"])
    console().print(f"CSV: {report['csv']}  plot: {report['plot']}")


@bench_app.command("rl")
def bench_rl(
    run_dirs: list[Path] = typer.Argument(..., help="Training run directories."),
    episodes: int = typer.Option(200, "--episodes", min=1, help="Fictitious episodes per evaluation."),
    sim_episodes: int = typer.Option(0, "--sim-episodes", min=0, help="Also evaluate in PyBullet."),
    out: Optional[Path] = typer.Option(None, "--out", callback=output_file, help="A JSON report to update: these models' rows are "
                                       "replaced, the others kept; its Markdown table goes beside it (.md)."),
    json_out: bool = typer.Option(False, "--json"),
) -> None:
    """Table 2 indices of trained models (learning steps and time, goals, required steps)."""
    from .bench.rl_models import merge_report, model_indices, table

    rows = []
    for run_dir in run_dirs:  # each model's row is kept as soon as it is measured
        rows.append(model_indices(run_dir, episodes, sim_episodes))
        report = merge_report(out, rows[-1:]) if out is not None else {"models": rows, "table": table(rows)}
    if json_out:
        print_json(report)
    else:
        console().print(report["table"])


@bench_app.command("soak")
def bench_soak(
    executions: int = typer.Option(10_000, "--executions", min=1, help="Random parameter sets to execute."),
    seed: int = typer.Option(0, "--seed", min=0),
    workers: int = typer.Option(2, "--workers", min=1, help="Processes executing variants in parallel."),
    out: Path = typer.Option(Path("benchmarks/results/soak.json"), "--out", callback=output_file, help="Where the report is written."),
    json_out: bool = typer.Option(False, "--json"),
) -> None:
    """Simulator faults: random parameters over the whole bounds on random task variants; 0 crashes."""
    from .bench.soak import run_soak

    report = run_soak(executions, seed, workers, progress=not json_out)
    publish_report(report, out, json_out)
    if report["crashes"]:
        raise typer.Exit(1)


@bench_app.command("zoo")
def bench_zoo(
    steps: int = typer.Option(30_000, "--steps", min=1, help="Learning steps per RL Zoo training."),
    seeds: str = typer.Option("0,1,2", "--seeds", help="Comma-separated training seeds."),
    episodes: int = typer.Option(200, "--episodes", min=1, help="Fresh episodes per evaluation."),
    out: Path = typer.Option(Path("benchmarks/results/rl_zoo"), "--out", callback=output_directory, help="Logs and report (report.json)."),
    json_out: bool = typer.Option(False, "--json"),
) -> None:
    """A standard client: RL Zoo trains tasktune/Position-v0 from the shipped file; success on fresh seeds."""
    from .bench.rl_zoo import run_zoo_benchmark

    try:
        seed_list = tuple(int(s) for s in seeds.split(",") if s.strip())
    except ValueError:
        raise TaskTuneError(f"--seeds: expected comma-separated integers, got '{seeds}'") from None
    if not seed_list or min(seed_list) < 0:
        raise TaskTuneError(f"--seeds: expected non-negative integers, got '{seeds}'")
    publish_report(run_zoo_benchmark(steps, seed_list, episodes, out), out / "report.json", json_out)


@app.command()
def record(
    kind: Optional[str] = typer.Argument(None, help="The recording: grasp, insertion or peg-in-hole (the task's forces section)."),
    task: str = typer.Option("peg-in-hole", "--task", help=TASK_HELP),
    out: Optional[Path] = typer.Option(None, "--out", callback=output_file, help="The HDF5 file (default recordings/<task>-<kind>.h5)."),
    resume: Optional[Path] = typer.Option(None, "--resume", help="Continue this interrupted recording."),
    workers: Optional[int] = typer.Option(None, "--workers", min=1, help="Parallel executions: a local process "
                                          "pool (default 1), or Ray actors (default one per CPU of the cluster)."),
    ray: bool = typer.Option(False, "--ray", help="Execute on Ray (local, or RAY_ADDRESS)."),
    ray_address: Optional[str] = typer.Option(None, "--ray-address", help="Join this Ray cluster."),
    set_: list[str] = typer.Option([], "--set", help=SET_HELP),
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Record wrist force histories over a grid of offsets from the correct position (HDF5)."""
    from .forces.recording import record as make_recording
    from .spec.loader import load_task

    if resume is not None:
        if out is not None or set_:
            raise TaskTuneError("--resume continues a recording as it was started: no --out or --set with it")
        path = resume
    else:
        path = out or Path("recordings") / f"{load_task(task, set_).name}-{kind}.h5"
    summary = make_recording(kind, task, path, resume=resume is not None, workers=workers, ray=ray,
                             ray_address=ray_address, progress=not json_out, overrides=list(set_))
    if json_out:
        print_json(summary)
    else:
        outcomes = ", ".join(f"{k} {v}" for k, v in summary["outcomes"].items())
        console().print(f"{summary['recording']}: {summary['done']} of {summary['points']} points ({outcomes}); "
                        f"{summary['simulation_time_s']:.0f} s of executions, {summary['session_wall_time_s']:.0f} s "
                        f"this session on {summary['workers']} worker(s)")


@bench_app.command("record")
def bench_record(
    task: str = typer.Option("peg-in-hole", "--task", help=TASK_HELP),
    kinds: str = typer.Option("grasp,insertion,peg-in-hole", "--kinds", help="Comma-separated recordings."),
    workers: int = typer.Option(2, "--workers", min=1),
    set_: list[str] = typer.Option([], "--set", help=SET_HELP + " A smaller grid times a quick recording: "
                                   "forces.recordings.insertion.points=10."),
    out: Path = typer.Option(Path("benchmarks/results/recordings.json"), "--out", callback=output_file),
    json_out: bool = typer.Option(False, "--json"),
) -> None:
    """Wall time of each force recording (into a temporary directory)."""
    from .bench.recordings import run_recording_benchmark

    chosen = tuple(k.strip() for k in kinds.split(",") if k.strip())
    if not chosen:
        raise TaskTuneError("--kinds: give at least one recording")
    publish_report(run_recording_benchmark(chosen, task, workers, progress=not json_out, overrides=list(set_)),
                   out, json_out)


@app.command()
def report(
    out: Path = typer.Option(Path("report"), "--out", callback=output_directory, help="Directory of the page: index.html, report.md, img/."),
    root: Path = typer.Option(Path("."), "--root", help="Where the artefacts are read from (benchmarks/, models/, ...)."),
    benchmark: list[Path] = typer.Option(
        [], "--benchmark", help="An optimizer benchmark directory (repeatable; default: "
        "benchmarks/results/optimizers and every benchmarks/results/optimizers-* beside it)."),
    no_sim: bool = typer.Option(False, "--no-sim", help="Leave out Figure 3 and the demo GIF (the only parts "
                                "that execute the simulator, a few seconds)."),
) -> None:
    """The paper's tables and figures beside ours on one self-contained page (DIR/index.html, and
    DIR/report.md with the same tables); recomputes nothing expensive."""
    from .report import build_report

    summary = build_report(out, root, benchmarks=benchmark or None, simulate=not no_sim)
    typer.echo(f"report: {summary['index']} (Markdown: {summary['markdown']}, {len(summary['images'])} pictures)")
    for best in summary["efficiency"]:
        typer.echo(f"section IV-C, {best['directory']}: {best['entry']} against {best['reference']}, "
                   f"{100 * best['efficiency_median']:.0f} % by medians, {100 * best['efficiency_mean']:.0f} % by "
                   "means (paper: 95 %)")
    for m in summary["missing"]:
        typer.echo(f"missing {m['what']}: {m['command']}")


@bench_app.command("scaling")
def bench_scaling(
    backends: str = typer.Option("pool,ray", "--backends", help="Comma-separated: pool, ray."),
    executions: int = typer.Option(500, "--executions", min=1, help="Executions of the batched optimization "
                                   "workload (random search, a whole default budget)."),
    runs: int = typer.Option(20, "--runs", min=1, help="Processes of the optimizer benchmark workload "
                             "(hill-climb:stages)."),
    budget: int = typer.Option(30, "--budget", min=1, help="Executions at most per process of the optimizer "
                               "benchmark workload."),
    points: int = typer.Option(5, "--points", min=1, help="Grid points per axis of the recording workload (the "
                               "peg-in-hole recording's 4 axes: points^4 whole executions)."),
    out: Path = typer.Option(Path("benchmarks/results/scaling.json"), "--out", callback=output_file),
    json_out: bool = typer.Option(False, "--json"),
) -> None:
    """Executions per second with 1 and 2 workers on the process pool and on Ray, and the efficiency
    (smaller workloads with --executions, --runs, --budget and --points: a quick check of a machine or cluster)."""
    from .bench.scaling import run_scaling

    chosen = tuple(b.strip() for b in backends.split(",") if b.strip())
    if not chosen or any(b not in ("pool", "ray") for b in chosen):
        raise TaskTuneError(f"--backends: expected pool and/or ray, got '{backends}'")
    publish_report(run_scaling(chosen, progress=not json_out, executions=executions, runs=runs, budget=budget,
                               points=points),
                   out, json_out)
