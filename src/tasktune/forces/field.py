"""ForceField: given an offset from the correct position, the wrench history a recording implies.

Between grid points the histories (and the phase durations) are interpolated linearly by scipy's
RegularGridInterpolator; outside the recorded grid they are zero, and `in_known_range` says so.
The recorded outcome at an offset is that of the nearest grid point.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.interpolate import RegularGridInterpolator

from ..errors import TaskTuneError
from .recording import FLAGS, Header, open_recording, read_header


@dataclass
class Lookup:
    histories: dict[str, np.ndarray]  # phase -> (length, 6)
    durations: dict[str, float]
    in_known_range: bool


def within(offset, limit: float) -> bool:
    """Every axis of `offset` within +-limit (a recording's known range is the cube within its grid)."""
    return bool(np.all(np.abs(np.asarray(offset, dtype=float)) <= limit + 1e-12))


class ForceField:
    def __init__(self, path: Path):
        self.path = Path(path)
        with open_recording(self.path) as f:
            self.header: Header = read_header(f, str(self.path))
            done = f["done"][:]
            if not done.all():
                raise TaskTuneError(f"{self.path}: incomplete recording ({int(done.sum())} of {done.size} points): "
                                    f"finish it with `tasktune record --resume {self.path}`")
            forces = {p: f[f"forces/{p}"][...].astype(np.float64) for p in self.header.phases}
            durations = {p: f[f"durations/{p}"][...].astype(np.float64) for p in self.header.phases}
            self.outcomes = {flag: f[f"outcome/{flag}"][...].reshape(self.grid.shape) for flag in FLAGS}
            self.simulation_time_s = float(f["wall_time"][...].sum())
        self._axes = axes = (self.grid.values,) * len(self.grid.parameters)
        self.phases = tuple(self.header.phases)
        self.length = self.header.length
        stacked = np.concatenate(
            [np.concatenate([forces[p].reshape(self.grid.size, -1), durations[p][:, None]], axis=1) for p in self.phases],
            axis=1)
        self._interpolate = RegularGridInterpolator(axes, stacked.reshape(*self.grid.shape, -1), method="linear",
                                                    bounds_error=False, fill_value=0.0)
        self._levels: dict[str, RegularGridInterpolator] = {}
        self.scales = {p: np.maximum(forces[p].reshape(-1, 6).std(axis=0), 1e-3) for p in self.phases}
        self.typical_durations = {p: max(float(np.median(durations[p])), 1e-3) for p in self.phases}

    @property
    def grid(self):
        return self.header.grid

    def in_known_range(self, offset) -> bool:
        return within(offset, self.grid.limit)

    def __call__(self, offset) -> Lookup:
        offset = np.asarray(offset, dtype=float).reshape(-1)
        if offset.shape != (len(self.grid.parameters),):
            raise ValueError(f"expected {len(self.grid.parameters)} offsets, got {offset.shape}")
        histories, durations = self.at(offset[None, :])
        return Lookup({p: h[0] for p, h in histories.items()}, {p: float(d[0]) for p, d in durations.items()},
                      self.in_known_range(offset))

    def at(self, offsets: np.ndarray) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
        """Many offsets (n, parameters) at once: each phase's histories (n, length, 6) and durations (n,),
        row for row what each offset alone gives (one interpolation call instead of n)."""
        values = self._interpolate(np.asarray(offsets, dtype=float))
        histories, durations, at = {}, {}, 0
        for phase in self.phases:
            size = self.length * 6
            histories[phase] = values[:, at: at + size].reshape(-1, self.length, 6)
            durations[phase] = values[:, at + size]
            at += size + 1
        return histories, durations

    def success_centre(self) -> np.ndarray:
        """The mean offset of the grid points that succeeded (zero for a grid coarser than 1 mm, or
        with no success): where the task truly succeeds."""
        points = np.argwhere(self.outcomes["success"])
        if not self.grid.fine or not len(points):
            return np.zeros(len(self.grid.parameters))
        return self.grid.values[points].mean(axis=0)

    def outcome_level(self, offset, flag: str = "success") -> float:
        """The recorded outcome interpolated linearly between grid points (1 where every neighbour has
        it, 0 outside the grid): how deep inside the region of `flag` the offset lies."""
        if flag not in self._levels:
            self._levels[flag] = RegularGridInterpolator(self._axes, self.outcomes[flag].astype(np.float64),
                                                         method="linear", bounds_error=False, fill_value=0.0)
        return float(self._levels[flag](np.asarray(offset, dtype=float).reshape(1, -1))[0])

    def outcome(self, offset, flag: str = "success") -> bool:
        """The recorded outcome at the grid point nearest to `offset` (False outside the grid)."""
        offset = np.asarray(offset, dtype=float).reshape(-1)
        if not self.in_known_range(offset):
            return False
        index = tuple(np.clip(np.round((offset + self.grid.span / 2) / self.grid.step - 0.5).astype(int), 0,
                              self.grid.points - 1))
        return bool(self.outcomes[flag][index])
