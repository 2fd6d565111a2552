"""Executor(task).execute(params, vision_error) -> ExecutionResult: the one operation everything builds on."""

from __future__ import annotations

import itertools
import time
from typing import Mapping

import numpy as np
import py_trees
from py_trees.common import Status

from ..cell import registry
from ..cell.registry import DEFAULT, CellChoice, open_cell
from ..errors import ParameterError
from ..judge.observable import ObservedView
from ..judge.state import JUDGES
from ..judge.truth import judge_action
from ..spec.loader import TaskDefinition
from ..spec.scenario import VisionError, localization
from .context import ExecutionContext, ForceRecorder
from .result import ExecutionResult
from .skills import CONTEXT
from .tree import build_tree

_namespaces = itertools.count()


def _judge_of(senses_truth: bool) -> str:
    return "truth" if senses_truth else "observable"


def default_judge(cell_name: str) -> str:
    """A simulator's truth, a real cell's senses: as the backend declares (`senses_truth`), so a benchmark
    names its judge before it opens a cell."""
    return _judge_of(registry.senses_truth(cell_name))


def judge_kind(judge: str | None, cell) -> str:
    """The judge asked for (by default the backend's), checked against the cell: a real cell has no truth
    to read."""
    if judge is None:
        return _judge_of(cell.senses_truth)
    if judge not in JUDGES:
        raise ParameterError(f"--judge: expected one of {', '.join(JUDGES)}, got '{judge}'")
    if judge == "truth" and not cell.senses_truth:
        raise ParameterError(f"--judge truth: the {cell.name} cell senses no ground truth (use --judge observable)")
    return judge


def ticking(root):
    """The behaviour the last tick reached, down the current children: py_trees' `tip()` stops above one
    that raised in its first tick (its status still INVALID), which named the task instead of the skill."""
    node = root
    while getattr(node, "current_child", None) is not None:
        node = node.current_child
    return node


