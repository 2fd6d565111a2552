"""Scenarios: a vision-system error (detected pose = true pose + error) and a programming error
(the programmed parameters = the task's defaults + an offset)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .params import ParameterSpace
from .spec.loader import TaskDefinition


@dataclass(frozen=True)
class Scenario:
    vision_error: tuple[float, float] = (0.0, 0.0)
    programming_error: dict[str, float] = field(default_factory=dict)

    def programmed_parameters(self, space: ParameterSpace) -> dict[str, float]:
        """What the operator programmed: defaults plus the programming error, kept within bounds."""
        values = space.defaults
        for name, offset in self.programming_error.items():
            values[name] += offset
        vector, _ = space.clip(space.to_vector(values))
        return space.to_dict(vector)

    def as_dict(self) -> dict:
        return {"vision_error": list(self.vision_error), "programming_error": dict(self.programming_error)}

    @classmethod
    def from_dict(cls, data: dict) -> "Scenario":
        return cls(tuple(data.get("vision_error", (0.0, 0.0))), dict(data.get("programming_error", {})))


def sample_scenario(task: TaskDefinition, rng: np.random.Generator, vision: bool = True) -> Scenario:
    """Draw a vision error within +-scenario.vision_error per axis and a programming error within
    +-scenario.programming_error[name] (default: the parameter's delta_max) per parameter."""
    spec = task.spec.scenario
    limit = spec.vision_error if vision else 0.0
    vision_error = tuple(float(v) for v in rng.uniform(-limit, limit, size=2))
    programming = {
        p.name: float(rng.uniform(-1, 1) * spec.programming_error.get(p.name, p.delta_max)) for p in task.space
    }
    return Scenario(vision_error, programming)


def scenarios(task: TaskDefinition, count: int, seed: int, vision: bool = True) -> list[Scenario]:
    """A fixed, seeded list of scenarios (the same for every method compared on them)."""
    rng = np.random.default_rng(seed)
    return [sample_scenario(task, rng, vision) for _ in range(count)]
