"""Speed of one execution, and agreement of the fast physics settings with a fine reference."""

from __future__ import annotations

import os
import statistics
import time

import numpy as np
from ..optim.progress import track
from ..rl.calibrate import sample_cases
from ..spec.loader import load_task
from ..spec.scenario import scenarios
from ..task.execution import Executor
from .intervals import rate_cell

# The fine reference the fast defaults (dt 1/240, 30 solver iterations) are checked against.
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
    return {"median_s": statistics.median(times), "min_s": min(times), "p90_s": float(np.percentile(times, 90)),
            "runs": runs}


def respawn_in_place(cell) -> None:
    """The reset before executions were history-free, for its cost only: the movable objects removed and
    created again in the same world, the robot put back at home, the arm settled. It left PyBullet's pair
    cache and solver pools as the last execution had them (results depended on what ran before)."""
    bullet = cell.bullet
    for body in sorted((o.body for o in cell.objects.values() if not o.fixed), reverse=True):
        bullet.removeBody(body)
    bullet.removeConstraint(cell.robot.gear)
    cell.robot.reset()
    for obj in cell.objects.values():
        if not obj.fixed:
            cell._spawn(obj)
    for _ in range(max(1, round(cell.spec.physics.reset_settle_time / cell.world.dt))):
        cell.world.step()


def reset_cost(task_name: str, runs: int) -> dict:
    """What building every execution's world anew costs, against the in-place reset it replaced, measured
    in the same run: both resets and a whole execution, median wall times."""
    with Executor(load_task(task_name)) as executor:
        cell = executor.cell
        execution = median_wall_time(executor, runs)["median_s"]
        rebuild = _median_call(cell.reset, runs)
        respawn = _median_call(lambda: respawn_in_place(cell), runs)
    before = execution - rebuild + respawn
    return {"task": task_name, "execution_s": execution, "rebuild_s": rebuild, "respawn_s": respawn,
            "slowdown": (execution - before) / before}


def _median_call(fn, runs: int) -> float:
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def boundary_offsets(count: int, seed: int) -> list[dict[str, float]]:
    """Offsets spread where outcomes change: half probe the grasp window (fingers 10 mm from the
    peg, pads near its top), half the 2 mm insertion clearance (the peg is held off-centre by
    grasp.x along the finger pads, so insert.x - grasp.x and insert.y decide)."""
    rng = np.random.default_rng(seed)
    offsets = []
    for i in range(count):
        if i % 2 == 0:
            gx, gy, gz = rng.uniform(-0.015, 0.015), rng.uniform(-0.014, 0.014), rng.uniform(0.06, 0.105)
            ix, iy = gx + rng.uniform(-0.002, 0.002), rng.uniform(-0.002, 0.002)
        else:
            gx, gy, gz = rng.uniform(-0.008, 0.008), rng.uniform(-0.006, 0.006), rng.uniform(0.075, 0.095)
            ix, iy = gx + rng.uniform(-0.004, 0.004), rng.uniform(-0.004, 0.004)
        offsets.append({"grasp.x": gx, "grasp.y": gy, "grasp.z": gz, "insert.x": ix, "insert.y": iy,
                        "insert.z": rng.uniform(0.08, 0.13)})
    return offsets


def scenario_cases(count: int, seed: int) -> list[tuple[dict[str, float], tuple[float, float]]]:
    """Programmed parameters and vision errors as the optimizer benchmark draws them."""
    task = load_task("peg-in-hole")
    return [(s.programmed_parameters(task.space), s.vision_error) for s in scenarios(task, count, seed)]


def agreement(cases, progress: bool, label: str) -> dict:
    """How often the fast settings and the fine reference agree on grasped and inserted."""
    fast = Executor(load_task("peg-in-hole"))
    fine = Executor(load_task("peg-in-hole", REFERENCE))
    rows = []
    items = track(cases, f"fast vs reference, {label}", progress)
    for params, vision in items:
        a, b = fast.execute(params, vision), fine.execute(params, vision)
        rows.append((a.grasped == b.grasped, a.inserted == b.inserted, a.inserted, b.inserted))
    fast.close()
    fine.close()
    n = len(rows)
    return {
        "cases": n,
        "grasped_agreement": sum(r[0] for r in rows) / n,
        "inserted_agreement": sum(r[1] for r in rows) / n,
        "outcome_agreement": sum(r[0] and r[1] for r in rows) / n,
        "inserted_fast": sum(r[2] for r in rows),
        "inserted_reference": sum(r[3] for r in rows),
    }


def run_sim_benchmark(runs: int = 20, offsets: int = 120, seed: int = 0, progress: bool = True,
                      cases: int | None = None) -> dict:
    """`cases`: the sampled scenarios and the mixed cases compared with the reference, each (default:
    offsets / 2 and offsets, at least 50 of each)."""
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
    report["reset_cost"] = [reset_cost(name, runs) for name in ("peg-in-hole", "assembly")]
    boundary = [(params, (0.0, 0.0)) for params in boundary_offsets(offsets, seed)]
    report["agreement_boundary"] = agreement(boundary, progress, "boundary offsets")
    report["agreement_scenarios"] = agreement(scenario_cases(cases or max(50, offsets // 2), seed), progress,
                                              "scenarios")
    mixed = sample_cases(load_task("peg-in-hole"), cases or max(50, offsets), seed + 7)
    report["agreement_mixed"] = agreement(mixed, progress, "training-like and near-success cases")
    report["markdown"] = markdown(report)
    return report


def markdown(r: dict) -> str:
    b, s, m = r["agreement_boundary"], r["agreement_scenarios"], r["agreement_mixed"]
    return "\n".join([
        "| measure | value |",
        "|---|---|",
        f"| full peg-in-hole execution, wall time on 1 core: median (min) | {r['full_execution']['median_s']:.3f} s "
        f"({r['full_execution']['min_s']:.3f} s) |",
        f"| grasp-only execution, wall time on 1 core: median (min) | {r['grasp_execution']['median_s']:.3f} s "
        f"({r['grasp_execution']['min_s']:.3f} s) |",
        f"| fine reference (dt 1/240, 150 iterations), full execution | {r['reference_full_execution']['median_s']:.3f} s |",
        f"| simulation steps of a full execution | {r['full_sim_steps']} |",
        *(f"| {c['task']}: the world built anew for every execution (history-free) against the in-place reset "
          f"it replaced | {1000 * c['rebuild_s']:.1f} ms against {1000 * c['respawn_s']:.1f} ms: an execution "
          f"{100 * c['slowdown']:+.1f} % ({c['execution_s']:.3f} s) |" for c in r.get("reset_cost", [])),
        f"| agreement with the reference, {b['cases']} boundary offsets (grasped and inserted) "
        f"| {rate_cell(b['outcome_agreement'], b['cases'])} ({b['inserted_reference']} inserted) |",
        f"| agreement with the reference, {s['cases']} sampled scenarios (grasped and inserted) "
        f"| {rate_cell(s['outcome_agreement'], s['cases'])} ({s['inserted_reference']} inserted) |",
        f"| agreement with the reference, {m['cases']} cases half anywhere, half near success "
        f"| {rate_cell(m['outcome_agreement'], m['cases'])} ({m['inserted_reference']} inserted) |",
        "",
        "Agreement: the share of cases whose outcome (grasped and inserted) the fast settings judge as the fine "
        "reference does, with its Wilson 95 % interval; inserted: the cases the reference inserts.",
    ])
