"""One optimization process: from a scenario's programmed parameters to a successful execution.

`mode="joint"` tunes all parameters at once; `mode="actions"` is the TOF way: action by action in
task order, each action's parameters tuned (judged on that action) while the earlier actions keep
their best values; `mode="stages"` goes one level further, tuning each action stage by stage (by
default its pick parameters until the part is held as its fit allows, then its place parameters
until it succeeds). A
one-action task such as peg-in-hole is the degenerate case of "actions".

Every execution is appended to the run log as it finishes; resuming replays the log through a
fresh optimizer with the same seed (verifying it proposes the same candidates) and goes on.
"""

from __future__ import annotations

import time
from contextlib import closing
from functools import partial
from dataclasses import asdict, dataclass, field, replace
from typing import Any, Callable, Literal

import numpy as np

from ..cell.registry import CellChoice
from ..errors import TaskTuneError
from ..judge.criteria import goal_reached
from ..spec.loader import TaskDefinition, action_stages, horizontal_offsets, load_task, referenced_parameters
from ..spec.scenario import Scenario
from ..spec.schema import StageSpec
from .base import Trial
from .evaluators import Evaluator, stream
from .registry import ask_size, make_optimizer, model_files, planned_batch
from .runlog import RunLog


@dataclass
class Phase:
    """One optimizer's turn: `executions` of them (None: until the budget or the goal), in `mode`.

    A warm start is two phases: a trained model proposes the first few executions, then another
    optimizer refines from the best of them. With `patience`, the phase ends early once that many
    executions in a row did not raise its best reward (a model that stopped helping hands over).
    """

    optimizer: str
    mode: Literal["joint", "actions", "stages"] = "stages"
    options: dict[str, Any] = field(default_factory=dict)
    executions: int | None = None
    patience: int | None = None

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "Phase":
        return cls(**{k: data[k] for k in cls.__dataclass_fields__ if k in data})


@dataclass
class RunSpec:
    """Everything that determines an optimization process (stored in the run log's header)."""

    task: str
    phases: list[Phase]
    seed: int = 0
    budget: int = 500
    until: Literal["success", "budget"] = "success"
    batch: int | None = None  # candidates per ask (the plan); None: the optimizer's natural batch
    overrides: list[str] = field(default_factory=list)
    scenario: dict[str, Any] = field(default_factory=dict)
    task_hash: str | None = None  # content hash of the validated task: a resume on another task is refused
    # Per action (by name): a phase that starts the tuning of its last stage (its place parameters),
    # such as that part's insertion model proposing the first executions; then the run's optimizer.
    action_warm_starts: dict[str, Phase] = field(default_factory=dict)
    cell: str = "pybullet"  # the backend every execution of the run goes to
    cell_options: dict[str, Any] = field(default_factory=dict)  # its options (a cell file, a robot's address)
    judge: str | None = None  # None: the backend's own (a simulator's truth, a real cell's senses)

    @property
    def cell_choice(self) -> CellChoice:
        return CellChoice(self.cell, tuple(sorted(self.cell_options.items())), self.judge)

    @property
    def label(self) -> str:
        """'bobyqa', 'rl+bobyqa' for a warm start, 'parts+bobyqa' with per-action warm starts."""
        return "+".join((["parts"] if self.action_warm_starts else []) + [p.optimizer for p in self.phases])

    @property
    def model_refs(self) -> list[str]:
        """What its phases and warm starts propose with: trained models' directories, or what a lookup reads
        (its recordings and settings), as the optimizer names them."""
        phases = [*self.phases, *self.action_warm_starts.values()]
        return sorted({ref for p in phases if "model" in p.options
                       for ref in model_files(p.optimizer, p.options["model"])})

    def load(self) -> TaskDefinition:
        return load_task(self.task, self.overrides)

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "RunSpec":
        fields_ = {k: data[k] for k in cls.__dataclass_fields__ if k in data}
        if fields_.get("batch") is None and int(data.get("parallel", 1)) > 1:  # older logs planned by workers
            fields_["batch"] = int(data["parallel"])
        fields_["phases"] = [Phase.from_dict(p) for p in data.get("phases", [])]
        fields_["action_warm_starts"] = {k: Phase.from_dict(p) for k, p in data.get("action_warm_starts", {}).items()}
        return cls(**fields_)


