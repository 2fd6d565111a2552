"""`tasktune bench ...`: the benchmarks (speed, agreement, optimizers, models, soak, recordings, scaling)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Optional

import typer

from .. import paths
from ..errors import TaskTuneError
from ..rl.ids import EVALUATION_SEED
from .options import (Cell, Judge, JsonOut, Ray, RayAddress, SET_HELP, TASK_HELP, action_models, cell_choice,
                      output_directory, output_file, publish_report, show)

bench_app = typer.Typer(no_args_is_help=True, help="Benchmarks (speed, agreement, optimizers, models, soak).")


def seed_list(text: str, option: str = "--seeds") -> tuple[int, ...]:
    """Comma-separated training seeds: non-negative integers, at least one."""
    items = listed(text, option)
    if not all(s.isdigit() for s in items):
        raise TaskTuneError(f"{option}: expected comma-separated non-negative integers, got '{text}'")
    return tuple(int(s) for s in items)


def listed(text: str, option: str, allowed: tuple[str, ...] | None = None) -> tuple[str, ...]:
    """A comma-separated option, at least one item, each allowed."""
    items = tuple(item.strip() for item in text.split(",") if item.strip())
    if not items or (allowed is not None and any(item not in allowed for item in items)):
        expected = f"{' and/or '.join(allowed)}" if allowed else "at least one"
        raise TaskTuneError(f"{option}: expected {expected}, got '{text}'")
    return items


@bench_app.command("sim")
def bench_sim(
    runs: int = typer.Option(20, min=3, help="Executions timed per kind."),
    offsets: int = typer.Option(120, min=10, help="Boundary offsets compared against the fine reference."),
    cases: Optional[int] = typer.Option(None, "--cases", min=1, help="Sampled scenarios, and as many training-like "
                                        "cases, compared against the reference (default: offsets/2 and offsets, "
                                        "at least 50 each); fewer for a quick check."),
    seed: int = typer.Option(0, min=0),
    out: Path = typer.Option(paths.SIM_JSON, "--out", callback=output_file, help="Where the report is written."),
    json_out: JsonOut = False,
) -> None:
    """Median wall time of a full and a grasp-only execution, and agreement with a fine reference."""
    from ..bench.sim_speed import run_sim_benchmark

    publish_report(run_sim_benchmark(runs=runs, offsets=offsets, seed=seed, progress=not json_out, cases=cases),
                   out, json_out)


@bench_app.command("optimizers")
def bench_optimizers(
    task: str = typer.Option("peg-in-hole", "--task", help=TASK_HELP),
    runs: int = typer.Option(20, "--runs", min=1, help="Optimization processes per optimizer."),
    budget: int = typer.Option(500, "--budget", min=1, help="Maximum executions per process."),
    optimizers_: Optional[str] = typer.Option(None, "--optimizers", help="Comma-separated entries: a name, optionally "
                                              "':joint', ':actions' or ':stages', 'rl+' before it for a warm start by "
                                              "the --model, '*N' after it for a batch of N (optim/plan.py; default: "
                                              "the task's list, bench/optimizers.py)."),
    seed: int = typer.Option(2024, "--seed", min=0, help="Seed of the scenario list (the same for every optimizer)."),
    workers: int = typer.Option(2, "--workers", min=1, help="Optimization processes run in parallel."),
    out: Optional[Path] = typer.Option(None, "--out", callback=output_directory, help="Where the CSV, table and plot "
                                       "go (default benchmarks/results/optimizers, for another task optimizers-TASK)."),
    model: Optional[Path] = typer.Option(None, "--model", help="The model the entries that need one use "
                                         "(a directory; for 'nearest', a force model's name)."),
    action_models_: list[str] = typer.Option([], "--action-models", help="ACTION=DIR,...: per-action models for "
                                             "'parts+' entries (each part's insertion model)."),
    ray: Ray = False,
    ray_address: RayAddress = None,
    cell: Cell = "pybullet",
    judge: Judge = None,
) -> None:
    """Table 3 of the paper, extended: executions to centering and to success on the same scenarios."""
    from ..bench.optimizers import default_action_models, default_entries, default_out, run_benchmark
    from ..optim import registry
    from ..spec.loader import load_task
    from ..task.execution import default_judge
    from .present import console

    entries = list(listed(optimizers_ or default_entries(task), "--optimizers"))
    judge = judge or default_judge(cell)  # a real cell senses no truth: its rows say so
    if not action_models_ and any(e.startswith("parts+") for e in entries):
        action_models_ = [default_action_models(task)]
    report = run_benchmark(entries, runs=runs, budget=budget, seed=seed, workers=workers,
                           out=out or default_out(task, judge, cell), cell=cell_choice(cell, judge=judge),
                           task_name=task, options={name: {"model": str(model)} for name in registry.names()
                                                    if model is not None and "model" in registry.required_options(name)},
                           ray=ray, ray_address=ray_address,
                           action_models=action_models(action_models_, load_task(task), "--action-models"))
    console().print(report["table"])
    console().print(f"CSV: {report['csv']}  plot: {report['plot']}")


@bench_app.command("rl")
def bench_rl(
    run_dirs: list[Path] = typer.Argument(..., help="Training run directories."),
    episodes: int = typer.Option(200, "--episodes", min=1, help="Fictitious episodes per evaluation."),
    sim_episodes: int = typer.Option(0, "--sim-episodes", min=0, help="Also evaluate in PyBullet."),
    out: Optional[Path] = typer.Option(None, "--out", callback=output_file, help="A JSON report to update: these "
                                       "models' rows are replaced, the others kept; its Markdown table goes beside it (.md)."),
    json_out: JsonOut = False,
) -> None:
    """Table 2 indices of trained models (learning steps and time, goals, required steps)."""
    from ..bench.rl_models import measure_models

    report = measure_models(run_dirs, episodes, sim_episodes, out)
    show(report, json_out, lambda r: r["table"])


@bench_app.command("soak")
def bench_soak(
    executions: int = typer.Option(10_000, "--executions", min=1, help="Random parameter sets to execute."),
    seed: int = typer.Option(0, "--seed", min=0),
    workers: int = typer.Option(2, "--workers", min=1, help="Processes executing variants in parallel."),
    out: Path = typer.Option(paths.SOAK_JSON, "--out", callback=output_file, help="Where the report is written."),
    json_out: JsonOut = False,
) -> None:
    """Simulator faults: random parameters over the whole bounds on random task variants; 0 crashes."""
    from ..bench.soak import run_soak

    report = run_soak(executions, seed, workers, progress=not json_out)
    publish_report(report, out, json_out)
    if report["crashes"]:
        raise typer.Exit(1)


@bench_app.command("zoo")
def bench_zoo(
    steps: int = typer.Option(30_000, "--steps", min=1, help="Learning steps per RL Zoo training."),
    seeds: str = typer.Option("0,1,2", "--seeds", help="Comma-separated training seeds."),
    episodes: int = typer.Option(200, "--episodes", min=1, help="Fresh episodes per evaluation."),
    out: Optional[Path] = typer.Option(None, "--out", callback=output_directory, help="Logs and report (report.json; "
                                       f"default {paths.ZOO} for TD3, {paths.ZOO_SAC} for SAC)."),
    reward_offset: Optional[float] = typer.Option(
        None, "--reward-offset", help="Added to eq. (6) (default: the env's own, -1); 0 trains on the raw eq. (6)."),
    algo: str = typer.Option("td3", "--algo", help="RL Zoo's algorithm: td3 or sac (each with its shipped file)."),
    json_out: JsonOut = False,
) -> None:
    """A standard client: RL Zoo trains tasktune/Position-v0 from the shipped file; success on fresh seeds."""
    from ..bench.rl_zoo import run_zoo_benchmark
    from ..rl.zoo import ALGORITHMS

    chosen = seed_list(seeds)
    if reward_offset is not None and not math.isfinite(reward_offset):
        raise TaskTuneError(f"--reward-offset: expected a finite number, got {reward_offset}")
    if algo not in ALGORITHMS:
        raise TaskTuneError(f"--algo: expected one of {', '.join(ALGORITHMS)}, got '{algo}'")
    out = out or (paths.ZOO if algo == "td3" else paths.ZOO_SAC)
    publish_report(run_zoo_benchmark(steps, chosen, episodes, out, reward_offset, algo), out / "report.json",
                   json_out)


@bench_app.command("ablations")
def bench_ablations(
    only: Optional[str] = typer.Option(None, "--only", help="Comma-separated ablations of bench/ablations.py "
                                       "(default: all of them; an unknown one is refused with their names)."),
    steps: int = typer.Option(30_000, "--steps", min=1, help="Learning steps of every training (the control's too)."),
    seeds: str = typer.Option("0,1", "--seeds", help="Comma-separated training seeds (the shipped table's)."),
    workers: int = typer.Option(2, "--workers", min=1, help="Trainings run in parallel (one CPU each)."),
    out: Path = typer.Option(paths.ABLATIONS, "--out", callback=output_directory,
                             help="Trainings, ablations.json and ablations.png."),
    json_out: JsonOut = False,
) -> None:
    """Each model ablation trained beside a control with the shipped hyperparameters, same seeds and steps
    (10 to 30 min per ablation on 2 workers; a finished training is read, an interrupted one resumes)."""
    from ..bench.ablations import ABLATIONS, run_ablations

    names = listed(only, "--only") if only is not None else tuple(ABLATIONS)
    show(run_ablations(names, steps, seed_list(seeds), workers, out, progress=not json_out), json_out,
         lambda r: r["markdown"])


@bench_app.command("seeds")
def bench_seeds(
    models: Optional[str] = typer.Option(None, "--models", help="Comma-separated models of rl/hyperparams.yaml "
                                         "(default: all of them)."),
    seeds: str = typer.Option("0,1,2", "--seeds", help="Comma-separated training seeds."),
    steps: Optional[int] = typer.Option(None, "--steps", min=1, help="Learning steps of every training "
                                        "(default: each model's own)."),
    episodes: int = typer.Option(200, "--episodes", min=1, help="Fictitious episodes per evaluation."),
    sim_episodes: int = typer.Option(100, "--sim-episodes", min=0, help="PyBullet episodes per seed (0: none)."),
    workers: int = typer.Option(2, "--workers", min=1, help="Trainings run in parallel (one CPU each)."),
    out: Path = typer.Option(paths.SEEDS, "--out", callback=output_directory,
                             help="Trainings, seeds.json and seeds.png."),
    json_out: JsonOut = False,
) -> None:
    """Each model trained with every seed and measured as `bench rl` does: each figure's median and range
    over the seeds (all eight models: about 6 h on 2 workers; finished trainings and measurements are read)."""
    from ..bench.seeds import run_seeds
    from ..rl.hyperparams import model_names

    chosen = listed(models, "--models") if models is not None else tuple(model_names())
    show(run_seeds(chosen, seed_list(seeds), steps, episodes, sim_episodes, workers, out,
                   progress=not json_out), json_out, lambda r: r["markdown"])


@bench_app.command("record")
def bench_record(
    task: str = typer.Option("peg-in-hole", "--task", help=TASK_HELP),
    kinds: str = typer.Option("grasp,insertion,peg-in-hole", "--kinds", help="Comma-separated recordings."),
    workers: int = typer.Option(2, "--workers", min=1),
    set_: list[str] = typer.Option([], "--set", help=SET_HELP + " A smaller grid times a quick recording: "
                                   "forces.recordings.insertion.points=10."),
    out: Path = typer.Option(paths.RECORDINGS_JSON, "--out", callback=output_file),
    json_out: JsonOut = False,
) -> None:
    """Wall time of each force recording (into a temporary directory)."""
    from ..bench.recordings import run_recording_benchmark

    publish_report(run_recording_benchmark(listed(kinds, "--kinds"), task, workers, progress=not json_out,
                                           overrides=list(set_)), out, json_out)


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
    out: Path = typer.Option(paths.SCALING_JSON, "--out", callback=output_file),
    json_out: JsonOut = False,
) -> None:
    """Executions per second with 1 and 2 workers on the process pool and on Ray, and the efficiency
    (smaller workloads with --executions, --runs, --budget and --points: a quick check of a machine or cluster)."""
    from ..bench.scaling import run_scaling

    chosen = listed(backends, "--backends", ("pool", "ray"))
    publish_report(run_scaling(chosen, progress=not json_out, executions=executions, runs=runs, budget=budget,
                               points=points), out, json_out)


@bench_app.command("difficulty")
def bench_difficulty(
    out: Path = typer.Option(paths.DIFFICULTY_JSON, "--out", callback=output_file, help="Where the report is written."),
    json_out: JsonOut = False,
) -> None:
    """What makes each assembly insertion hard here, beside the paper's order: each part's success region and
    what one look at its wrench tells, from the shipped recordings, with its model's figures (seconds)."""
    from ..bench.difficulty import run_difficulty

    publish_report(run_difficulty(), out, json_out)


