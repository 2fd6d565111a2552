"""`tasktune bench search`: the search skill alone against a vision error of a given size, in seeded
directions: does one execution of peg-in-hole-search insert the peg, how often does the plain task
jam there, and what robot time does the search cost."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..optim.progress import track
from ..paths import RESULTS
from ..spec.loader import load_task
from ..task.execution import Executor


def run_search_benchmark(error: float = 0.004, scenarios: int = 20, seed: int = 2024,
                         out: Path = RESULTS / "search.json", progress: bool = True) -> dict:
    """`scenarios` vision errors of exactly `error` metres in seeded directions, the nominal parameters."""
    angles = np.random.default_rng(seed).uniform(0.0, 2 * np.pi, scenarios)
    errors = [(float(error * np.cos(a)), float(error * np.sin(a))) for a in angles]
    rows = []
    with Executor(load_task("peg-in-hole-search")) as search, Executor(load_task("peg-in-hole")) as plain:
        for vision in track(errors, "scenarios", progress):
            found, straight = search.execute(None, vision), plain.execute(None, vision)
            rows.append({"vision_error": vision, "success": found.success, "robot_time_s": round(found.robot_time_s, 2),
                         "plain_success": straight.success, "plain_robot_time_s": round(straight.robot_time_s, 2)})
    times = [r["robot_time_s"] for r in rows]
    searched = [r["robot_time_s"] for r in rows if r["success"] and not r["plain_success"]]
    report = {"error_m": error, "scenarios": scenarios, "seed": seed, "rows": rows,
              "success_rate": float(np.mean([r["success"] for r in rows])),
              "plain_success_rate": float(np.mean([r["plain_success"] for r in rows])),
              "robot_time_s_median": float(np.median(times)) if times else None,
              "searched_robot_time_s_median": float(np.median(searched)) if searched else None,
              "straight_robot_time_s_median": float(np.median([r["plain_robot_time_s"] for r in rows]))}
    report["markdown"] = markdown(report)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=2))
    return report


def _seconds(value: float | None) -> str:
    return "-" if value is None else f"{value:.1f} s"


def markdown(report: dict) -> str:
    return "\n".join([
        f"A {1000 * report['error_m']:g} mm vision error in {report['scenarios']} seeded directions, the nominal "
        "parameters, one execution each.", "",
        "| task | inserted in one execution | robot time of an execution, median |", "|---|---|---|",
        f"| peg-in-hole-search | {100 * report['success_rate']:.0f} % | {_seconds(report['robot_time_s_median'])} "
        f"(when it searched: {_seconds(report['searched_robot_time_s_median'])}) |",
        f"| peg-in-hole | {100 * report['plain_success_rate']:.0f} % | {_seconds(report['straight_robot_time_s_median'])} |",
    ])
