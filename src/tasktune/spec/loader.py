"""Read a task file (built-in name or path), apply `--set` overrides, validate, cross-check."""

from __future__ import annotations

import copy
import hashlib
from dataclasses import dataclass
from functools import cached_property
from importlib import resources
from pathlib import Path
from typing import Any, Iterable

import yaml
from pydantic import ValidationError

from ..errors import TaskFileError
from .params import Parameter, ParameterSpace, outside_bounds
from .schema import (GripperSpec, Hole, MoveToSpec, SearchSpec, StageSpec, TaskSpec, fit_clearance, has_cavity,
                     object_half_width)


def builtin_tasks() -> list[str]:
    return sorted(p.name[: -len(".yaml")] for p in resources.files("tasktune.tasks").iterdir() if p.name.endswith(".yaml"))


@dataclass(frozen=True)
class TaskDefinition:
    """A validated task: its spec, where it came from, and its parameter space."""

    spec: TaskSpec
    source: str
    space: ParameterSpace

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def vision_object(self) -> str | None:
        """The object a bare vision error (X,Y) applies to: the scenario's, else the first action's."""
        return self.spec.scenario.vision_object or next((a.object for a in self.spec.actions if a.object), None)

    @cached_property
    def content_hash(self) -> str:
        """SHA-256 of the task as it executes: the validated spec with overrides applied; comments,
        layout, fields left at their defaults (so a new schema option does not invalidate old runs)
        and what does not change an execution (description, camera, force recordings) do not count.
        Run logs and benchmark rows carry it (with the optimizers' options, which decide a run); a
        resume against another task is refused."""
        return self._hash({"description", "camera", "forces"})

    @cached_property
    def execution_hash(self) -> str:
        """The same without the optimizers' options: what one execution does. Recordings carry it, so
        retuning how a task is optimized does not invalidate its force recordings and models."""
        return self._hash({"description", "camera", "forces", "optimizers"})

    def _hash(self, ignored: set[str]) -> str:
        executed = self.spec.model_dump_json(exclude_defaults=True, exclude=ignored)
        return hashlib.sha256(executed.encode()).hexdigest()


def load_task(task: str | Path, overrides: Iterable[str] = ()) -> TaskDefinition:
    """Load TASK (a built-in name or a path) with FIELD=VALUE overrides applied."""
    source, raw = _read(task)
    raw = apply_overrides(raw, overrides, source)
    return task_from_dict(raw, source)


def task_from_dict(raw: dict[str, Any], source: str = "<task>") -> TaskDefinition:
    try:
        spec = TaskSpec.model_validate(raw)
    except ValidationError as exc:
        raise _first_error(exc, source) from None
    _cross_check(spec, source)
    space = ParameterSpace(
        [Parameter(n, p.default, p.low, p.high, p.delta_max) for n, p in spec.parameters.items()]
    )
    return TaskDefinition(spec, source, space)


def _read(task: str | Path) -> tuple[str, dict[str, Any]]:
    path = Path(task)
    if not path.suffix and str(task) in builtin_tasks():
        text = resources.files("tasktune.tasks").joinpath(f"{task}.yaml").read_text()
        source = f"{task}.yaml"
    elif path.is_file():
        text, source = path.read_text(), str(path)
    else:
        known = ", ".join(builtin_tasks())
        raise TaskFileError(str(task), None, f"no such task file or built-in task (built-in: {known})")
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark else None
        problem = " ".join(str(getattr(exc, "problem", None) or exc).split())  # one line, whatever YAML says
        raise TaskFileError(source, where, f"malformed YAML ({problem})") from None
    if not isinstance(raw, dict):
        raise TaskFileError(source, None, "a task file must be a mapping of fields")
    return source, raw


