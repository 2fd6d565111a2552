"""Task parameters: bounds, maximum variation (the delta_max of eq. 1), dict <-> vector."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Mapping, Sequence

import numpy as np

from ..errors import ParameterError


def outside_bounds(value: float, low: float, high: float) -> str | None:
    """The one bounds check: None for a finite value within [low, high], else what is wrong."""
    if not np.isfinite(value) or not low <= value <= high:
        return f"{value:g} is outside its bounds [{low:g}, {high:g}]"
    return None


def definition_problem(default: float, low: float, high: float, delta_max: float) -> str | None:
    """What is wrong with a parameter's definition (task file or code), or None."""
    if not (np.isfinite(low) and np.isfinite(high) and low < high):
        return f"low ({low:g}) must be below high ({high:g})"
    if (problem := outside_bounds(default, low, high)) is not None:
        return f"default {problem}"
    if not (np.isfinite(delta_max) and delta_max > 0):
        return f"delta_max must be positive, got {delta_max:g}"
    return None


@dataclass(frozen=True)
class Parameter:
    """One tunable execution parameter of a task."""

    name: str
    default: float
    low: float
    high: float
    delta_max: float

    def __post_init__(self) -> None:
        if (problem := definition_problem(self.default, self.low, self.high, self.delta_max)) is not None:
            raise ParameterError(f"parameter {self.name}: {problem}")


class ParameterSpace:
    """An ordered set of parameters; converts between named values and vectors.

    Values a user gives are validated (an out-of-bounds value is an error), values an
    optimizer proposes are clipped and the clipped names are reported.
    """

    def __init__(self, parameters: Sequence[Parameter]):
        names = [p.name for p in parameters]
        if len(set(names)) != len(names):
            raise ParameterError(f"duplicate parameter names in {names}")
        self.parameters: tuple[Parameter, ...] = tuple(parameters)
        self.names: tuple[str, ...] = tuple(names)
        self.low = np.array([p.low for p in parameters], dtype=float)
        self.high = np.array([p.high for p in parameters], dtype=float)
        self.delta_max = np.array([p.delta_max for p in parameters], dtype=float)

    def __len__(self) -> int:
        return len(self.parameters)

    def __iter__(self):
        return iter(self.parameters)

    def __contains__(self, name: object) -> bool:
        return name in self.names

    def __getitem__(self, name: str) -> Parameter:
        try:
            return self.parameters[self.names.index(name)]
        except ValueError:
            raise ParameterError(f"unknown parameter '{name}' (known: {', '.join(self.names)})") from None

    @property
    def dim(self) -> int:
        return len(self.parameters)

    @property
    def defaults(self) -> dict[str, float]:
        return {p.name: p.default for p in self.parameters}

    def subspace(self, names: Iterable[str]) -> "ParameterSpace":
        return ParameterSpace([self[n] for n in names])

    def check(self, values: Mapping[str, float], where: str = "parameters") -> dict[str, float]:
        """Validate user-given values: every name known, every value finite and within bounds."""
        checked = {}
        for name, value in values.items():
            param = self[name]
            value = float(value)
            if (problem := outside_bounds(value, param.low, param.high)) is not None:
                raise ParameterError(f"{where}: {name}={problem}")
            checked[name] = value
        return checked

    def to_vector(self, values: Mapping[str, float]) -> np.ndarray:
        missing = [n for n in self.names if n not in values]
        if missing:
            raise ParameterError(f"missing parameter values: {', '.join(missing)}")
        return np.array([float(values[n]) for n in self.names], dtype=float)

    def to_dict(self, vector: Sequence[float]) -> dict[str, float]:
        vector = np.asarray(vector, dtype=float).reshape(-1)
        if vector.size != self.dim:
            raise ParameterError(f"expected {self.dim} parameter values, got {vector.size}")
        return {n: float(v) for n, v in zip(self.names, vector)}

    def clip(self, vector: Sequence[float]) -> tuple[np.ndarray, list[str]]:
        """Clip a proposed vector into bounds; returns it with the names that were clipped."""
        vector = np.asarray(vector, dtype=float)
        clipped = np.clip(vector, self.low, self.high)
        names = [n for n, a, b in zip(self.names, vector, clipped) if a != b]
        return clipped, names
