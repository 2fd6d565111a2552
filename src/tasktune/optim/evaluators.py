"""Evaluators run executions: serially, in a local process pool, or on Ray actors.

Every worker owns one Executor (one cell). An execution's result depends only on its
parameters and vision error, and results come back in submission order, so an optimization
follows the same trajectory whichever evaluator runs it.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Iterator, Protocol, Sequence

import numpy as np

from ..spec.loader import TaskDefinition
from ..task.execution import Executor
from .base import Trial
from .pools import connect_ray, spawn_pool

# parameters, vision error (x, y or per object) and, optionally, true objects moved from their spec
# and the last action to execute
Job = tuple  # (params, vision_error[, displacement[, until_action]])


@dataclass(frozen=True)
class Evaluation:
    """One execution judged on the whole task and on each of its actions, with its force phases."""

    params: dict[str, float]
    task: Trial
    actions: tuple[Trial, ...]
    phases: dict = field(default_factory=dict)  # force phase -> (length x 6 history, duration s)

    def judged(self, action: int | None) -> Trial:
        return self.task if action is None else self.actions[action]


def evaluate_with(executor: Executor, job: Job) -> Evaluation:
    params, vision, *rest = job
    displacement, until = (list(rest) + [None, None])[:2]
    result = executor.execute(params, vision, displacement=displacement, until_action=until)
    return Evaluation(
        result.params, Trial.from_result(result),
        tuple(Trial.from_result(result, i) for i in range(len(result.actions))),
        {name: (history.astype(np.float32), duration) for name, (history, duration) in result.phases.items()},
    )


class Evaluator(Protocol):
    workers: int

    def evaluate(self, jobs: Sequence[Job]) -> list[Evaluation]: ...

    def close(self) -> None: ...


def stream(evaluator, jobs: Sequence[Job]) -> Iterator[Evaluation]:
    """The evaluations in submission order, each as soon as it and those before it are done; a
    consumer that stops early leaves the rest unexecuted where the evaluator can cancel them."""
    streamed = getattr(evaluator, "stream", None)
    yield from streamed(jobs) if streamed is not None else evaluator.evaluate(jobs)


class SerialEvaluator:
    workers = 1

    def __init__(self, task: TaskDefinition, cell: str = "pybullet"):
        self.executor = Executor(task, cell=cell)

    def evaluate(self, jobs):
        return list(self.stream(jobs))

    def stream(self, jobs):
        return (evaluate_with(self.executor, job) for job in jobs)

    def close(self):
        self.executor.close()


_per_process: dict = {}  # (key, cell) -> SerialEvaluator, in this process


def per_process_evaluator(task: TaskDefinition, key: str, cell="pybullet") -> SerialEvaluator:
    """One cell per process for `key` (a task's name), built on first use and kept for the next
    optimization the process runs: a benchmark's worker pays a cell's start-up once."""
    if (key, cell) not in _per_process:
        _per_process[key, cell] = SerialEvaluator(task, cell=cell)
    return _per_process[key, cell]


_worker_executor: Executor | None = None  # one per worker process


def _init_worker(task: TaskDefinition, cell: str) -> None:
    global _worker_executor
    _worker_executor = Executor(task, cell=cell)


def _evaluate_in_worker(job: Job) -> Evaluation:
    return evaluate_with(_worker_executor, job)


def _worker_ready() -> int:
    return os.getpid()


class PoolEvaluator:
    """A local process pool; `spawn` so workers never inherit a parent's PyBullet or Ray state."""

    def __init__(self, task: TaskDefinition, workers: int | None = None, cell: str = "pybullet"):
        self.workers = workers or os.cpu_count() or 1
        self.pool = spawn_pool(self.workers, _init_worker, (task, cell))
        # The pool spawns a process only when no worker is idle: an optimization that starts with one
        # execution would start its second worker seconds later, mid-run. Start them all now, together.
        for ready in [self.pool.submit(_worker_ready) for _ in range(self.workers)]:
            ready.result()

    def evaluate(self, jobs):
        return list(self.stream(jobs))

    def stream(self, jobs):
        futures = [self.pool.submit(_evaluate_in_worker, job) for job in jobs]
        try:
            for future in futures:
                yield future.result()
        finally:
            for future in futures:
                future.cancel()

    def close(self):
        self.pool.shutdown(cancel_futures=True)


class RayEvaluator:
    """Ray actors, each with its own cell; joins RAY_ADDRESS / `address` or starts a local Ray."""

    def __init__(self, task: TaskDefinition, workers: int | None = None, address: str | None = None,
                 cell: str = "pybullet"):
        ray = self.ray = connect_ray(workers, address)
        self.workers = workers or int(ray.available_resources().get("CPU", 1))
        actor = ray.remote(num_cpus=1)(_RayCell)
        self.actors = [actor.remote(task, cell) for _ in range(self.workers)]

    def evaluate(self, jobs):
        return list(self.stream(jobs))

    def stream(self, jobs):
        """Two executions queued per actor (the second hides Ray's round trip), the next job to whichever
        actor frees a slot first (an actor given every other job would sit idle behind the other's long
        executions); results in order."""
        jobs, finished, running = list(jobs), {}, {}  # running: ref -> (job index, actor)
        idle, submitted, yielded = list(self.actors) * 2, 0, 0
        try:
            while yielded < len(jobs):
                while idle and submitted < len(jobs):
                    actor = idle.pop(0)
                    running[actor.evaluate.remote(jobs[submitted])] = (submitted, actor)
                    submitted += 1
                while yielded in finished:
                    yield finished.pop(yielded)
                    yielded += 1
                if running and yielded < len(jobs):
                    ready, _ = self.ray.wait(list(running), num_returns=1)
                    index, actor = running.pop(ready[0])
                    finished[index] = self.ray.get(ready[0])
                    idle.append(actor)
        finally:
            for ref in running:  # the consumer stopped early: what has not run yet need not run
                try:
                    self.ray.cancel(ref)
                except Exception:  # a Ray that cannot cancel a running actor task lets it finish
                    pass

    def close(self):
        for a in self.actors:
            self.ray.kill(a)
        self.actors = []


class _RayCell:
    def __init__(self, task: TaskDefinition, cell: str):
        self.executor = Executor(task, cell=cell)

    def evaluate(self, job: Job) -> Evaluation:
        return evaluate_with(self.executor, job)


def make_evaluator(task: TaskDefinition, workers: int | None = 1, ray: bool = False, ray_address: str | None = None,
                   cell: str = "pybullet"):
    """`workers` executions at once: serial for one, else a process pool; on Ray that many actors
    (None: one per CPU of the cluster)."""
    if ray or ray_address:
        return RayEvaluator(task, workers, ray_address, cell)
    if (workers or 1) > 1:
        return PoolEvaluator(task, workers, cell)
    return SerialEvaluator(task, cell)
