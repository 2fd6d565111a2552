"""Speed of one execution, and agreement of the fast physics settings with a fine reference."""

from __future__ import annotations

import os
import statistics
import time

import numpy as np
from rich.progress import track

from ..execution import Executor
from ..task.loader import load_task

REFERENCE = ["physics.time_step=0.004166666666666667", "physics.solver_iterations=150"]


def pin_to_one_core() -> int | None:
    """Measure on one core, as the goal is stated; returns the core used."""
    if not hasattr(os, "sched_setaffinity"):
        return None
    core = min(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {core})
    return core


def median_wall_time(executor: Executor, runs: int) -> dict[str, float]:
    executor.execute()  # warm-up
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        executor.execute()
        times.append(time.perf_counter() - start)
    return {"median_s": statistics.median(times), "p90_s": float(np.percentile(times, 90)), "runs": runs}


def boundary_offsets(count: int, seed: int) -> list[dict[str, float]]:
    """Offsets spread over the region where outcomes change (grasp window, 2 mm insertion clearance)."""
    rng = np.random.default_rng(seed)
    offsets = []
    for _ in range(count):
        offsets.append({
            "grasp.x": rng.uniform(-0.015, 0.015), "grasp.y": rng.uniform(-0.015, 0.015),
            "grasp.z": 0.085 + rng.uniform(-0.025, 0.02),
            "insert.x": rng.uniform(-0.005, 0.005), "insert.y": rng.uniform(-0.005, 0.005),
            "insert.z": 0.10 + rng.uniform(-0.025, 0.04),
        })
    return offsets


def agreement(offsets: list[dict[str, float]], progress: bool) -> dict:
    fast = Executor(load_task("peg-in-hole"))
    fine = Executor(load_task("peg-in-hole", REFERENCE))
    rows = []
    items = track(offsets, description="fast vs reference") if progress else offsets
    for params in items:
        a, b = fast.execute(params), fine.execute(params)
        rows.append((a.grasped == b.grasped, a.inserted == b.inserted, a.inserted, b.inserted))
    fast.close()
    fine.close()
    n = len(rows)
    return {
        "offsets": n,
        "grasped_agreement": sum(r[0] for r in rows) / n,
        "inserted_agreement": sum(r[1] for r in rows) / n,
        "outcome_agreement": sum(r[0] and r[1] for r in rows) / n,
        "inserted_fast": sum(r[2] for r in rows), "inserted_reference": sum(r[3] for r in rows),
    }


def run_sim_benchmark(runs: int = 20, offsets: int = 60, seed: int = 0, progress: bool = True) -> dict:
    core = pin_to_one_core()
    with Executor(load_task("peg-in-hole")) as full, Executor(load_task("peg-grasp")) as grasp:
        report = {
            "core": core,
            "full_execution": median_wall_time(full, runs),
            "grasp_execution": median_wall_time(grasp, runs),
            "full_sim_steps": full.execute().sim_steps,
        }
    with Executor(load_task("peg-in-hole", REFERENCE)) as fine:
        report["reference_full_execution"] = median_wall_time(fine, max(3, runs // 4))
    report["agreement"] = agreement(boundary_offsets(offsets, seed), progress)
    report["markdown"] = to_markdown(report)
    return report


def to_markdown(r: dict) -> str:
    ag = r["agreement"]
    return "\n".join([
        "| measure | value |",
        "|---|---|",
        f"| full peg-in-hole execution, median wall time (1 core) | {r['full_execution']['median_s']:.3f} s |",
        f"| grasp-only execution, median wall time (1 core) | {r['grasp_execution']['median_s']:.3f} s |",
        f"| fine reference (dt 1/240, 150 iterations), median | {r['reference_full_execution']['median_s']:.3f} s |",
        f"| simulation steps of a full execution | {r['full_sim_steps']} |",
        f"| agreement with the reference, grasped | {100 * ag['grasped_agreement']:.1f} % of {ag['offsets']} offsets |",
        f"| agreement with the reference, inserted | {100 * ag['inserted_agreement']:.1f} % |",
        f"| agreement on both outcomes | {100 * ag['outcome_agreement']:.1f} % |",
    ])
