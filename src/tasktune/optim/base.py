"""One batch ask/tell protocol over every optimizer.

`ask(n)` returns up to n candidate parameter vectors (at least one), `tell(candidates, trials)`
reports what their executions gave, in the same order. The first candidate of every optimizer
is the starting point (the operator's programmed parameters). A candidate outside the bounds is
clipped before anyone executes it; `last_clipped` names what was clipped, per candidate.

An optimizer is a deterministic function of (space, start, seed, options) and the trials it was
told, which is how a run resumes: its log is replayed through a fresh optimizer (optim/run.py).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field, replace
from typing import Any, Sequence

import numpy as np

from ..judge.rewards import GRASP_CURVATURE, PLACE_CURVATURE
from ..spec.params import ParameterSpace


@dataclass(frozen=True)
class Trial:
    """What an optimizer learns from one execution (small, picklable, JSON-able)."""

    reward: float
    grasped: bool
    collided: bool
    centered: bool
    inserted: bool
    success: bool
    failure: str | None = None
    wall_time_s: float = 0.0
    aligned: bool | None = None  # grasped and turned no more than the fit allows; None (older logs): grasped
    grasp_reward: float | None = None  # what a pick stage is judged on; None (older logs, whole task): reward
    place_reward: float | None = None  # what a model-based place stage is judged on; None: reward
    # the execution's force phases (phase -> (history, duration)), for the optimizers that read forces
    forces: dict | None = field(default=None, compare=False, repr=False)
    robot_time_s: float = 0.0  # the seconds of robot motion the execution took (the cell's clock)
    # the told reward's known curvature in the horizontal distance (reward per m^2), set by as_seen_by
    # for the squared rewards; None: unknown (eq. 6). Not logged: a replayed trial is told it again.
    curvature: float | None = field(default=None, compare=False)

    def __post_init__(self) -> None:  # plain Python types, whatever produced them (JSON, numpy)
        if self.aligned is None:
            object.__setattr__(self, "aligned", self.grasped)
        for name in ("grasped", "collided", "centered", "inserted", "success", "aligned"):
            object.__setattr__(self, name, bool(getattr(self, name)))
        object.__setattr__(self, "reward", float(self.reward))
        for name in ("grasp_reward", "place_reward"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, float(getattr(self, name)))
        object.__setattr__(self, "wall_time_s", float(self.wall_time_s))

    def as_dict(self) -> dict[str, Any]:
        data = {k: getattr(self, k) for k in self.__dataclass_fields__ if k not in ("forces", "curvature")}
        if self.forces is not None:
            data["forces"] = {p: [np.round(np.asarray(h, dtype=float), 4).tolist(), round(float(d), 6)]
                              for p, (h, d) in self.forces.items()}
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "Trial":
        fields_ = {k: data[k] for k in cls.__dataclass_fields__ if k in data}
        if fields_.get("forces") is not None:
            fields_["forces"] = {p: (np.asarray(h, dtype=float), float(d)) for p, (h, d) in fields_["forces"].items()}
        return cls(**fields_)

    @classmethod
    def from_result(cls, result, action: int | None = None) -> "Trial":
        """From an ExecutionResult, judged on the whole task or on one of its actions."""
        failure = None if result.failure is None else str(result.failure)
        if action is None:
            return cls(result.reward, result.grasped, result.collided, result.centered, result.inserted,
                       result.success, failure, result.wall_time_s, result.aligned, robot_time_s=result.robot_time_s)
        a = result.actions[action]
        return cls(a.reward, a.grasped, a.collided, a.centered, a.inserted, a.success, failure,
                   result.wall_time_s, a.aligned, a.grasp_reward, a.place_reward, robot_time_s=result.robot_time_s)

    def as_seen_by(self, goal: str, quadratic: bool = False) -> "Trial":
        """The trial a stage with `goal` is told: a pick stage (goal grasped or aligned) is judged on
        its grasp (rewards.grasp_reward), every other stage on the action's eq. (6), or, for an optimizer
        that fits a `quadratic` model, on eq. (6) with the horizontal distance squared
        (rewards.place_reward). A squared reward's curvature is known, and told with it."""
        if goal in ("grasped", "aligned") and self.grasp_reward is not None:
            return replace(self, reward=self.grasp_reward, curvature=GRASP_CURVATURE)
        if quadratic and goal in ("centered", "success") and self.place_reward is not None:
            return replace(self, reward=self.place_reward, curvature=PLACE_CURVATURE)
        return self


