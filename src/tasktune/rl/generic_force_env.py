"""The generalist insertion model's environment (the paper's future work: one model for many parts).

Each episode draws one of the training variants' recordings (generic_insertion.py: round, square and
hexagonal parts of two widths and two clearances) and runs it as the Insertion forces environment
does. The model also observes the variant's profile, width and clearance, as read from its task's
geometry, so that a task file it never saw tells it the same. Histories are scaled by the spread of
all the recordings pooled, not each recording's own: an unseen task has no recording to take it from.

With `task=FILE` (the `...Sim` id only), every episode executes that task file's insertion in the cell,
its episodes drawn as the recordings' are (offsets within their known range).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from gymnasium import spaces

from ..errors import TaskTuneError
from ..forces.field import ForceField, within
from ..forces.recording import Header
from ..spec.loader import load_task
from .force_envs import FEATURE_LIMIT, ForceEnv, checked_task, wrench_features
from .generic_insertion import DESCRIPTOR_SIZE, KIND, Fit, training_recordings


class PooledScales:
    """The per-channel spread and the typical duration of every phase, pooled over recordings (medians)."""

    def __init__(self, fields: list[ForceField]):
        self.phases = fields[0].phases
        self.scales = {p: np.median([f.scales[p] for f in fields], axis=0) for p in self.phases}
        self.typical_durations = {p: float(np.median([f.typical_durations[p] for f in fields])) for p in self.phases}


class TaskFrame:
    """A task's insertion framed as a recording would frame it, with no recording behind it: which
    parameters it tunes and which objects its errors move, within the generalist's known range."""

    def __init__(self, task, where: str, limit: float, phases: tuple[str, ...]):
        self.header = Header.for_task(task, KIND, where)
        self.phases, self.length = tuple(self.header.phases), self.header.length
        self.limit, self.path = limit, Path(where)
        if self.phases != phases:
            raise TaskTuneError(f"{where}: forces.recordings.{KIND} records the phases {list(self.phases)}; "
                                f"the generalist observes {list(phases)}")

    @property
    def grid(self):
        return self.header.grid

    def in_known_range(self, offset) -> bool:
        return within(offset, self.limit)

    def success_centre(self) -> np.ndarray:
        return np.zeros(len(self.grid.parameters))  # unrecorded: the nominal insertion


class GenericInsertionForcesEnv(ForceEnv):
    """One insertion model for round, square and hexagonal parts of several widths and clearances."""

    def __init__(self, task: str | Path | None = None, recordings: list[str | Path] | None = None,
                 cell: str | None = None, **options):
        paths = [Path(p) for p in recordings] if recordings else training_recordings()
        super().__init__(KIND, recording=paths[0], cell=cell, **options)
        fields = [self.field] + [ForceField(p) for p in paths[1:]]
        self.pooled, self.known_limit = PooledScales(fields), self.field.grid.limit
        self.training_fields = fields
        self.variants = [(self.field, self.definition)] + [(f, checked_task(f, KIND)) for f in fields[1:]]
        if task is not None and cell is None:
            raise TaskTuneError(f"task {task}: a task file without a recording is executed in a cell "
                                "(tasktune/GenericInsertionForcesSim-v0, or `evaluate --sim`)")
        if task is not None:
            self.use_task(load_task(task), str(task))
        else:
            self._use_variants(self.variants)
        low, high = self.observation_space.low[0], self.observation_space.high[0]
        self.observation_space = spaces.Box(low, high, (self.observation_space.shape[0] + DESCRIPTOR_SIZE,),
                                            dtype=np.float32)

    def use_task(self, definition, where: str) -> None:
        """Every episode (and every observation) is of this task's insertion, recorded or not."""
        self._use_variants([(TaskFrame(definition, where, self.known_limit, self.pooled.phases), definition)])

    def _use_variants(self, variants) -> None:
        self.variants = variants
        self.fits = [Fit.of(definition, field.header.action, str(field.path)) for field, definition in variants]
        self._select(0)

    def _select(self, index: int) -> None:
        self.use(*self.variants[index])
        self.fit = self.fits[index]

    def sample_episode(self) -> None:
        """A variant drawn uniformly, then its errors as the Insertion forces env draws them."""
        if len(self.variants) > 1:
            self._select(int(self.np_random.integers(len(self.variants))))
        super().sample_episode()

    def features(self, histories: dict, durations: dict) -> np.ndarray:
        return np.clip(wrench_features(self.pooled, histories, durations, self.history_length),
                       -FEATURE_LIMIT, FEATURE_LIMIT).astype(np.float32)

    def observe(self) -> np.ndarray:
        return np.concatenate([super().observe(), self.fit.descriptor()]).astype(np.float32)

    def simulation_cost(self) -> dict:
        fields = self.training_fields
        points = sum(f.grid.size for f in fields)
        return {"source": f"{len(fields)} recordings of generic-insertion variants ({points} PyBullet executions)",
                "simulation_time_s": round(sum(f.simulation_time_s for f in fields), 1)}