@bench_app.command("baselines")
def bench_baselines(
    episodes: int = typer.Option(200, "--episodes", min=1, help="Fictitious episodes per model, policy and vision setting."),
    out: Path = typer.Option(paths.RESULTS / "baselines.json", "--out", callback=output_file,
                             help="Where the report is written."),
    sim: bool = typer.Option(False, "--sim", help="Also in PyBullet: the nearest recorded history on the episodes "
                             "`bench rl` measured each force model on (about 20 min on one core), and the zero "
                             "action and random actions in each model's twin (--sim-episodes)."),
    models: Optional[str] = typer.Option(None, "--models", help="Comma-separated shipped models to re-measure; "
                                         "their rows in --out are replaced, the others kept (default: all)."),
    sim_episodes: int = typer.Option(30, "--sim-episodes", min=0, help="With --sim: episodes of each PyBullet twin "
                                     "for the zero action and random actions (0: none; 34 min on 2 workers for "
                                     "the nine twins at 30, the assembly's three most of it)."),
    workers: int = typer.Option(1, "--workers", min=1, help="Processes for the PyBullet twins' policies."),
    json_out: JsonOut = False,
) -> None:
    """How hard each shipped model's environment is: the zero action, random actions and (force models) the
    recording read backwards beside the model, on the same seeded episodes (about 3 min for the defaults)."""
    from ..bench.baselines import MODEL_NAMES, run_baselines

    names = MODEL_NAMES if models is None else listed(models, "--models", MODEL_NAMES)
    report = run_baselines(episodes, names, out=out, progress=not json_out, sim=sim, update=models is not None,
                           sim_episodes=sim_episodes, workers=workers)
    show(report, json_out, lambda r: r["markdown"])