class Executor:
    """Executes one task, again and again, in its own cell (by default PyBullet's).

    Every execution starts from a scene built anew, so its result depends only on the parameters and
    the scenario, never on what was executed before. `visual`: every execution can be pictured (an
    environment's rgb_array rendering of its last step); a camera passed to `execute` gets it anyway.
    """

    def __init__(self, task: TaskDefinition, gui: bool = False, visual: bool = False,
                 cell: str | CellChoice = DEFAULT, judge: str | None = None):
        self.task = task
        choice = CellChoice.of(cell, judge)
        self.cell = open_cell(choice.name, task.spec, gui=gui, visual=visual, **dict(choice.options))
        self.judge = judge_kind(choice.judge, self.cell)
        self.namespace = f"/tasktune/executor_{next(_namespaces)}"
        self.root = build_tree(task.spec, self.namespace)
        self.board = py_trees.blackboard.Client(name="executor", namespace=self.namespace)
        self.board.register_key(CONTEXT, access=py_trees.common.Access.WRITE)

    def parameters(self, params: Mapping[str, float] | None) -> dict[str, float]:
        """Defaults completed with the given values, which must be known and within bounds."""
        values = self.task.space.defaults
        values.update(self.task.space.check(params or {}, where="parameters"))
        return values

    def localization_errors(self, vision_error: VisionError) -> dict[str, np.ndarray]:
        """Per object, detected minus true position; a bare (x, y) is the task's vision object's."""
        checked = {}
        for name, error in localization(self.task, vision_error).items():
            if name not in self.task.spec.objects:
                raise ParameterError(f"vision error: unknown object '{name}' (known: {', '.join(self.task.spec.objects)})")
            error = np.asarray(error, dtype=float).reshape(-1)
            if error.shape != (2,) or not np.all(np.isfinite(error)):
                raise ParameterError(f"vision error of {name} must be two finite numbers, got {error.tolist()}")
            checked[name] = error
        return checked

    def execute(
        self, params: Mapping[str, float] | None = None, vision_error: VisionError = (0.0, 0.0),
        camera=None, displacement: Mapping[str, tuple[float, float]] | None = None, until_action: int | None = None,
    ) -> ExecutionResult:
        """One execution from the initial state. `vision_error`: detected minus true position, (x, y) for the
        task's vision object or per object; `displacement`: objects moved from their spec position;
        `until_action`: stop once that action (an index) has ended, the later ones not executed;
        `camera`: one camera or a list (a GIF and stills of the same execution)."""
        values = self.parameters(params)
        errors = self.localization_errors(vision_error)
        start = time.perf_counter()
        cell = self.cell
        if hasattr(cell, "rehearse"):  # a real cell plans every motion first: nothing moves out of its workspace
            self.rehearse(values, errors, until_action)
        cameras = list(camera) if isinstance(camera, (list, tuple)) else [camera] if camera is not None else []
        cell.reset(dict(displacement or {}), watched=bool(cameras))
        recorder = ForceRecorder(cell, self.task.spec.physics.force_sample_rate)
        ctx = ExecutionContext(cell, values, errors, recorder)
        if self.judge == "truth":
            ctx.view = cell.truth
        else:
            ctx.view, ctx.shadow = ObservedView(cell, self.task.spec, errors.get(self.task.vision_object)), cell.truth
        for each in cameras:
            cell.watch(each)
            ctx.observers.append(each)
        self.board.set(CONTEXT, ctx)
        try:
            self._run(ctx, until_action)
            robot_time = cell.time  # the motions' seconds, before released parts settle
            cell.settle()
        finally:
            recorder.detach()
            for each in cameras:
                cell.unwatch(each)
        return self._result(ctx, values, errors, recorder, start, robot_time)

    def rehearse(self, values: dict[str, float], errors: dict[str, np.ndarray], until_action: int | None = None) -> list[str]:
        """The execution planned on the cell's dry twin, nothing moved; the commands it would send. A target
        outside the workspace is refused here, before any motion."""
        cell = self.cell
        cell.rehearse(True)
        recorder = ForceRecorder(cell, self.task.spec.physics.force_sample_rate)
        try:
            cell.reset({})
            self.board.set(CONTEXT, ExecutionContext(cell, values, errors, recorder))
            self._run(self.board.get(CONTEXT), until_action)
            return list(cell.commands)
        finally:
            recorder.detach()
            cell.rehearse(False)

    def _run(self, ctx: ExecutionContext, until_action: int | None) -> None:
        """Tick the tree until it ends, the action `until_action` has ended, or the cell has a problem."""
        root, cell = self.root, self.cell
        while True:
            try:
                root.tick_once()
            except cell.errors as exc:  # the cell refused a command: a failed execution, not a crash
                ctx.fail(ticking(root).name, f"{getattr(cell, 'error_label', 'simulator error')}: {exc}")
                root.stop(Status.FAILURE)
                return
            if root.status != Status.RUNNING:
                return
            if until_action is not None and until_action + 1 < len(root.children) and \
                    root.children[until_action].status in (Status.SUCCESS, Status.FAILURE):
                root.stop(Status.INVALID)  # the later actions are not part of this execution
                return
            if (problem := cell.problem()) is not None:
                ctx.fail(ticking(root).name, problem)
                root.stop(Status.FAILURE)
                return

    def _result(self, ctx, values, errors, recorder, start, robot_time: float) -> ExecutionResult:
        spec, cell = self.task.spec, self.cell
        if ctx.view is not cell.truth:
            ctx.view.finish(ctx.actions)
        outcomes = [judge_action(ctx.view, a, ctx.actions.get(a.name), spec.reward) for a in spec.actions]
        truth = None
        if ctx.shadow is not None:
            records = ctx.shadow_records()
            truth = [judge_action(ctx.shadow, a, records.get(a.name), spec.reward) for a in spec.actions]
        return ExecutionResult(
            params=values, vision_error=tuple(errors.get(self.task.vision_object, np.zeros(2)).tolist()),
            vision_errors={k: v.tolist() for k, v in errors.items()}, actions=outcomes, failure=ctx.failure,
            object_poses=ctx.view.final_poses(), forces=recorder.histories, judge=self.judge, truth_actions=truth,
            force_sample_rate=spec.physics.force_sample_rate, phases=self.phase_histories(recorder),
            sim_steps=cell.steps, sim_time_s=cell.time, wall_time_s=time.perf_counter() - start, robot_time_s=robot_time,
        )

    def phase_histories(self, recorder: ForceRecorder) -> dict[str, tuple[np.ndarray, float]]:
        """The task file's force phases: (length x 6 wrench, duration) each."""
        forces = self.task.spec.forces
        return {name: recorder.phase(skills, forces.length) for name, skills in forces.phases.items()}

    def close(self) -> None:
        self.board.unset(CONTEXT)
        self.cell.close()

    def __enter__(self) -> "Executor":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
