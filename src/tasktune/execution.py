"""Executor(task).execute(params, vision_error) -> ExecutionResult: the one operation everything builds on."""

from __future__ import annotations

import time
from typing import Mapping, Union

import numpy as np
from py_trees.common import Status

from .errors import ParameterError
from .result import ExecutionResult
from .sim.bullet import pb
from .sim.cell import Cell
from .spec.loader import TaskDefinition
from .task.context import ExecutionContext, ForceRecorder
from .task.outcome import judge_action
from .task.tree import bind, build_tree


VisionError = Union[tuple[float, float], Mapping[str, tuple[float, float]]]


class Executor:
    """Executes one task, again and again, in its own simulated cell.

    Every execution starts from a world built anew, so its result depends only on the parameters and
    the scenario, never on what was executed before. `visual`: every execution can be pictured (an
    environment's rgb_array rendering of its last step); a camera passed to `execute` gets it anyway.
    """

    def __init__(self, task: TaskDefinition, gui: bool = False, visual: bool = False):
        self.task = task
        self.cell = Cell(task.spec, gui=gui, visual=visual)
        self.root = build_tree(task.spec)

    def parameters(self, params: Mapping[str, float] | None) -> dict[str, float]:
        """Defaults completed with the given values, which must be known and within bounds."""
        values = self.task.space.defaults
        values.update(self.task.space.check(params or {}, where="parameters"))
        return values

    def localization_errors(self, vision_error: VisionError) -> dict[str, np.ndarray]:
        """Per object, detected minus true position; a bare (x, y) is the task's vision object's."""
        errors = vision_error if isinstance(vision_error, Mapping) else {self.task.vision_object: vision_error}
        checked = {}
        for name, error in errors.items():
            if name not in self.cell.objects:
                raise ParameterError(f"vision error: unknown object '{name}' (known: {', '.join(self.cell.objects)})")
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
        cell, physics = self.cell, self.task.spec.physics
        cameras = list(camera) if isinstance(camera, (list, tuple)) else [camera] if camera is not None else []
        cell.reset(dict(displacement or {}), watched=bool(cameras))
        recorder = ForceRecorder(cell, physics.force_sample_rate)
        ctx = ExecutionContext(cell, values, errors, recorder)
        for each in cameras:
            each.attach(cell)
            ctx.observers.append(each)
        try:
            bind(self.root, ctx)
            max_steps = int(physics.max_sim_time / physics.time_step)
            while True:
                try:
                    self.root.tick_once()
                except pb.error as exc:  # the engine refused a command: a failed execution, not a crash
                    ctx.fail(self.root.tip().name, f"simulator error: {exc}")
                    self.root.stop(Status.FAILURE)
                    break
                if self.root.status != Status.RUNNING:
                    break
                if until_action is not None and until_action + 1 < len(self.root.children) and \
                        self.root.children[until_action].status in (Status.SUCCESS, Status.FAILURE):
                    self.root.stop(Status.INVALID)  # the later actions are not part of this execution
                    break
                problem = cell.divergence() or (cell.world.steps > max_steps and
                                                f"timeout after {physics.max_sim_time:g} s of simulated time")
                if problem:
                    ctx.fail(self.root.tip().name, problem)
                    self.root.stop(Status.FAILURE)
                    break
            if cell.divergence() is None:
                for _ in range(round(physics.settle_time / physics.time_step)):  # released objects come to rest
                    cell.world.step()
        finally:
            recorder.detach()
            for each in cameras:
                each.detach(cell)
        outcomes = [judge_action(cell, a, ctx.actions.get(a.name), self.task.spec.reward) for a in self.task.spec.actions]
        poses = {}
        for name, obj in cell.objects.items():
            if not obj.fixed:
                pos, orn = cell.base_pose(name)
                poses[name] = {"position": _rounded(pos), "orientation": _rounded(orn)}
        return ExecutionResult(
            params=values, vision_error=tuple(errors.get(self.task.vision_object, np.zeros(2)).tolist()),
            vision_errors={k: v.tolist() for k, v in errors.items()}, actions=outcomes, failure=ctx.failure, object_poses=poses,
            forces=recorder.histories, force_sample_rate=physics.force_sample_rate,
            phases=self.phase_histories(recorder),
            sim_steps=cell.world.steps, sim_time_s=cell.world.time, wall_time_s=time.perf_counter() - start,
        )

    def phase_histories(self, recorder: ForceRecorder) -> dict[str, tuple[np.ndarray, float]]:
        """The task file's force phases: (length x 6 wrench, duration) each."""
        forces = self.task.spec.forces
        return {name: recorder.phase(skills, forces.length) for name, skills in forces.phases.items()}

    def close(self) -> None:
        self.cell.close()

    def __enter__(self) -> "Executor":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _rounded(values) -> list[float | None]:
    """JSON-ready coordinates; a diverged simulation's non-finite ones become None."""
    return [round(float(v), 6) if np.isfinite(v) else None for v in values]
