"""The whole peg-in-hole from its 1 mm recordings: the grasp as the grasp recording has it, and the
insertion as the insertion recording has it once the peg's offset in the hand (the grasp's offset
along the pads, world x) is accounted for.

The shipped grasp and insertion recordings realise an offset by moving the object, the robot commanding
its nominal parameters, and hold the peg centred. A tuning run meets its errors otherwise, and
`held=True` reads the recordings made as it meets them (`tasktune record in-hand`, rl/in_hand.py):
- by the commanded parameters: a programming error moves the arm, whose own motion then shows in the
  wrist's history (measured in PyBullet: the same grasp offset commanded and realised by the object
  differs by as much as 1 mm of offset changes it; read through the object's recording, commanded grasp
  offsets are misread by 5 mm in the median, by 2.5 through the commanded one);
- with the peg held off-centre: a peg held off-centre presses on the hole with another lever arm and
  tilt, so its insertion history differs at the same relative offset (the centred recording's nearest
  history is 2 mm from the true relative offset with the peg within 2 mm of the centre, 11 mm with it
  10-20 mm off). The insertion is recorded at nine holds, blended linearly between the two nearest.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import numpy as np

from ..errors import TaskTuneError
from ..forces.field import ForceField, Lookup
from ..forces.recording import record_family
from ..spec.loader import load_task

IN_HAND = "in-hand"  # the family, its record kind and the env source that reads it
HOLDS = (-0.016, -0.012, -0.008, -0.004, 0.0, 0.004, 0.008, 0.012, 0.016)  # m off-centre along the pads (grasp.x)
IN_HAND_PARAMETER = "grasp.x"


def shipped_recording(task: str, kind: str) -> Path:
    return Path(str(resources.files("tasktune").joinpath("recordings", f"{task}-{kind}.h5")))


def family_dir(task: str) -> Path:
    return Path(str(resources.files("tasktune").joinpath("recordings", f"{task}-{IN_HAND}")))


def commanded(task: str, kind: str) -> str:
    """The override that realises the recording `kind`'s axes by the commanded parameters (no object)."""
    axes = load_task(task).spec.forces.recordings[kind].axes
    return f"forces.recordings.{kind}.axes=[{', '.join(f'{{parameter: {a.parameter}, axis: {a.axis}}}' for a in axes)}]"


def held_name(hold: float) -> str:
    return f"insertion-held{1000 * hold:+g}mm.h5"


def members(task: str, directory: Path) -> list[tuple[Path, str, list[str]]]:
    """The family's files, kinds and overrides: the grasp, and the insertion with the nominal grasp
    moved `hold` along the pads, all realised by the commanded parameters."""
    grasp = (directory / "grasp.h5", "grasp", [commanded(task, "grasp")])
    return [grasp, *[(directory / held_name(hold), "insertion", [f"{IN_HAND_PARAMETER}={hold:g}",
                                                               commanded(task, "insertion")]) for hold in HOLDS]]


def record_in_hand(task: str, directory: Path | None = None, **options) -> dict:
    """`tasktune record in-hand`: every member not complete in `directory` (default: the package's), an
    interrupted one resumed."""
    directory = directory or family_dir(task)
    return record_family(members(task, directory), task, directory, **options)


def family(task: str, directory: Path | None = None) -> tuple[ForceField, dict[float, ForceField]]:
    """The family's grasp recording and its insertion recordings by hold."""
    directory = directory or family_dir(task)
    paths = [path for path, _, _ in members(task, directory)]
    missing = [p.name for p in paths if not p.is_file()]
    if missing:
        raise TaskTuneError(f"{directory}: the in-hand recordings {', '.join(missing)} are missing "
                            f"(make them with `tasktune record {IN_HAND} --task {task}`)")
    return ForceField(paths[0]), {hold: ForceField(path) for hold, path in zip(HOLDS, paths[1:])}


class InHand:
    """The whole peg-in-hole's offset (grasp x, y; insertion x, y) as its grasp and the insertion's offset
    relative to the peg in the hand; `held`: read from the in-hand family instead of the shipped pair."""

    def __init__(self, task: str, held: bool = False):
        if held:
            self.grasp, self.held = family(task)
        else:
            self.grasp = ForceField(shipped_recording(task, "grasp"))
            self.held = {0.0: ForceField(shipped_recording(task, "insertion"))}
        self.insertion = self.held[0.0]
        self.holds = np.array(sorted(self.held))

    @staticmethod
    def split(offset: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        g, i = offset[:2], offset[2:]
        return g, np.array([i[0] - g[0], i[1]])

    @staticmethod
    def join(grasp: np.ndarray, relative: np.ndarray) -> np.ndarray:
        """The whole offset whose split is (grasp, relative)."""
        return np.array([grasp[0], grasp[1], relative[0] + grasp[0], relative[1]])

    def at_hold(self, hold: float, relative: np.ndarray) -> np.ndarray:
        """Where a member held `hold` off-centre records `relative`: its hole offset (its nominal grasp
        is `hold` along the pads)."""
        return np.asarray(relative, dtype=float) + np.array([hold, 0.0])

    def _bracket(self, hold: float) -> list[tuple[float, float]]:
        """The two members nearest `hold` (clipped to the family) and their linear weights."""
        h = float(np.clip(hold, self.holds[0], self.holds[-1]))
        k = int(np.clip(np.searchsorted(self.holds, h), 1, len(self.holds) - 1))
        a, b = float(self.holds[k - 1]), float(self.holds[k])
        w = (h - a) / (b - a)
        return [(a, 1.0 - w), (b, w)]

    def insertion_lookup(self, hold: float, relative: np.ndarray) -> Lookup:
        if len(self.holds) == 1:
            return self.insertion(relative)
        parts = [(self.held[h](self.at_hold(h, relative)), w) for h, w in self._bracket(hold)]
        first = parts[0][0]
        return Lookup({p: sum(w * lk.histories[p] for lk, w in parts) for p in first.histories},
                      {p: sum(w * lk.durations[p] for lk, w in parts) for p in first.durations},
                      all(lk.in_known_range for lk, _ in parts))

    def inserts(self, hold: float, relative: np.ndarray) -> bool:
        """The recorded insertion outcome of the member held nearest to `hold`."""
        h = float(self.holds[np.argmin(np.abs(self.holds - hold))])
        return self.held[h].outcome(self.at_hold(h, relative), "success")

    def success(self, offset: np.ndarray) -> bool:
        g, relative = self.split(offset)
        return self.grasp.outcome(g, "grasped") and self.inserts(g[0], relative)

    def lookup(self, offset: np.ndarray, joint: ForceField) -> Lookup:
        g, relative = self.split(offset)
        a, b = self.grasp(g), self.insertion_lookup(g[0], relative)
        return Lookup({**a.histories, **b.histories}, {**a.durations, **b.durations},
                      a.in_known_range and b.in_known_range and joint.in_known_range(offset))

    def insertion_tables(self) -> list[tuple[ForceField, np.ndarray]]:
        """Each member and its grid points as relative offsets (what a lookup of the insertion reads)."""
        return [(field, field.grid.offsets() - np.array([hold, 0.0])) for hold, field in self.held.items()]

    def fields(self) -> list[ForceField]:
        return [self.grasp, *self.held.values()]