def apply_overrides(raw: dict[str, Any], overrides: Iterable[str], source: str) -> dict[str, Any]:
    """FIELD=VALUE: a parameter name sets that parameter's value, a dotted path sets a field."""
    raw = copy.deepcopy(raw)
    params = raw.get("parameters") or {}
    for item in overrides:
        field, sep, text = item.partition("=")
        field = field.strip()
        if not sep or not field:
            raise TaskFileError("--set", item, "expected FIELD=VALUE")
        try:
            value = yaml.safe_load(text) if text.strip() else None
        except yaml.YAMLError:
            raise TaskFileError("--set", field, f"'{text}' is not a value (YAML)") from None
        if field in params:
            _set_parameter_value(params[field], field, value)
        else:
            _set_field(raw, field, value, source)
    return raw


def _set_parameter_value(param: dict[str, Any], name: str, value: Any) -> None:
    if isinstance(value, str):  # YAML 1.1 reads 1e-3 (no dot) as a string
        try:
            value = float(value)
        except ValueError:
            pass
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        raise TaskFileError("--set", name, f"expected a number, got {value!r}")
    low, high = param.get("low"), param.get("high")
    if isinstance(low, (int, float)) and isinstance(high, (int, float)):
        if (problem := outside_bounds(float(value), low, high)) is not None:
            raise TaskFileError("--set", name, problem)
    param["default"] = float(value)


def _set_field(raw: dict[str, Any], field: str, value: Any, source: str) -> None:
    node: Any = raw
    keys = field.split(".")
    for depth, key in enumerate(keys[:-1]):
        if isinstance(node, list) and key.isdigit() and int(key) < len(node):
            node = node[int(key)]
        elif isinstance(node, dict) and key in node:
            node = node[key]
        elif isinstance(node, dict) and (key in _NESTED_DEFAULTS and depth == 0
                                         or key in _ACTION_DEFAULTS and depth == 2 and keys[0] == "actions"):
            node = node.setdefault(key, {})
        else:
            raise TaskFileError("--set", field, f"unknown field (no '{key}' in {source})")
    last = keys[-1]
    if isinstance(node, list):
        if not (last.isdigit() and int(last) < len(node)):
            raise TaskFileError("--set", field, f"unknown field (no index '{last}' in {source})")
        node[int(last)] = value
    elif isinstance(node, dict):
        node[last] = value  # an unknown key is reported by validation (extra fields are forbidden)
    else:
        raise TaskFileError("--set", field, "is not a field that holds other fields")


_NESTED_DEFAULTS = {"physics", "scenario", "camera"}  # top-level fields a task file may leave out
_ACTION_DEFAULTS = {"success"}  # an action's (actions.0.success.pick_tolerance)


def _first_error(exc: ValidationError, source: str) -> TaskFileError:
    errors = exc.errors()
    first = errors[0]
    loc = ".".join(str(p) for i, p in enumerate(first["loc"]) if not _is_union_tag(first["loc"], i))
    message = first["msg"]
    if first["type"] == "extra_forbidden":
        message = "unknown field"
    more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
    return TaskFileError(source, loc or None, message + more)


def _is_union_tag(loc: tuple, i: int) -> bool:
    """pydantic puts the discriminator value in the location of a union member: objects.peg.cylinder.radius."""
    return i >= 2 and loc[i - 2] in ("objects", "skills") and loc[i] in _UNION_TAGS


_UNION_TAGS = {"cylinder", "box", "cone", "sphere", "prism", "container", "hole", "move_to", "gripper", "tactile",
               "search"}


