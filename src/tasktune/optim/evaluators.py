"""Evaluators run executions: serially, in a local process pool, or on Ray actors.

Every worker owns one Executor (one PyBullet client). An execution's result depends only on its
parameters and vision error, and results come back in submission order, so an optimization
follows the same trajectory whichever evaluator runs it.
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from typing import Protocol, Sequence

import numpy as np

from ..execution import Executor
from ..spec.loader import TaskDefinition
from .base import Trial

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


class SerialEvaluator:
    workers = 1

    def __init__(self, task: TaskDefinition):
        self.executor = Executor(task)

    def evaluate(self, jobs):
        return [evaluate_with(self.executor, job) for job in jobs]

    def close(self):
        self.executor.close()


_worker_executor: Executor | None = None  # one per worker process


def _init_worker(task: TaskDefinition) -> None:
    global _worker_executor
    _worker_executor = Executor(task)


def _evaluate_in_worker(job: Job) -> Evaluation:
    return evaluate_with(_worker_executor, job)


class PoolEvaluator:
    """A local process pool; `spawn` so workers never inherit a parent's PyBullet or Ray state."""

    def __init__(self, task: TaskDefinition, workers: int | None = None):
        self.workers = workers or os.cpu_count() or 1
        self.pool = ProcessPoolExecutor(
            self.workers, mp_context=multiprocessing.get_context("spawn"),
            initializer=_init_worker, initargs=(task,),
        )

    def evaluate(self, jobs):
        return list(self.pool.map(_evaluate_in_worker, jobs))

    def close(self):
        self.pool.shutdown(cancel_futures=True)


class RayEvaluator:
    """Ray actors, each with its own cell; joins RAY_ADDRESS / `address` or starts a local Ray."""

    def __init__(self, task: TaskDefinition, workers: int | None = None, address: str | None = None):
        from .processes import connect_ray

        ray = self.ray = connect_ray(workers, address)
        self.workers = workers or int(ray.available_resources().get("CPU", 1))
        actor = ray.remote(num_cpus=1)(_RayCell)
        self.actors = [actor.remote(task) for _ in range(self.workers)]

    def evaluate(self, jobs):
        refs = [self.actors[i % self.workers].evaluate.remote(job) for i, job in enumerate(jobs)]
        return self.ray.get(refs)

    def close(self):
        for a in self.actors:
            self.ray.kill(a)
        self.actors = []


class _RayCell:
    def __init__(self, task: TaskDefinition):
        self.executor = Executor(task)

    def evaluate(self, job: Job) -> Evaluation:
        return evaluate_with(self.executor, job)


def make_evaluator(task: TaskDefinition, workers: int = 1, ray: bool = False, ray_address: str | None = None):
    if ray or ray_address:
        return RayEvaluator(task, workers if workers > 1 else None, ray_address)
    if workers > 1:
        return PoolEvaluator(task, workers)
    return SerialEvaluator(task)
