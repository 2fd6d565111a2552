"""What the skills of one execution share: the cell, parameter values, perceived frames, observations,
and the wrist wrench histories recorded per skill."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..cell.protocol import Cell, Truth
from ..judge.state import ActionRecord, Failure
from ..judge.truth import observe_hold


@dataclass
class ForceRecorder:
    """Records the wrist wrench at every sample of the cell, per skill, resampled at a fixed rate."""

    cell: Cell
    sample_rate: float
    histories: dict[str, np.ndarray] = field(default_factory=dict)
    raw: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)  # skill -> every step's (t, wrench)
    _times: list[float] = field(default_factory=list)
    _samples: list[np.ndarray] = field(default_factory=list)
    _skill: str | None = None

    def __post_init__(self) -> None:
        self.cell.on_sample.append(self._record)

    def _record(self, time: float, wrench: np.ndarray) -> None:
        if self._skill is not None:
            self._times.append(time)
            self._samples.append(wrench)

    def begin(self, skill: str) -> None:
        self._skill, self._times, self._samples = skill, [], []

    def end(self) -> None:
        if self._skill is None:
            return
        times, samples = np.array(self._times), np.array(self._samples).reshape(-1, 6)
        self.raw[self._skill] = (times, samples)
        self.histories[self._skill] = resample(times, samples, self.sample_rate)
        self._skill = None

    def phase(self, skills: list[str], length: int) -> tuple[np.ndarray, float]:
        """The wrench over consecutive skills, resampled to `length` samples from the first step to the
        last (so the event that ends the phase is its last sample), and the phase's duration in seconds.
        A phase that never ran (an earlier skill failed) is zeros and lasts 0 s."""
        parts = [self.raw[s] for s in skills if s in self.raw and len(self.raw[s][0])]
        if not parts:
            return np.zeros((length, 6)), 0.0
        times = np.concatenate([t for t, _ in parts])
        samples = np.concatenate([w for _, w in parts])
        grid = np.linspace(times[0], times[-1], length)
        return np.stack([np.interp(grid, times, samples[:, k]) for k in range(6)], axis=1), float(times[-1] - times[0])

    def detach(self) -> None:
        self.end()
        self.cell.on_sample.remove(self._record)


def resample(times: np.ndarray, samples: np.ndarray, rate: float) -> np.ndarray:
    """Linear resampling of (n, 6) samples onto a grid of `rate` Hz from the first sample.

    The grid reaches past the last sample (which is held), so the event that ended a skill,
    such as the contact that stopped a tactile move, is always in its history.
    """
    if len(times) == 0:
        return np.zeros((0, 6))
    count = int(np.ceil((times[-1] - times[0]) * rate - 1e-9)) + 1
    grid = times[0] + np.arange(count) / rate
    return np.stack([np.interp(grid, times, samples[:, k]) for k in range(samples.shape[1])], axis=1)


@dataclass
class ExecutionContext:
    cell: Cell
    params: dict[str, float]
    vision_errors: dict[str, np.ndarray]  # object -> detected minus true position (x, y)
    recorder: ForceRecorder
    actions: dict[str, ActionRecord] = field(default_factory=dict)
    action: ActionRecord | None = None
    action_object: str | None = None
    holding: str | None = None
    failure: Failure | None = None
    moved: set[str] = field(default_factory=set)  # objects earlier actions handled: seen where they are now
    observers: list = field(default_factory=list)  # told when a skill ends (a camera taking stills)
    view: Truth | None = None  # what the judge reads: the cell's truth, or what it senses (judge/observable.py)
    shadow: Truth | None = None  # a simulator's truth beside an observable judge, for comparison
    shadow_holds: dict[str, ActionRecord] = field(default_factory=dict)  # the holds the shadow saw, per action

    def skill_ended(self, skill: str) -> None:
        """After every skill: what the judge observes (a hold), then the observers (stills)."""
        if self.action is not None and self.view is not None:  # an observing judge sees a hold by the width
            holding = self.holding if self.view is self.cell.truth else self.action_object
            observe_hold(self.view, self.action, self.action_object, holding)
        if self.action is not None and self.shadow is not None:
            seen = self.shadow_holds.setdefault(self.action.name, ActionRecord(self.action.name))
            observe_hold(self.shadow, seen, self.action_object, self.holding)
        for observer in self.observers:
            getattr(observer, "skill_ended", lambda name: None)(skill)

    def shadow_records(self) -> dict[str, ActionRecord]:
        """The actions' records with the holds the shadow truth saw (what the truth judge would read)."""
        return {name: replace(record, grasped=self.shadow_holds.get(name, ActionRecord(name)).grasped,
                              grasp_yaw=self.shadow_holds.get(name, ActionRecord(name)).grasp_yaw)
                for name, record in self.actions.items()}

    def value(self, v: float | str) -> float:
        return float(self.params[v]) if isinstance(v, str) else float(v)

    def detected_frame(self, name: str) -> tuple[np.ndarray, float]:
        """Position and yaw of a frame as the robot believes it (vision error included)."""
        if name == "world":
            return np.zeros(3), 0.0
        if name == "tcp":  # relative to where the previous move left the gripper
            return self.cell.commanded_tcp()[0].copy(), 0.0
        return self.cell.detected_frame(name, self.vision_errors.get(name), moved=name in self.moved)

    def begin_action(self, name: str, obj: str | None) -> None:
        if self.action_object is not None:
            self.moved.add(self.action_object)
        self.action = self.actions.setdefault(name, ActionRecord(name))
        self.action_object = obj

    def fail(self, skill: str, reason: str) -> None:
        if self.failure is None:
            self.failure = Failure(skill, reason)

    def note_collision(self, description: str) -> None:
        if self.action is not None:
            self.action.note_collision(description)