@dataclass
class Record:
    """One execution of the run, as logged."""

    index: int  # 1-based execution number
    action: str | None  # the action being tuned (None: joint)
    params: dict[str, float]
    trial: Trial  # judged on the action being tuned (a pick stage is told it as_seen_by its goal)
    task: Trial  # judged on the whole task
    optimizer: str = ""  # the phase's optimizer that proposed it
    clipped: list[str] = field(default_factory=list)  # parameters its proposal had outside the bounds
    elapsed_s: float = 0.0  # wall time since the run started when its result came back

    def as_entry(self) -> dict[str, Any]:
        return {"i": self.index, "action": self.action, "params": self.params, "optimizer": self.optimizer,
                "clipped": self.clipped, "elapsed_s": round(self.elapsed_s, 4), "trial": self.trial.as_dict(),
                "task": self.task.as_dict()}

    @classmethod
    def from_entry(cls, e: dict[str, Any]) -> "Record":
        return cls(e["i"], e["action"], e["params"], Trial.from_dict(e["trial"]), Trial.from_dict(e["task"]),
                   e.get("optimizer", ""), list(e.get("clipped", [])), float(e.get("elapsed_s", 0.0)))


@dataclass
class RunSummary:
    optimizer: str
    seed: int
    success: bool
    executions: int
    executions_to_success: int | None
    executions_to_centering: int | None
    wall_time_to_success_s: float | None
    best_reward: float
    best_params: dict[str, float]
    scenario: dict[str, Any]
    wall_time_s: float
    records: list[Record] = field(repr=False, default_factory=list)
    robot_time_to_success_s: float | None = None  # seconds of robot motion up to the first success
    cycle_time_s: float | None = None  # the robot time of one execution of the answer (its best record)

    def as_dict(self) -> dict[str, Any]:
        data = asdict(self)
        data.pop("records")
        return data


def best_record(records: list[Record]) -> Record | None:
    """The run's answer: its best success, else its best reward (a success outranks any reward)."""
    return max(records, key=lambda r: (r.task.success, r.task.reward)) if records else None


def summarize(spec: RunSpec, records: list[Record], wall_time: float) -> RunSummary:
    first = lambda flag: next((r.index for r in records if getattr(r.task, flag)), None)  # noqa: E731
    best = best_record(records)
    return RunSummary(
        optimizer=spec.label, seed=spec.seed, success=first("success") is not None,
        executions=len(records), executions_to_success=first("success"),
        executions_to_centering=first("centered"),
        wall_time_to_success_s=next((r.elapsed_s for r in records if r.task.success), None),
        best_reward=best.task.reward if best else float("nan"),
        best_params=best.params if best else {}, scenario=spec.scenario, wall_time_s=wall_time,
        records=records, robot_time_to_success_s=robot_time_to(records, "success"),
        cycle_time_s=round(best.task.robot_time_s, 4) if best else None,
    )


def robot_time_to(records: list[Record], flag: str) -> float | None:
    """Seconds of robot motion over the executions up to the first with `flag` (None: never)."""
    total = 0.0
    for record in records:
        total += record.task.robot_time_s
        if getattr(record.task, flag):
            return round(total, 4)
    return None


Progress = Callable[[Record, list[Record]], None]


