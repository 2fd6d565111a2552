"""Parallel execution that pays: executions per second with 1 and 2 workers, on the local process
pool and on Ray, for one batched optimization, the optimizer benchmark and a recording; the
efficiency (speed-up / workers) of each, start-up included; and a projection of the paper's
1,400-minute peg-in-hole recording onto more Ray workers from the measured rate per worker."""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

from ..forces.recording import record
from ..optim.evaluators import make_evaluator
from ..optim.plan import parse_entry, plan
from ..optim.session import optimize
from ..spec.loader import load_task
from ..spec.scenario import Scenario
from .optimizers import read_rows, run_benchmark

OPTIMIZATION_EXECUTIONS = 500  # the default budget: a whole optimization, start-up included
BENCHMARK = {"entries": ["hill-climb:stages"], "runs": 20, "budget": 30}
RECORDING_POINTS = 5  # per axis of the peg-in-hole recording: 625 executions of the whole task


def _evaluator(task, backend: str, workers: int):
    return make_evaluator(task, workers, ray=backend == "ray")


def _shutdown(backend: str) -> None:
    if backend == "ray":
        import ray

        ray.shutdown()


def startup(task, backend: str, workers: int) -> float:
    """Seconds from nothing to the first result: processes, PyBullet and the scene, once per worker."""
    started = time.perf_counter()
    evaluator = _evaluator(task, backend, workers)
    evaluator.evaluate([(task.space.defaults, (0.0, 0.0))] * workers)
    elapsed = time.perf_counter() - started
    evaluator.close()
    _shutdown(backend)
    return elapsed


def optimization(task, backend: str, workers: int, executions: int = OPTIMIZATION_EXECUTIONS) -> dict:
    spec = plan(task, "peg-in-hole", parse_entry("random"), Scenario((0.002, -0.001), {"grasp.x": 0.004}), seed=1,
                budget=executions, until="budget")
    started = time.perf_counter()
    evaluator = _evaluator(task, backend, workers)
    try:
        summary = optimize(spec, task, evaluator)
    finally:
        evaluator.close()
        _shutdown(backend)
    return {"executions": summary.executions, "wall_time_s": time.perf_counter() - started}


def benchmark(backend: str, workers: int, runs: int = BENCHMARK["runs"], budget: int = BENCHMARK["budget"]) -> dict:
    with tempfile.TemporaryDirectory() as scratch:
        started = time.perf_counter()
        run_benchmark(BENCHMARK["entries"], runs=runs, budget=budget, workers=workers,
                      out=Path(scratch), progress=False, ray=backend == "ray")
        wall = time.perf_counter() - started
        executions = sum(int(r["executions"]) for r in read_rows(Path(scratch) / "runs.csv"))
    _shutdown(backend)
    return {"executions": executions, "wall_time_s": wall}


def recording(backend: str, workers: int, points: int = RECORDING_POINTS) -> dict:
    with tempfile.TemporaryDirectory() as scratch:
        started = time.perf_counter()
        summary = record("peg-in-hole", "peg-in-hole", Path(scratch) / "r.h5", workers=workers, ray=backend == "ray",
                         progress=False, overrides=[f"forces.recordings.peg-in-hole.points={points}"])
        wall = time.perf_counter() - started
    _shutdown(backend)
    return {"executions": summary["points"], "wall_time_s": wall}


def run_scaling(backends=("pool", "ray"), workers=(1, 2), progress: bool = True,
                executions: int = OPTIMIZATION_EXECUTIONS, runs: int = BENCHMARK["runs"],
                budget: int = BENCHMARK["budget"], points: int = RECORDING_POINTS) -> dict:
    """Each workload on each backend with each number of workers. `executions` (the optimization's budget),
    `runs` and `budget` (the benchmark's processes and their budget) and `points` (the recording's grid
    points per axis) size them: the defaults are the measured workloads, smaller ones a quick check of a
    machine or a cluster."""
    os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"  # a local Ray stays on loopback
    task = load_task("peg-in-hole")
    workloads = {f"one batched optimization (random, {executions} executions)":
                 lambda b, w: optimization(task, b, w, executions),
                 f"optimizer benchmark (hill-climb:stages, {runs} processes)":
                 lambda b, w: benchmark(b, w, runs, budget),
                 f"recording (peg-in-hole, {points ** 4} whole executions)": lambda b, w: recording(b, w, points)}
    rows, startups = [], {}
    for backend in backends:
        for n in workers:
            startups[f"{backend}, {n} worker(s)"] = round(startup(task, backend, n), 2)
            if progress:
                print(f"start-up {backend} x{n}: {startups[f'{backend}, {n} worker(s)']} s", flush=True)
        for name, run in workloads.items():
            base = None
            for n in workers:
                measured = run(backend, n)
                rate = measured["executions"] / measured["wall_time_s"]
                base = base or rate
                rows.append({"workload": name, "backend": backend, "workers": n,
                             "executions": measured["executions"], "wall_time_s": round(measured["wall_time_s"], 2),
                             "executions_per_s": round(rate, 2), "efficiency": round(rate / base / n, 3)})
                if progress:
                    print(rows[-1], flush=True)
    report = {"rows": rows, "startup_s": startups}
    report["projection"] = projection(rows)
    report["markdown"] = markdown(report)
    return report


def projection(rows: list[dict]) -> dict:
    """How long the paper's peg-in-hole recording (4,096 executions of the whole task; 1,400 min) would
    take here on 1, 8 and 64 Ray workers: the measured recording rate per worker, scaled by the measured
    two-worker efficiency (a projection, not a measurement: one machine has 2 cores)."""
    ray = [r for r in rows if r["backend"] == "ray" and r["workload"].startswith("recording")]
    if not ray:
        return {}
    per_worker = ray[0]["executions_per_s"]
    efficiency = ray[-1]["efficiency"]
    return {f"{n} workers": round(4096 / (per_worker * n * (efficiency if n > 1 else 1.0)) / 60, 2) for n in (1, 8, 64)}


def markdown(r: dict) -> str:
    lines = ["| workload | backend | workers | executions | wall time | executions per s | efficiency |",
             "|---|---|---|---|---|---|---|"]
    lines += [f"| {x['workload']} | {x['backend']} | {x['workers']} | {x['executions']} | {x['wall_time_s']:.1f} s | "
              f"{x['executions_per_s']:.2f} | {x['efficiency']:.2f} |" for x in r["rows"]]
    lines.append("")
    lines.append("Start-up (processes, PyBullet and the scene, to the first result): " +
                 ", ".join(f"{k} {v:.1f} s" for k, v in r["startup_s"].items()))
    if r["projection"]:
        lines.append("Projection of the paper's 1,400-minute peg-in-hole recording (4,096 executions): " +
                     ", ".join(f"{k} {v:.1f} min" for k, v in r["projection"].items()) + " (projected, not measured)")
    return "\n".join(lines)