class Optimizer(ABC):
    """Maximizes the reward over a ParameterSpace, starting from `start`."""

    name: str = "optimizer"
    # "batch": it proposes several candidates at once (N executions in flight for N workers);
    # "sequential": each proposal needs the previous result (the faithful TOF hill climber, BOBYQA).
    parallel: str = "sequential"
    # True when proposals do not depend on results (random search): a run may ask ahead of its workers
    # and stop at the first success, the same run whatever the batch
    feedback_free: bool = False
    # True for a quadratic model (BOBYQA): a place stage tells it eq. (6) with the horizontal distance
    # squared (rewards.place_reward), which its model fits exactly, instead of eq. (6)'s cone
    fits_quadratic: bool = False

    @property
    def exhausted(self) -> bool:
        """True once it has nothing more to propose (the programmed parameters, executed): the run ends."""
        return False

    def for_task(self, task) -> None:
        """Told the task it tunes before its first ask; only a model that generalizes across tasks needs it."""

    @classmethod
    def parallel_options(cls, workers: int, dim: int) -> dict[str, Any]:
        """Options that let `workers` executions run at once (a CMA-ES population, say)."""
        return {}

    def __init__(self, space: ParameterSpace, start: Sequence[float], seed: int = 0, **options: Any):
        self.space = space
        self.start = np.clip(np.asarray(start, dtype=float), space.low, space.high)
        self.seed = int(seed)
        self.options = options
        self.rng = np.random.default_rng(self.seed)
        self.history: list[tuple[np.ndarray, Trial]] = []
        self._start_asked = False
        self.last_clipped: list[list[str]] = []
        self.best_x: np.ndarray | None = None
        self.best_trial: Trial | None = None
        # the parameters that move the gripper or the part horizontally one-for-one (spec.horizontal_offsets):
        # a told reward's known curvature in the horizontal distance is theirs
        self.horizontal = np.zeros(space.dim, dtype=bool)

    # ------------------------------------------------------------------ protocol

    def ask(self, n: int = 1) -> list[np.ndarray]:
        if n < 1:
            raise ValueError("ask at least one candidate")
        if not self._start_asked:
            self._start_asked = True
            self.last_clipped = [[]]
            return [self.start.copy()]
        clipped = [self.space.clip(c) for c in self._ask(n)]
        self.last_clipped = [names for _, names in clipped]
        return [x for x, _ in clipped]

    def tell(self, candidates: Sequence[np.ndarray], trials: Sequence[Trial]) -> None:
        if len(candidates) != len(trials):
            raise ValueError("one trial per candidate")
        for x, trial in zip(candidates, trials):
            x = np.asarray(x, dtype=float)
            self.history.append((x.copy(), trial))
            if self.best_trial is None or trial.reward > self.best_trial.reward:
                self.best_x, self.best_trial = x.copy(), trial
        if len(self.history) == len(candidates) and np.allclose(candidates[0], self.start):
            self._tell_start(np.asarray(candidates[0], dtype=float), trials[0])
            candidates, trials = candidates[1:], trials[1:]
        if len(candidates):
            self._tell([np.asarray(c, dtype=float) for c in candidates], list(trials))

    def close(self) -> None:
        """Release what the optimizer holds (a solver thread); it is not used afterwards."""

    @property
    def best(self) -> tuple[np.ndarray, Trial]:
        if self.best_x is None:
            raise RuntimeError("nothing has been told yet")
        return self.best_x, self.best_trial

    # ------------------------------------------------------------------ for subclasses

    def _tell_start(self, x: np.ndarray, trial: Trial) -> None:
        """The starting point's result; by default treated like any other."""
        self._tell([x], [trial])

    @abstractmethod
    def _ask(self, n: int) -> list[np.ndarray]: ...

    @abstractmethod
    def _tell(self, candidates: list[np.ndarray], trials: list[Trial]) -> None: ...
