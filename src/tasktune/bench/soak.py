"""R2, simulator faults: random parameter sets over the whole bounds, on random task variants.

Each variant is the built-in peg-in-hole (or peg-grasp) with its object, hole, masses, frictions,
positions and physics settings drawn at random; a variant the loader refuses counts as refused
(that is the task-file validation working). Every accepted variant executes a group of parameter
sets drawn uniformly within its bounds, with a vision error. Whatever the physics does (NaN or
exploding poses, unreachable targets, timeouts), an execution must come back as a result with a
failure reason: an exception is a crash, counted and reported, never raised.
"""

from __future__ import annotations

import collections
import time

import numpy as np

from ..errors import TaskTuneError
from ..optim.pools import spawn_pool
from ..optim.progress import progress_bar
from ..spec.loader import load_task
from ..spec.scenario import draw_errors
from ..task.execution import Executor

GROUP = 10  # executions per variant (building a cell costs about two executions)


def sample_variant(rng: np.random.Generator) -> tuple[str, list[str]]:
    """A random variant of a built-in task, as --set overrides."""
    shape = str(rng.choice(["cylinder", "box", "cone", "sphere"]))
    r, h = rng.uniform(0.012, 0.038), rng.uniform(0.04, 0.15)
    peg = {"cylinder": f"{{shape: cylinder, radius: {r:.4f}, height: {h:.4f}",
           "box": f"{{shape: box, size: [{2 * r:.4f}, {2 * rng.uniform(0.012, 0.038):.4f}, {h:.4f}]",
           "cone": f"{{shape: cone, radius: {r:.4f}, height: {h:.4f}, top_radius: {r * rng.uniform(0.3, 1):.4f}",
           "sphere": f"{{shape: sphere, radius: {r:.4f}"}[shape]
    peg += (f", position: [{rng.uniform(0.35, 0.65):.3f}, {rng.uniform(-0.3, -0.05):.3f}],"
            f" mass: {rng.uniform(0.02, 1.5):.3f}, friction: {rng.uniform(0.1, 1.5):.2f}, yaw: {rng.uniform(-3, 3):.2f}}}")
    task = str(rng.choice(["peg-in-hole", "peg-in-hole", "peg-grasp"]))
    overrides = [f"objects.peg={peg}"]
    if task == "peg-in-hole":
        overrides += [
            f"objects.hole.radius={r + rng.uniform(-0.002, 0.012):.4f}", f"objects.hole.depth={rng.uniform(0.01, 0.12):.3f}",
            f"objects.hole.profile={rng.choice(['round', 'square'])}", f"objects.hole.wall={rng.uniform(0.005, 0.05):.3f}",
            f"objects.hole.position=[{rng.uniform(0.3, 0.7):.3f}, {rng.uniform(0.05, 0.3):.3f}]",
            f"objects.hole.yaw={rng.uniform(-3, 3):.2f}", f"objects.hole.friction={rng.uniform(0.05, 1.5):.2f}",
        ]
    overrides += [f"physics.solver_iterations={int(rng.integers(5, 80))}",
                  f"physics.time_step={rng.choice([1 / 480, 1 / 240, 1 / 120, 1 / 60]):.6f}",
                  f"physics.arm_position_gain={rng.uniform(0.05, 1.0):.3f}",
                  f"physics.table_friction={rng.uniform(0.05, 1.5):.2f}",
                  f"physics.max_sim_time={rng.uniform(2, 20):.1f}"]
    return task, overrides


def soak_group(task_name: str, overrides: list[str], seed: int, count: int) -> dict:
    """Execute `count` random parameter sets on one variant; exceptions are caught and counted."""
    tally = {"executions": 0, "crashes": [], "failures": collections.Counter(), "succeeded": 0}
    task = load_task(task_name, overrides)
    rng = np.random.default_rng(seed)
    space = task.space
    try:
        executor = Executor(task)
    except Exception as exc:  # noqa: BLE001 - the point of a soak: nothing may escape unreported
        tally["crashes"].append(f"building the cell: {exc.__class__.__name__}: {exc}")
        return tally
    with executor:
        for _ in range(count):
            params = space.to_dict(rng.uniform(space.low, space.high))
            error = draw_errors([task.vision_object], task.spec.scenario.vision_error, rng)[task.vision_object]
            vision = tuple(float(v) for v in error)
            tally["executions"] += 1
            try:
                result = executor.execute(params, vision)
            except Exception as exc:  # noqa: BLE001
                tally["crashes"].append(f"{exc.__class__.__name__}: {exc}")
                continue
            if not np.isfinite(result.reward):
                tally["crashes"].append(f"non-finite reward with failure {result.failure!r}")
            tally["succeeded"] += result.success
            if result.failure:
                tally["failures"][result.failure.kind] += 1
    return tally


def run_soak(executions: int = 10_000, seed: int = 0, workers: int = 1, progress: bool = True) -> dict:
    rng = np.random.default_rng(seed)
    groups, refused = [], collections.Counter()
    while sum(g[3] for g in groups) < executions:
        task, overrides = sample_variant(rng)
        try:
            load_task(task, overrides)
        except TaskTuneError as exc:  # the validation refusing an impossible variant: counted, not executed
            refused[getattr(exc, "field", None) or str(exc)[:60]] += 1
            continue
        groups.append((task, overrides, int(rng.integers(2**31)), min(GROUP, executions - sum(g[3] for g in groups))))
    started = time.perf_counter()
    totals = {"executions": 0, "variants": len(groups), "refused_variants": sum(refused.values()), "crashes": [],
              "failures": collections.Counter(), "succeeded": 0}
    with progress_bar("soak", progress) as bar, \
            spawn_pool(workers) as pool:
        job = bar.add_task("variants", total=len(groups))
        for tally in pool.map(soak_group, *zip(*groups)):
            totals["executions"] += tally["executions"]
            totals["succeeded"] += tally["succeeded"]
            totals["crashes"] += tally["crashes"]
            totals["failures"].update(tally["failures"])
            bar.advance(job)
    totals["wall_time_s"] = round(time.perf_counter() - started, 1)
    totals["failures"] = dict(totals["failures"].most_common())
    totals["refused_reasons"] = dict(refused.most_common(8))
    totals["markdown"] = markdown(totals)
    return totals


def markdown(r: dict) -> str:
    lines = ["| measure | value |", "|---|---|",
             f"| executions | {r['executions']} on {r['variants']} random task variants "
             f"({r['refused_variants']} more refused by the task-file validation) |",
             f"| crashes (exceptions, non-finite rewards) | {len(r['crashes'])} |",
             f"| successful executions | {r['succeeded']} |",
             f"| wall time | {r['wall_time_s']:.0f} s |"]
    for kind, count in list(r["failures"].items())[:8]:
        lines.append(f"| failed: {kind} | {count} |")
    return "\n".join(lines)