def _cross_check(spec: TaskSpec, source: str) -> None:
    """References between sections must resolve; an object must fit the hole it goes into."""
    objects, params = spec.objects, spec.parameters
    for a, action in enumerate(spec.actions):
        for role in ("object", "target"):
            name = getattr(action, role)
            if name is not None and name not in objects:
                raise TaskFileError(source, f"actions.{a}.{role}", f"unknown object '{name}'")
        if action.object is not None and isinstance(objects[action.object], Hole):
            raise TaskFileError(source, f"actions.{a}.object", f"'{action.object}' is a fixed hole, it cannot be picked")
        if action.target is not None:
            target = objects[action.target]
            cavity_owner = target if action.fit == "into" else objects.get(action.object)
            if action.target == action.object:
                raise TaskFileError(source, f"actions.{a}.target", "an object cannot go into itself")
            if not has_cavity(target) and action.fit == "into":
                raise TaskFileError(source, f"actions.{a}.target", f"'{action.target}' has no cavity")
            if action.object is not None and cavity_owner is not None and not has_cavity(cavity_owner):
                raise TaskFileError(source, f"actions.{a}.object", f"'{action.object}' has no cavity to fit over "
                                    f"'{action.target}'")
            if action.object is not None and cavity_owner is not None:
                obj = objects[action.object]
                if fit_clearance(obj, target, action.fit) <= 0:
                    inner, outer = (action.object, action.target) if action.fit == "into" else (action.target,
                                                                                               action.object)
                    hole = isinstance(objects[outer], Hole)
                    size = objects[outer].radius if hole else objects[outer].cavity_width
                    raise TaskFileError(
                        source, f"objects.{outer}.{'radius' if hole else 'cavity_width'}",
                        f"{size:g} leaves no clearance for '{inner}' (half-width {object_half_width(objects[inner]):g})",
                    )
        for name in action.parameters or []:
            if name not in params:
                raise TaskFileError(source, f"actions.{a}.parameters", f"unknown parameter '{name}'")
        for st, stage in enumerate(action.stages or []):
            for name in stage.parameters:
                if name not in params:
                    raise TaskFileError(source, f"actions.{a}.stages.{st}.parameters", f"unknown parameter '{name}'")
        for s, skill in enumerate(action.skills):
            where = f"actions.{a}.skills.{s}"
            if isinstance(skill, MoveToSpec) and skill.frame not in ("world", "tcp") and skill.frame not in objects:
                raise TaskFileError(source, f"{where}.frame", f"unknown frame '{skill.frame}'")
            if isinstance(skill, SearchSpec) and skill.frame is not None and skill.frame not in objects:
                raise TaskFileError(source, f"{where}.frame", f"unknown frame '{skill.frame}'")
            check = getattr(skill, "depth_check", None)
            if check is not None and check.frame not in objects:
                raise TaskFileError(source, f"{where}.depth_check.frame", f"unknown frame '{check.frame}'")
            for field, values in _value_fields(skill):
                for v in values:
                    if isinstance(v, str) and v not in params:
                        raise TaskFileError(source, f"{where}.{field}", f"unknown parameter '{v}'")
    _check_forces(spec, source)
    for name in spec.scenario.vision_objects or []:
        if name not in objects:
            raise TaskFileError(source, "scenario.vision_objects", f"unknown object '{name}'")
    vision = spec.scenario.vision_object
    if vision is not None and vision not in objects:
        raise TaskFileError(source, "scenario.vision_object", f"unknown object '{vision}'")
    for name in spec.scenario.programming_error:
        if name not in params:
            raise TaskFileError(source, "scenario.programming_error", f"unknown parameter '{name}'")


