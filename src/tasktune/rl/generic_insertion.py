"""The generalist insertion model's task variants: the built-in peg-in-hole with its peg and hole
replaced by a round, square or hexagonal part at both ends of the trained widths and clearances (a
2 x 2 design per profile, so that held-out sizes lie inside it; task-file overrides, so a recording's
header rebuilds its variant), and what the model observes of a variant: its profile, width and
clearance, read from any task's geometry, a task file it never saw included."""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from ..errors import TaskTuneError
from ..forces.recording import record_family
from ..spec.loader import TaskDefinition, load_task
from ..spec.schema import object_half_width, outside_profile, radial_clearance

PROFILES = ("round", "square", "hexagon")
WIDTHS = (0.04, 0.06)  # m across flats (a round part's diameter): the trained range's ends
CLEARANCES = (0.0015, 0.003)  # m per side: the trained range's ends
POINTS, SPAN = 20, 0.02  # a 1 mm grid of 20 x 20 offsets (+-9.5 mm): 400 executions per variant
LENGTH = 32  # samples per recorded history (the model resamples every history to 16)
BASE_TASK = "peg-in-hole"
KIND = "insertion"
DESCRIPTOR_SIZE = len(PROFILES) + 2


@dataclass(frozen=True)
class Variant:
    profile: str
    width: float
    clearance: float

    @property
    def name(self) -> str:
        return f"{self.profile}-{1000 * self.width:g}mm-{1000 * self.clearance:g}"

    def overrides(self) -> list[str]:
        """The base task's --set overrides that make this variant (and its coarser recording)."""
        peg = (f"{{shape: cylinder, radius: {self.width / 2:g}" if self.profile == "round" else
               f"{{shape: prism, profile: {self.profile}, width: {self.width:g}")
        return [f"objects.peg={peg}, height: 0.1, mass: 0.2, position: [0.5, -0.15]}}",
                f"objects.hole.radius={self.width / 2 + self.clearance:g}", f"objects.hole.profile={self.profile}",
                f"forces.recordings.{KIND}.points={POINTS}", f"forces.recordings.{KIND}.span={SPAN:g}",
                f"forces.length={LENGTH}"]

    def task(self) -> TaskDefinition:
        return load_task(BASE_TASK, self.overrides())


TRAINING_VARIANTS = tuple(Variant(p, w, c) for p in PROFILES for w in WIDTHS for c in CLEARANCES)


def recordings_dir() -> Path:
    return Path(str(resources.files("tasktune").joinpath("recordings", "generic-insertion")))


def training_recordings(directory: Path | None = None) -> list[Path]:
    directory = directory or recordings_dir()
    paths = [directory / f"{v.name}.h5" for v in TRAINING_VARIANTS]
    missing = [p.name for p in paths if not p.is_file()]
    if missing:
        raise TaskTuneError(f"{directory}: the generalist's recordings {', '.join(missing)} are missing "
                            "(make them with `tasktune record generic-insertion`)")
    return paths


@dataclass(frozen=True)
class Fit:
    """What the generalist knows of a task's insertion: the part's profile, width and clearance."""

    profile: str
    width: float
    clearance: float

    @classmethod
    def of(cls, task: TaskDefinition, action: int, where: str) -> "Fit":
        spec = task.spec.actions[action]
        part, target = task.spec.objects[spec.object], task.spec.objects[spec.target]
        profile = outside_profile(part)
        hole_profile = getattr(target, "profile", None)
        if profile not in PROFILES or hole_profile != profile:
            raise TaskTuneError(f"{where}: the generalist inserts a round, square or hexagonal part into a hole of "
                                f"its own profile; action '{spec.name}' puts a {profile} part into a "
                                f"{hole_profile or target.shape} one")
        return cls(profile, 2 * object_half_width(part), radial_clearance(target, part))

    def descriptor(self) -> np.ndarray:
        """The profile one-hot, then width and clearance scaled to [-1, 1] over the trained ranges."""
        def scaled(value, bounds):
            return 2 * (value - bounds[0]) / (bounds[1] - bounds[0]) - 1

        one_hot = [float(self.profile == p) for p in PROFILES]
        return np.array([*one_hot, scaled(self.width, WIDTHS), scaled(self.clearance, CLEARANCES)], dtype=np.float32)


def record_variants(directory: Path | None = None, **options) -> dict:
    """`tasktune record generic-insertion`: every training variant's recording that is not complete in
    `directory` (default: the package's), an interrupted one resumed."""
    directory = directory or recordings_dir()
    members = [(directory / f"{variant.name}.h5", KIND, variant.overrides()) for variant in TRAINING_VARIANTS]
    return record_family(members, BASE_TASK, directory, **options)