@bench_app.command("conditions")
def bench_conditions(
    models: Optional[str] = typer.Option(None, "--models", help="Comma-separated models of rl.json measured in "
                                         "PyBullet (default: all of them)."),
    sim_episodes: Optional[int] = typer.Option(None, "--sim-episodes", min=1, help="PyBullet episodes in the other "
                                               "condition (default: rl.json's count; the same seeds)."),
    workers: int = typer.Option(2, "--workers", min=1, help="Models measured in parallel (one CPU each)."),
    out: Path = typer.Option(paths.RESULTS / "conditions.json", "--out", callback=output_file,
                             help="Where the report is written; a model already measured there is read."),
    json_out: JsonOut = False,
) -> None:
    """Success and required steps with and without vision errors, in the fictitious env and in PyBullet, failures
    counted at the cap: Table 2's three conditions and PyBullet's other one, measured here (about 25 min for
    every model at --sim-episodes 100 on 2 workers; an interrupted run resumes)."""
    from ..bench.conditions import run_conditions

    chosen = None if models is None else list(listed(models, "--models"))
    show(run_conditions(chosen, sim_episodes, workers, out=out, progress=not json_out), json_out,
         lambda r: r["markdown"])


@bench_app.command("generalist")
def bench_generalist(
    model: Path = typer.Option(paths.MODELS / "generic-insertion-forces", "--model", help="The generalist's model "
                               "directory."),
    tasks: list[Path] = typer.Option([], "--task", help="A held-out task file (repeatable; default: every file of "
                                     "examples/generic-insertion)."),
    episodes: int = typer.Option(100, "--episodes", min=1, help="PyBullet episodes per task file."),
    seed: int = typer.Option(EVALUATION_SEED, "--seed", min=0),
    workers: int = typer.Option(2, "--workers", min=1, help="Task files evaluated in parallel."),
    out: Path = typer.Option(paths.RESULTS / "generalist.json", "--out", callback=output_file,
                             help="Where the report is written (its table beside it, .md)."),
    json_out: JsonOut = False,
) -> None:
    """The generalist insertion model on task files it never saw, in PyBullet, beside the programmed
    parameters alone (about 1 min per task file at 100 episodes on one worker)."""
    from ..bench.generalist import run_generalist

    show(run_generalist(model, list(tasks) or None, episodes, seed, workers, out, progress=not json_out), json_out,
         lambda r: r["markdown"])