def _check_forces(spec: TaskSpec, source: str) -> None:
    """Phases name skills of one action; recordings name phases, parameters and objects that exist."""
    forces = spec.forces
    skill_action = {skill: a.name for a in spec.actions for skill in a.skill_names()}
    for phase, skills in forces.phases.items():
        for skill in skills:
            if skill not in skill_action:
                raise TaskFileError(source, f"forces.phases.{phase}", f"unknown skill '{skill}'")
        if len({skill_action[s] for s in skills}) > 1:
            raise TaskFileError(source, f"forces.phases.{phase}", "a phase's skills must belong to one action")
    actions = [a.name for a in spec.actions]
    for name, recording in forces.recordings.items():
        where = f"forces.recordings.{name}"
        if recording.action is not None and recording.action not in actions:
            raise TaskFileError(source, f"{where}.action", f"unknown action '{recording.action}'")
        for phase in recording.phases:
            if phase not in forces.phases:
                raise TaskFileError(source, f"{where}.phases", f"unknown phase '{phase}'")
        for i, axis in enumerate(recording.axes):
            if axis.parameter not in spec.parameters:
                raise TaskFileError(source, f"{where}.axes.{i}.parameter", f"unknown parameter '{axis.parameter}'")
            if axis.object is not None and axis.object not in spec.objects:
                raise TaskFileError(source, f"{where}.axes.{i}.object", f"unknown object '{axis.object}'")
        if len({a.parameter for a in recording.axes}) < len(recording.axes):
            raise TaskFileError(source, f"{where}.axes", "a parameter is varied twice")
        for obj in recording.errors or []:
            if obj not in spec.objects:
                raise TaskFileError(source, f"{where}.errors", f"unknown object '{obj}'")


def _value_fields(skill) -> list[tuple[str, tuple]]:
    """The arguments of a skill that may name a parameter instead of giving a number."""
    if isinstance(skill, MoveToSpec):
        return [("offset", skill.offset), ("rotation", skill.rotation)]
    if isinstance(skill, SearchSpec):
        return [(name, (getattr(skill, name),)) for name in ("pitch", "max_radius", "speed", "force", "found_depth")]
    return []


def action_stages(spec: TaskSpec, action_index: int) -> list[StageSpec]:
    """How an action is tuned piece by piece: declared stages, or pick then place. The pick stage goes
    on until the part is held as its fit allows ("aligned"): pads that close off-centre across a flat-sided
    part turn it in the hand, and past 2.3 degrees (a square with 1 mm a side) no place offset can seat
    it; so "aligned" is a pick within the fit's clearance of the part's axis across the pads (along them
    an offset turns nothing: the part is held off-centre, which the place stage corrects), the part
    turned by no more than keeps half the clearance (1.2 degrees), and the pick stage is told how far
    off it closed (rewards.grasp_reward). For a round part "aligned" is "grasped" (the paper's pick goal,
    eq. 6)."""
    action = spec.actions[action_index]
    if action.stages is not None:
        return list(action.stages)
    names = referenced_parameters(spec, action_index)
    pick: list[str] = []
    for skill in action.skills:
        if isinstance(skill, GripperSpec) and skill.command == "close":
            break
        for _, values in _value_fields(skill):
            pick += [v for v in values if isinstance(v, str) and v in names and v not in pick]
    else:
        pick = []  # no grasp in this action: one stage
    place = [n for n in names if n not in pick]
    if not pick or not place or action.object is None:
        return [StageSpec(parameters=names, goal="success")] if names else []
    return [StageSpec(parameters=pick, goal="aligned"), StageSpec(parameters=place, goal="success")]


def horizontal_offsets(spec: TaskSpec, action_index: int) -> set[str]:
    """The parameters that move the gripper or the part horizontally one-for-one: the x and y offsets of
    the action's moves to its part or its target (upright frames on the table). A pick or place reward
    that is a squared horizontal distance is then a paraboloid of known curvature in them."""
    action = spec.actions[action_index]
    frames = {action.object, action.target} - {None}
    return {v for skill in action.skills if isinstance(skill, MoveToSpec) and skill.frame in frames
            for v in skill.offset[:2] if isinstance(v, str)}


def referenced_parameters(spec: TaskSpec, action_index: int) -> list[str]:
    """The parameters an action tunes: its explicit list or those its skills reference."""
    action = spec.actions[action_index]
    if action.parameters is not None:
        return list(action.parameters)
    names: list[str] = []
    for skill in action.skills:
        for _, values in _value_fields(skill):
            names += [v for v in values if isinstance(v, str) and v not in names]
    return names