class Optimization:
    """Runs one RunSpec with an evaluator, logging to `log` (optional) and reporting `progress`."""

    def __init__(self, spec: RunSpec, evaluator: Evaluator, log: RunLog | None = None,
                 progress: Progress | None = None, task: TaskDefinition | None = None):
        self.spec = spec
        self.task = task or spec.load()
        if spec.task_hash is None:
            spec.task_hash = self.task.content_hash
        self.evaluator = evaluator
        self.log = log
        self.progress = progress
        # the task file's optimizer options, resolved into the spec so the run log records what ran
        defaults = self.task.spec.optimizers
        spec.phases = [replace(p, options={**defaults.get(p.optimizer, {}), **p.options}) for p in spec.phases]
        self.scenario = Scenario.from_dict(spec.scenario)
        self.records: list[Record] = []
        self._replay: list[Record] = []

    # ------------------------------------------------------------------ entry points

    def run(self) -> RunSummary:
        start = self._started = time.perf_counter()
        if self.log is not None and not self.log.exists():
            self.log.create(self.spec.as_dict())
        params = self.scenario.programmed_parameters(self.task.space)
        for phase in self.spec.phases:
            limit = None if phase.executions is None else len(self.records) + phase.executions
            self._run_phase(phase, params, limit)
            if self._finished():
                break
        return summarize(self.spec, self.records, time.perf_counter() - start)

    def resume(self) -> RunSummary:
        """Continue the logged run: logged executions are replayed, not redone."""
        if self.spec.task_hash != self.task.content_hash:
            raise TaskTuneError(f"cannot resume {self.log.path}: the task {self.spec.task} changed since the run "
                                "started (its content hash differs)")
        _, entries = self.log.read()
        try:
            self._replay = [Record.from_entry(e) for e in entries]
        except (KeyError, TypeError, ValueError) as exc:
            raise TaskTuneError(f"{self.log.path}: an execution line is incomplete ({exc.__class__.__name__}: {exc})"
                                ) from None
        return self.run()

    # ------------------------------------------------------------------ the loop

    def _run_phase(self, phase: Phase, params: dict[str, float], limit: int | None) -> None:
        if phase.mode == "joint":
            self._tune(self.task.space.names, params, None, "success", phase, limit)
            return
        for index in range(len(self.task.spec.actions)):
            if phase.mode == "actions":
                names = referenced_parameters(self.task.spec, index)
                stages = [StageSpec(parameters=names, goal="success")] if names else []
            else:
                stages = action_stages(self.task.spec, index)
            warm = self.spec.action_warm_starts.get(self.task.spec.actions[index].name)
            for k, stage in enumerate(stages):
                if warm is not None and k == len(stages) - 1:  # the action's own model proposes first
                    warm_limit = len(self.records) + (warm.executions or 0)
                    if self._tune(stage.parameters, params, index, stage.goal, warm, min(warm_limit, limit or warm_limit)):
                        continue
                if not self._tune(stage.parameters, params, index, stage.goal, phase, limit):
                    return  # a stage that never reached its goal: the later ones cannot

    def _is_last(self, action: int | None) -> bool:
        """Whether tuning `action` (None: the whole task) decides the task's own success."""
        return action is None or action == len(self.task.spec.actions) - 1

    def _keeps_going(self, goal: str, action: int | None) -> bool:
        """With --until budget, the task's own success does not end the search (an earlier action's
        or a stage's goal still does: the next one is tuned from there)."""
        return self.spec.until == "budget" and goal == "success" and self._is_last(action)

    def _reached(self, goal: str, action: int | None, judged: Trial, task: Trial) -> bool:
        return goal_reached(goal, judged, task, self._is_last(action))

    def _elapsed(self) -> float:
        """Wall time of the run so far, earlier sessions of a resumed run included."""
        before = self._replay[-1].elapsed_s if self._replay else 0.0
        return before + time.perf_counter() - self._started

    def _finished(self, limit: int | None = None) -> bool:
        spec = self.spec
        if len(self.records) >= min(spec.budget, limit or spec.budget):
            return True
        return spec.until == "success" and any(r.task.success for r in self.records)

    def _tune(self, names, params: dict[str, float], action: int | None, goal: str, phase: Phase,
              limit: int | None) -> bool:
        """Tune `names` in place in `params` until `goal` holds for the judged action (or task),
        or until `limit` executions in all."""
        if self._finished(limit):
            return False
        space = self.task.space.subspace(names)
        start = space.to_vector(params)
        seed = self.spec.seed + (action or 0) + 100 * len(self.records)
        optimizer = make_optimizer(phase.optimizer, space, start, seed, self.spec.batch, **phase.options)
        optimizer.for_task(self.task)
        if action is not None:
            horizontal = horizontal_offsets(self.task.spec, action)
            optimizer.horizontal = np.array([n in horizontal for n in names], dtype=bool)
        batch = ask_size(optimizer, planned_batch(optimizer, self.spec.batch), getattr(self.evaluator, "workers", 1))
        action_name = None if action is None else self.task.spec.actions[action].name
        # a quadratic model's stage (a place stage: the pick is tuned before it) is told the squared distance
        seen = partial(Trial.as_seen_by, goal=goal, quadratic=optimizer.fits_quadratic and phase.mode == "stages")
        last = self.records[-1] if self.records else None
        if last is not None and last.action == action_name and last.params == params:
            optimizer.tell(optimizer.ask(1), [seen(last.trial)])  # the stage starts where the last one ended
        try:
            return self._search(optimizer, space, params, batch, action, action_name, goal, limit, seen,
                                phase.patience)
        finally:
            optimizer.close()

    def _stalled(self, first: int, patience: int | None) -> bool:
        """Whether the last `patience` executions since `first` all failed to raise the best reward before them."""
        rewards = [r.trial.reward for r in self.records[first:]]
        return patience is not None and len(rewards) > patience and max(rewards[-patience:]) <= max(rewards[:-patience])

    def _search(self, optimizer, space, params, batch, action, action_name, goal, limit, seen, patience=None) -> bool:
        first = len(self.records)
        while not (self._finished(limit) or self._stalled(first, patience) or optimizer.exhausted):
            left = min(self.spec.budget, limit or self.spec.budget) - len(self.records)
            candidates = optimizer.ask(min(batch, left))
            clipped = optimizer.last_clipped
            errors = self.scenario.localization(self.task)
            # tuning action k executes actions 1 to k only: the later ones cannot change its outcome
            jobs = [({**params, **space.to_dict(c)}, errors, None, action) for c in candidates]
            outcomes = []
            forces = getattr(optimizer, "uses_forces", False)
            with closing(self._evaluate(jobs, action, action_name, forces)) as run:
                for outcome in run:
                    outcomes.append(outcome)
                    # proposals that do not depend on results are asked ahead; the first to reach the
                    # goal ends the run exactly where a one-at-a-time run would end
                    if (optimizer.feedback_free and self._reached(goal, action, *outcome)
                            and not self._keeps_going(goal, action)):
                        break
            candidates, jobs, clipped = candidates[:len(outcomes)], jobs[:len(outcomes)], clipped[:len(outcomes)]
            optimizer.tell(candidates, [seen(judged) for judged, _ in outcomes])
            now = self._elapsed()  # a logged execution keeps the time it had when it was first run
            elapsed = [self._replay[k].elapsed_s if k < len(self._replay) else now
                       for k in range(len(self.records), len(self.records) + len(jobs))]
            new = [Record(len(self.records) + i + 1, action_name, job[0], judged, task, optimizer.name, names, at)
                   for i, (job, (judged, task), names, at) in enumerate(zip(jobs, outcomes, clipped, elapsed))]
            for record in new:
                self.records.append(record)
                if self.progress is not None:
                    self.progress(record, self.records)
            fresh = [r.as_entry() for r in new if r.index > len(self._replay)]
            if self.log is not None and fresh:
                self.log.append(fresh)
            reached = [self._reached(goal, action, judged, task) for judged, task in outcomes]
            if any(reached) and not self._keeps_going(goal, action):
                params.update(space.to_dict(candidates[reached.index(True)]))
                return True
        params.update(space.to_dict(optimizer.best[0]))
        return False

    def _evaluate(self, jobs, action: int | None, action_name: str | None, forces: bool = False):
        """(judged, whole-task) trials in order; logged executions come from the log, verified to be the same."""
        done = len(self.records)
        logged = self._replay[done: done + len(jobs)]
        for record, (params, *_) in zip(logged, jobs):
            if record.action != action_name or any(abs(record.params[k] - v) > 1e-12 for k, v in params.items()):
                raise TaskTuneError(
                    f"cannot resume: execution {record.index} in the log is not what {self.spec.label} "
                    f"with seed {self.spec.seed} proposes (was the log edited?)")
        yield from ((r.trial, r.task) for r in logged)
        if len(logged) < len(jobs):
            with closing(stream(self.evaluator, jobs[len(logged):])) as evaluations:
                for e in evaluations:
                    judged = e.judged(action)
                    if forces:  # the optimizer reads the wrench histories: they go into its trials (and the log)
                        judged = replace(judged, forces=e.phases)
                    yield judged, e.task
