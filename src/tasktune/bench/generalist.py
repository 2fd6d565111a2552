"""`tasktune bench generalist`: the generalist insertion model on task files it never saw (other widths
and clearances than its recordings', each profile), every episode executed in PyBullet with vision
errors, beside what the programmed parameters alone achieve on the same episodes.

Required steps count the first look (one execution) as `tasktune evaluate` does; the median is given of
the successes and with failed episodes counted at the step cap.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from ..paths import MODELS, RESULTS
from ..rl.baselines import BASELINES
from ..rl.evaluate import evaluate, evaluate_agent, load_config, sim_twin
from ..forces.recording import summarize
from ..rl.generic_insertion import Fit, training_recordings
from ..rl.ids import EVALUATION_SEED
from ..spec.loader import load_task
from .intervals import median_text, rate_cell, rate_text
from .trainings import in_workers

MODEL = MODELS / "generic-insertion-forces"
HELD_OUT = Path("examples/generic-insertion")
OUT = RESULTS / "generalist.json"
SEED = EVALUATION_SEED  # tasktune evaluate's default


def programmed_rate(model: Path, task: str, episodes: int, seed: int) -> float:
    """The same episodes' success with the programmed parameters, not tuned: one execution each."""
    config = load_config(model)
    env_id, kwargs = sim_twin(config.env_id), dict(config.env_kwargs) | {"task": task, "cell": "pybullet"}
    probe = gym.make(env_id, **kwargs)
    zero = BASELINES["zero"](probe.observation_space, probe.action_space, seed)
    probe.close()
    return evaluate_agent(zero, env_id, kwargs, 1, episodes, seed)["success_rate"]


def held_out_row(model: Path, task: str, episodes: int, seed: int) -> dict[str, Any]:
    report = evaluate(model, episodes, seed, sim=True, task=Path(task), per_episode=True)
    fit = Fit.of(load_task(task), 0, task)
    return {"task": task, "profile": fit.profile, "width_mm": round(1000 * fit.width, 2),
            "clearance_mm": round(1000 * fit.clearance, 2), "episodes": episodes, "seed": seed,
            **{k: report[k] for k in ("success_rate", "success_rate_within_5", "required_steps_median",
                                      "required_steps_max", "step_cap", "required_steps_median_counting_failures")},
            "steps": report["steps"], "successes": report["successes"],
            "programmed_success_rate": programmed_rate(model, task, episodes, seed)}


def run_generalist(model: Path = MODEL, tasks: list[Path] | None = None, episodes: int = 100, seed: int = SEED,
                   workers: int = 2, out: Path = OUT, progress: bool = True) -> dict[str, Any]:
    tasks = tasks or sorted(HELD_OUT.glob("*.yaml"))
    for task in tasks:  # a wrong task file or model is told at once, not by a worker
        Fit.of(load_task(task), 0, str(task))
    load_config(model)
    rows = in_workers("held-out task files", held_out_row, [(model, str(t), episodes, seed) for t in tasks],
                      workers, progress)
    report = {"model": str(model), "episodes": episodes, "seed": seed, "rows": rows, "pooled": pooled(rows),
              "recordings": recorded()}
    report["markdown"] = markdown(report)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=1))
    out.with_suffix(".md").write_text(report["markdown"] + "\n")
    return report


def recorded() -> list[dict[str, Any]]:
    """What the model learned from: each training variant's recording, its points, successes and the sum
    of its executions' times (one core)."""
    rows = []
    for path in training_recordings():
        summary = summarize(path)
        rows.append({"variant": path.stem, "points": summary["points"], "successes": summary["outcomes"]["success"],
                     "simulation_time_s": summary["simulation_time_s"]})
    return rows


def pooled(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Every held-out episode together: the success rate, and the median of the required steps with its
    interval (of the successes, and with failures at the cap)."""
    successes = [ok for r in rows for ok in r["successes"]]
    solved = [s for r in rows for s, ok in zip(r["steps"], r["successes"]) if ok]
    capped = [s if ok else r["step_cap"] for r in rows for s, ok in zip(r["steps"], r["successes"])]
    return {"episodes": len(successes), "success_rate": float(np.mean(successes)),
            "successes": int(np.sum(successes)), "required_steps_median": float(np.median(solved)),
            "required_steps_median_interval": median_text(solved),
            "required_steps_median_counting_failures": float(np.median(capped)),
            "success_rate_within_5": float(np.mean([ok and s <= 5 for r in rows
                                                    for s, ok in zip(r["steps"], r["successes"])]))}


def markdown(report: dict[str, Any]) -> str:
    lines = ["| held-out task file | profile | width | clearance per side | success | required steps: median "
             "(max) | within 5 | programmed parameters alone |", "|---|---|---|---|---|---|---|---|"]
    for r in report["rows"]:
        n = r["episodes"]
        lines.append(f"| {Path(r['task']).name} | {r['profile']} | {r['width_mm']:g} mm | {r['clearance_mm']:g} mm | "
                     f"{rate_text(round(r['success_rate'] * n), n)} | {r['required_steps_median']:g} "
                     f"({r['required_steps_max']}) | {rate_cell(r['success_rate_within_5'], n)} | "
                     f"{rate_cell(r['programmed_success_rate'], n)} |")
    p = report["pooled"]
    lines.append(f"| **all** | | | | {rate_text(p['successes'], p['episodes'])} | {p['required_steps_median']:g} "
                 f"{p['required_steps_median_interval']} | {rate_cell(p['success_rate_within_5'], p['episodes'])} | |")
    lines += ["", f"{report['model']} in PyBullet, {report['episodes']} episodes per task file (seeds "
              f"{report['seed']} on), with vision errors; required steps count the first look, the median of the "
              "successes with its 95 % interval for all; a round hole's clearance is to its polygon's corners."]
    times = [r["simulation_time_s"] for r in report["recordings"]]
    lines += ["", f"It learned from {len(times)} recordings of {report['recordings'][0]['points']} points each "
              f"(`tasktune record generic-insertion`): {min(times):.0f} to {max(times):.0f} s of executions per "
              f"variant on one core, {sum(times) / 60:.1f} min in all."]
    return "\n".join(lines)
