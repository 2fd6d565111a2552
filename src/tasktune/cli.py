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

DEFAULT_OPTIMIZER, DEFAULT_MODE = "bobyqa", "stages"  # the fastest in `tasktune bench optimizers`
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
    from .spec.loader import load_task

    definition = load_task(task, set_)
    if vision_error == "sample":
        vision = sample_scenario(definition.space, definition.spec.scenario, np.random.default_rng(seed)).vision_error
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


def parse_programming_error(text: str, space) -> dict[str, float]:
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
    return errors


def build_scenario(definition, vision_error: str, programming_error: str, seed: int):
    """'sample' draws from the task file's scenario section with the seed; 'none' or values otherwise."""
    from .scenario import Scenario, sample_scenario

    sampled = sample_scenario(definition.space, definition.spec.scenario, np.random.default_rng(seed))
    if vision_error == "sample":
        vision = sampled.vision_error
    elif vision_error == "none":
        vision = (0.0, 0.0)
    else:
        vision = parse_pair(vision_error, "--vision-error")
    if programming_error == "sample":
        programming = sampled.programming_error
    elif programming_error == "none":
        programming = {}
    else:
        programming = parse_programming_error(programming_error, definition.space)
    return Scenario(vision, programming)


@app.command()
def optimize(
    task: str = typer.Argument("peg-in-hole", help=TASK_HELP),
    optimizer: str = typer.Option(DEFAULT_OPTIMIZER, "--optimizer", "-o", help="Optimizer (see `tasktune optimizers`)."),
    seed: int = typer.Option(0, "--seed", help="Seeds the optimizer and a sampled scenario."),
    budget: Optional[int] = typer.Option(None, "--budget", min=1,
                                         help="Maximum number of executions (default 500; with --resume, a raise)."),
    vision_error: str = typer.Option("sample", "--vision-error", help="X,Y in metres, 'sample' or 'none'."),
    programming_error: str = typer.Option(
        "sample", "--programming-error", help="NAME=VALUE,... added to the defaults, 'sample' or 'none'."),
    until: str = typer.Option("success", "--until", help="'success': stop at the first full success; 'budget'."),
    mode: Optional[str] = typer.Option(
        None, "--mode", help="'joint': all parameters at once; 'actions': action by action; 'stages': "
        "each action stage by stage (pick until grasped, then place). Default: stages (joint for rl)."),
    batch: Optional[int] = typer.Option(None, "--batch", min=1, help="Candidates per ask (default: the optimizer's)."),
    workers: int = typer.Option(1, "--workers", min=1, help="Parallel executions (a local process pool)."),
    ray: bool = typer.Option(False, "--ray", help="Evaluate on Ray (local, or RAY_ADDRESS)."),
    ray_address: Optional[str] = typer.Option(None, "--ray-address", help="Join this Ray cluster."),
    set_: list[str] = typer.Option([], "--set", help=SET_HELP),
    out: Optional[Path] = typer.Option(None, "--out", help="Run directory (default runs/<task>-<optimizer>-s<seed>)."),
    resume: Optional[Path] = typer.Option(None, "--resume", help="Continue the run in this directory."),
    model: Optional[Path] = typer.Option(None, "--model", help="With --optimizer rl: a trained model's directory."),
    warm_start: Optional[Path] = typer.Option(
        None, "--warm-start", help="A trained model proposes the first executions, then the optimizer goes on."),
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Find parameters that make the task succeed, from a programming error and a vision error."""
    from .optim.evaluators import make_evaluator
    from .optim.registry import OPTIMIZERS
    from .optim.report import LiveProgress, reward_plot
    from .optim.run import Optimization, RunSpec
    from .optim.runlog import RunLog
    from .spec.loader import load_task

    if resume is not None:
        log = RunLog(resume)
        header, _ = log.read()
        spec = RunSpec.from_dict(header)
        spec.budget = max(spec.budget, budget) if budget is not None else spec.budget
        definition = spec.load()
    else:
        if optimizer not in OPTIMIZERS:
            raise TaskTuneError(f"--optimizer: unknown '{optimizer}' (known: {', '.join(OPTIMIZERS)})")
        if until not in ("success", "budget"):
            raise TaskTuneError(f"--until: expected 'success' or 'budget', got '{until}'")
        mode = mode or ("joint" if optimizer == "rl" else DEFAULT_MODE)
        if mode not in ("joint", "actions", "stages"):
            raise TaskTuneError(f"--mode: expected 'joint', 'actions' or 'stages', got '{mode}'")
        definition = load_task(task, set_)
        scenario = build_scenario(definition, vision_error, programming_error, seed)
        options = {"model": str(model)} if model is not None else {}
        if optimizer == "rl" and model is None:
            raise TaskTuneError("--optimizer rl needs --model RUN_DIR (train one with `tasktune train position`)")
        spec = RunSpec(task=task, optimizer=optimizer, seed=seed, budget=budget or 500, until=until, mode=mode,
                       batch=batch, overrides=list(set_), scenario=scenario.as_dict(), options=options,
                       warm_start=str(warm_start) if warm_start else None)
        run_dir = out or Path("runs") / f"{definition.name}-{optimizer}-s{seed}"
        log = RunLog(run_dir)
        if log.exists():
            raise TaskTuneError(f"{log.path} exists: continue it with --resume {run_dir}, or choose --out")
    evaluator = make_evaluator(definition, workers, ray, ray_address)
    try:
        with LiveProgress(spec.budget, f"{spec.optimizer} on {definition.name}", enabled=not json_out) as bar:
            run = Optimization(spec, evaluator, log, bar, task=definition)
            summary = run.resume() if resume is not None else run.run()
    finally:
        evaluator.close()
    plot = reward_plot(summary.records, log.directory / "reward.png", f"{spec.optimizer} on {definition.name}")
    report = summary.as_dict() | {"run_dir": str(log.directory), "plot": str(plot)}
    (log.directory / "summary.json").write_text(json.dumps(report, indent=2))
    if json_out:
        print_json(report)
        return
    reached = lambda n: f"{n}" if n is not None else f"not reached in {summary.executions}"  # noqa: E731
    table = Table(title=f"{spec.optimizer} on {definition.name} (seed {spec.seed})", show_header=False,
                  title_justify="left")
    table.add_row("executions to centering", reached(summary.executions_to_centering))
    table.add_row("executions to success", reached(summary.executions_to_success))
    table.add_row("best reward", f"{summary.best_reward:+.4f}")
    table.add_row("best parameters", "  ".join(f"{k}={v:+.4f}" for k, v in summary.best_params.items()))
    table.add_row("vision error", "{:+.4f}, {:+.4f} m".format(*spec.scenario["vision_error"]))
    table.add_row("programming error", "  ".join(f"{k}={v:+.4f}" for k, v in spec.scenario["programming_error"].items()))
    table.add_row("run directory", f"{log.directory} (runlog.jsonl, reward.png, summary.json)")
    console().print(table)


@app.command()
def optimizers() -> None:
    """List the optimizers."""
    from .optim.registry import OPTIMIZERS

    for name in OPTIMIZERS:
        typer.echo(name)


@app.command()
def demo() -> None:
    """The main job: optimize the built-in peg-in-hole from a programming error and a vision error."""
    from .demo import run_demo

    run_demo(console())


@bench_app.command("sim")
def bench_sim(
    runs: int = typer.Option(20, min=3, help="Executions timed per kind."),
    offsets: int = typer.Option(120, min=10, help="Boundary offsets compared against the fine reference."),
    seed: int = typer.Option(0),
    out: Path = typer.Option(Path("benchmarks/results/sim.json"), "--out", help="Where the report is written."),
    json_out: bool = typer.Option(False, "--json"),
) -> None:
    """Median wall time of a full and a grasp-only execution, and agreement with a fine reference."""
    from .bench.sim_speed import run_sim_benchmark

    report = run_sim_benchmark(runs=runs, offsets=offsets, seed=seed, progress=not json_out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=2))
    if json_out:
        print_json(report)
    else:
        console().print(report["markdown"])


@app.command()
def train(
    model: str = typer.Argument(..., help="position or generic-position"),
    steps: Optional[int] = typer.Option(None, "--steps", min=1, help="Learning steps (default: the YAML's)."),
    seed: int = typer.Option(0, "--seed"),
    out: Optional[Path] = typer.Option(None, "--out", help="Run directory (default runs/train/<model>-s<seed>)."),
    set_: list[str] = typer.Option([], "--set", help="Override a hyperparameter, e.g. learning_rate=0.0005."),
) -> None:
    """Train a TD3 model; an interrupted run resumes from its last checkpoint in the same --out."""
    import yaml

    from .rl.train import MODELS, train as run_training

    if model not in MODELS:
        raise TaskTuneError(f"unknown model '{model}' (known: {', '.join(MODELS)})")
    overrides = {}
    for item in set_:
        key, sep, value = item.partition("=")
        if not sep:
            raise TaskTuneError(f"--set: expected KEY=VALUE, got '{item}'")
        overrides[key.strip()] = yaml.safe_load(value)
    out = out or Path("runs") / "train" / f"{model}-s{seed}"
    summary = run_training(model, out, steps=steps, seed=seed, overrides=overrides)
    console().print(f"model: {out / 'model.zip'}  best: {out / 'best_model.zip'}  config: {out / 'config.yaml'}")
    console().print(f"learning steps to full success: {summary['learning_steps']}  "
                    f"learning time: {summary.get('learning_time_s') or float('nan'):.0f} s  "
                    f"this session: {summary['session_wall_time_s']:.0f} s")


@app.command()
def evaluate(
    run_dir: Path = typer.Argument(..., help="A training run directory."),
    episodes: int = typer.Option(100, "--episodes", min=1),
    seed: int = typer.Option(12345, "--seed"),
    sim: bool = typer.Option(False, "--sim", help="Execute in the PyBullet cell instead of the fictitious one."),
    vision_error: Optional[bool] = typer.Option(None, "--vision-error/--no-vision-error",
                                                help="Episodes with vision errors (default: as trained)."),
    json_out: bool = typer.Option(False, "--json"),
) -> None:
    """Success rate and required steps of a trained model on fresh seeded episodes."""
    from .rl.evaluate import evaluate as run_evaluation

    report = run_evaluation(run_dir, episodes, seed, sim, vision_error, progress=not json_out)
    if json_out:
        print_json(report)
        return
    table = Table(title=f"{run_dir} on {report['env_id']}", show_header=False, title_justify="left")
    table.add_row("episodes", str(report["episodes"]))
    table.add_row("vision errors", "yes" if report["vision_error"] else "no")
    table.add_row("success rate", f"{100 * report['success_rate']:.1f} %")
    table.add_row("success within 5 executions", f"{100 * report['success_rate_within_5']:.1f} %")
    for key in ("mean", "median", "max"):
        value = report[f"required_steps_{key}"]
        table.add_row(f"required steps ({key})", "-" if value is None else f"{value:g}")
    console().print(table)


@app.command()
def plot(run_dir: Path = typer.Argument(..., help="A training run directory.")) -> None:
    """Figures 5-6: success rate, episode length and reward against learning steps (PNG)."""
    from .rl.plot import plot_training

    console().print(str(plot_training(run_dir)))


@app.command()
def calibrate(
    cases: int = typer.Option(600, "--cases", min=50, help="PyBullet executions to fit on, and as many to check."),
    seed: int = typer.Option(0, "--seed"),
    write: bool = typer.Option(False, "--write", help="Save the fitted constants as the package's calibration."),
    from_cases: Optional[Path] = typer.Option(None, "--from-cases", help="Refit on saved PyBullet outcomes."),
    json_out: bool = typer.Option(False, "--json"),
) -> None:
    """Fit the fictitious cell to PyBullet and report their agreement on grasped / collided / inserted."""
    from .rl.calibrate import calibrate as run_calibration, default_calibration_path

    report = run_calibration(cases, cases, seed, progress=not json_out,
                             out=default_calibration_path() if write else None,
                             cases_out=Path("benchmarks/results/calibration_cases.json"), cases_in=from_cases)
    if json_out:
        print_json(report)
        return
    for name in ("fit", "check"):
        a = report[name]
        console().print(f"{name}: {a['cases']} cases ({a['inserted_in_pybullet']} inserted in PyBullet): "
                        f"grasped {100 * a['grasped']:.1f} %, collided {100 * a['collided']:.1f} %, "
                        f"inserted {100 * a['inserted']:.1f} %, all three {100 * a['all_three']:.1f} %")


BENCH_OPTIMIZERS = ("bobyqa:stages,gp:stages,hill-climb:stages,hill-climb-adaptive-recency:stages,"
                    "hill-climb-adaptive:stages,hill-climb-recency:stages,cma:stages,tpe:stages,random:stages,"
                    "bobyqa,hill-climb,hill-climb-adaptive,hill-climb-recency,hill-climb-adaptive-recency,cma,tpe,random")
# With --model: also "rl", "rl+bobyqa:stages", "rl+hill-climb:stages". Joint "gp" is left out by default:
# Optuna's GP costs seconds per proposal after a few hundred trials.


@bench_app.command("optimizers")
def bench_optimizers(
    runs: int = typer.Option(20, "--runs", min=1, help="Optimization processes per optimizer."),
    budget: int = typer.Option(500, "--budget", min=1, help="Maximum executions per process."),
    optimizers_: str = typer.Option(BENCH_OPTIMIZERS, "--optimizers",
                                    help="Comma-separated names, each optionally ':joint', ':actions' or ':stages', "
                                         "and 'rl+' for a warm start by the --model."),
    seed: int = typer.Option(2024, "--seed", help="Seed of the scenario list (the same for every optimizer)."),
    workers: int = typer.Option(2, "--workers", min=1, help="Optimization processes run in parallel."),
    out: Path = typer.Option(Path("benchmarks/results/optimizers"), "--out", help="Where the CSV, table and plot go."),
    model: Optional[Path] = typer.Option(None, "--model", help="The trained model the 'rl' entry uses."),
) -> None:
    """Table 3 of the paper, extended: executions to centering and to success on the same scenarios."""
    from .bench.optimizers import run_benchmark, split_entry
    from .optim.registry import OPTIMIZERS

    entries = [e.strip() for e in optimizers_.split(",") if e.strip()]
    for entry in entries:
        name, mode, _ = split_entry(entry)
        if name not in OPTIMIZERS or mode not in ("joint", "actions", "stages"):
            raise TaskTuneError(f"--optimizers: unknown entry '{entry}' (optimizers: {', '.join(OPTIMIZERS)})")
    uses_model = [e for e in entries if split_entry(e)[0] == "rl" or split_entry(e)[2]]
    if uses_model and model is None:
        raise TaskTuneError(f"--optimizers {uses_model[0]} needs --model RUN_DIR")
    options = {e: {"model": str(model)} for e in uses_model}
    report = run_benchmark(entries, runs=runs, budget=budget, seed=seed, workers=workers, out=out, options=options)
    console().print(report["table"])
    console().print(f"CSV: {report['csv']}  plot: {report['plot']}")


@bench_app.command("rl")
def bench_rl(
    run_dirs: list[Path] = typer.Argument(..., help="Training run directories."),
    episodes: int = typer.Option(200, "--episodes", min=1, help="Fictitious episodes per evaluation."),
    sim_episodes: int = typer.Option(0, "--sim-episodes", min=0, help="Also evaluate in PyBullet (Position)."),
    json_out: bool = typer.Option(False, "--json"),
) -> None:
    """Table 2 indices of trained models (learning steps and time, goals, required steps)."""
    from .bench.rl_models import model_indices, table

    rows = [model_indices(d, episodes, sim_episodes if "generic" not in d.name else 0) for d in run_dirs]
    if json_out:
        print_json({"models": rows, "table": table(rows)})
    else:
        console().print(table(rows))
