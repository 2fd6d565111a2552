"""Scenarios: a vision-system error (detected pose = true pose + error) and a programming error
(the programmed parameters = the nominal ones + an offset), drawn by this module for every consumer
(the CLI, the optimizer benchmark, the RL environments, the calibration, the soak)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Sequence, Union

import numpy as np

from .loader import TaskDefinition
from .params import ParameterSpace
from .schema import ScenarioSpec


@dataclass(frozen=True)
class Scenario:
    vision_error: tuple[float, float] = (0.0, 0.0)  # the task's vision object's
    programming_error: dict[str, float] = field(default_factory=dict)
    other_errors: dict[str, tuple[float, float]] = field(default_factory=dict)  # further objects' own

    def localization(self, task: TaskDefinition) -> dict[str, tuple[float, float]]:
        """Every object's localization error (detected minus true position)."""
        main = {} if task.vision_object is None else {task.vision_object: tuple(self.vision_error)}
        return {**main, **{k: tuple(v) for k, v in self.other_errors.items()}}

    def programmed_vector(self, space: ParameterSpace, nominal: Sequence[float] | None = None) -> np.ndarray:
        """What the operator programmed: the nominal values (default: the space's defaults) plus the
        programming error, kept within bounds."""
        values = space.to_vector(space.defaults) if nominal is None else np.asarray(nominal, dtype=float).copy()
        for i, name in enumerate(space.names):
            values[i] += self.programming_error.get(name, 0.0)
        return space.clip(values)[0]

    def programmed_parameters(self, space: ParameterSpace) -> dict[str, float]:
        return space.to_dict(self.programmed_vector(space))

    def as_dict(self) -> dict:
        data = {"vision_error": list(self.vision_error), "programming_error": dict(self.programming_error)}
        if self.other_errors:
            data["other_errors"] = {k: list(v) for k, v in self.other_errors.items()}
        return data

    @classmethod
    def from_dict(cls, data: dict) -> "Scenario":
        return cls(tuple(data.get("vision_error", (0.0, 0.0))), dict(data.get("programming_error", {})),
                   {k: tuple(v) for k, v in data.get("other_errors", {}).items()})


def draw_errors(names, limit: float, rng: np.random.Generator) -> dict:
    """A localization error within +-limit per horizontal axis for each object, in order (two draws each)."""
    return {name: rng.uniform(-limit, limit, size=2) for name in names}


def draw_programming(space: ParameterSpace, spec: ScenarioSpec, rng: np.random.Generator) -> dict[str, float]:
    """A programming error within +-spec.programming_error[name] (default: its delta_max) per parameter."""
    limits = np.array([spec.programming_error.get(p.name, p.delta_max) for p in space])
    return {p.name: float(d) for p, d in zip(space, rng.uniform(-1, 1, space.dim) * limits)}


def sample_scenario(space: ParameterSpace, spec: ScenarioSpec, rng: np.random.Generator,
                    vision: bool = True, vision_object: str | None = None) -> Scenario:
    """Draw a vision error (zero without `vision`) for the vision object, then for each further object of
    spec.vision_objects, then a programming error."""
    main = spec.vision_object or vision_object
    others = [name for name in (spec.vision_objects or []) if name != main]
    errors = draw_errors([main, *others], spec.vision_error if vision else 0.0, rng)
    as_pair = lambda e: tuple(float(v) for v in e)  # noqa: E731
    return Scenario(as_pair(errors.pop(main)), draw_programming(space, spec, rng),
                    {name: as_pair(e) for name, e in errors.items()})


def scenarios(task: TaskDefinition, count: int, seed: int, vision: bool = True) -> list[Scenario]:
    """A fixed, seeded list of scenarios (the same for every method compared on them)."""
    rng = np.random.default_rng(seed)
    return [sample_scenario(task.space, task.spec.scenario, rng, vision, task.vision_object) for _ in range(count)]


VisionError = Union[tuple[float, float], Mapping[str, tuple[float, float]]]


def localization(task: TaskDefinition, errors: VisionError) -> dict[str, tuple[float, float]]:
    """Per object, detected minus true position: a bare (x, y), or a None key, is the task's vision object's."""
    if not isinstance(errors, Mapping):
        return {task.vision_object: tuple(errors)}
    return {(task.vision_object if name is None else name): tuple(error) for name, error in errors.items()}


Choice = str  # "sample" (drawn from the task file's scenario section with the seed) or "none"


def resolve_scenario(task: TaskDefinition, vision: Choice | tuple[float, float],
                     programming: Choice | dict[str, float], seed: int) -> Scenario:
    """The scenario a user asked for: each error drawn ('sample'), absent ('none') or given."""
    sampled = sample_scenario(task.space, task.spec.scenario, np.random.default_rng(seed), True, task.vision_object)
    if programming == "sample":
        programming = sampled.programming_error
    elif programming == "none":
        programming = {}
    if vision == "sample":
        return Scenario(sampled.vision_error, dict(programming), sampled.other_errors)
    if vision == "none":
        return Scenario((0.0, 0.0), dict(programming))
    errors = localization(task, vision)  # given
    main = tuple(errors.pop(task.vision_object, (0.0, 0.0)))
    return Scenario(main, dict(programming), {k: tuple(v) for k, v in errors.items()})
