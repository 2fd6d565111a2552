"""`tasktune record`: a grid recording of wrist force histories in one HDF5 file (h5py).

Layout (every dataset fixed-shape, one row per grid point, histories chunked per point):

    /offsets (N, axes)            the grid point's offsets, m
    /done (N,)                    the point is complete; a resume executes only the others
    /outcome/<flag> (N,)          grasped, collided, centered, inserted, success; reward (eq. 6)
    /outcome/failure (N,)         the failure reason, or ""
    /forces/<phase> (N, L, 6)     the phase's wrench history resampled to L samples (float16)
    /durations/<phase> (N,)       the phase's duration, s (L samples span it)
    /wall_time (N,)               the execution's wall time, s (the recording's simulation time)
    attrs: kind, task, task_hash, grid (JSON), phases (JSON: phase -> skills), length,
           sample_rate (the wrist sensor's, Hz), tasktune_version

The file is written in HDF5's single-writer/multiple-reader mode, which keeps it readable when the
writer is killed; a point's data is flushed before its done flag. Resuming reads the complete
points of such a file and rewrites it (HDF5 will not reopen a crashed SWMR file for writing).
"""

from __future__ import annotations

import json
import os
import time
from contextlib import closing
from dataclasses import dataclass
from importlib.metadata import PackageNotFoundError, version
from itertools import islice
from pathlib import Path
from typing import Any

import numpy as np

from .. import paths
from ..errors import TaskTuneError
from ..optim.evaluators import make_evaluator, stream
from ..optim.progress import progress_bar
from ..spec.loader import TaskDefinition, load_task
from .grid import Grid, execution_of

FLAGS = ("grasped", "collided", "centered", "inserted", "success")


def tasktune_version() -> str:
    try:
        return version("tasktune")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "unknown"


def _h5py():
    import h5py

    return h5py


@dataclass(frozen=True)
class Header:
    """What a recording is of: enough to rebuild its task and refuse a resume against another."""

    kind: str
    task: str  # the task as given to `record` (built-in name or path)
    overrides: tuple[str, ...]  # its --set overrides
    task_hash: str
    grid: Grid
    action: int  # the action whose phases are recorded (and outcome kept); executed up to it
    phases: dict[str, list[str]]
    length: int
    sample_rate: float

    @classmethod
    def for_task(cls, task: TaskDefinition, kind: str, task_name: str, overrides=()) -> "Header":
        recordings = task.spec.forces.recordings
        if kind not in recordings:
            known = ", ".join(recordings) or "none"
            raise TaskTuneError(f"{task_name}: no recording '{kind}' in its forces section (recordings: {known})")
        spec = recordings[kind]
        forces = task.spec.forces
        grid = Grid.of(spec)
        for name in grid.parameters:  # the robot executes nominal values; the offsets must be reachable ones
            p = task.space[name]
            if not (p.low <= p.default - grid.limit and p.default + grid.limit <= p.high):
                raise TaskTuneError(f"{task_name}: forces.recordings.{kind}: its grid (+-{1000 * grid.limit:g} mm) "
                                    f"does not fit {name}'s bounds [{p.low:g}, {p.high:g}] around {p.default:g}")
        names = [a.name for a in task.spec.actions]
        action = names.index(spec.action) if spec.action is not None else 0
        return cls(kind, task_name, tuple(overrides), task.execution_hash, grid, action,
                   {p: forces.phases[p] for p in spec.phases}, forces.length, task.spec.physics.force_sample_rate)

    def load_task(self) -> TaskDefinition:
        return load_task(self.task, list(self.overrides))

    def attrs(self) -> dict[str, Any]:
        return {"kind": self.kind, "task": self.task, "overrides": json.dumps(list(self.overrides)),
                "task_hash": self.task_hash,
                "grid": json.dumps(self.grid.as_dict()), "action": self.action, "phases": json.dumps(self.phases),
                "length": self.length,
                "sample_rate": self.sample_rate, "tasktune_version": tasktune_version()}

    @classmethod
    def from_attrs(cls, attrs, where: str) -> "Header":
        try:
            grid = json.loads(attrs["grid"])
            return cls(str(attrs["kind"]), str(attrs["task"]), tuple(json.loads(attrs["overrides"])),
                       str(attrs["task_hash"]),
                       Grid(tuple(grid["parameters"]), tuple(grid["objects"]), tuple(grid["directions"]),
                            int(grid["points"]), float(grid["span"])), int(attrs.get("action", 0)),
                       json.loads(attrs["phases"]), int(attrs["length"]), float(attrs["sample_rate"]))
        except (KeyError, ValueError, TypeError) as exc:
            raise TaskTuneError(f"{where}: not a tasktune recording (attribute {exc} is missing or malformed)") from None


# A recording being written keeps each point in its own chunk, so a killed writer loses at most the
# point it was writing; a complete one is compacted to blocks of points, which gzip compresses far
# better (neighbouring points feel alike: the shipped recordings went from 14 to 4.7 MB).
ROWS_WHILE_RECORDING, ROWS_WHEN_COMPLETE = 1, 64


def _create(path: Path, header: Header, rows: int = ROWS_WHILE_RECORDING):
    h5py = _h5py()
    n, length = header.grid.size, header.length
    f = h5py.File(path, "w", libver="latest")
    f.create_dataset("offsets", data=header.grid.offsets())
    f.create_dataset("done", (n,), dtype=bool, chunks=(min(n, 256),))
    f.create_dataset("wall_time", (n,), dtype="f8", chunks=(min(n, 256),))
    for flag in FLAGS:
        f.create_dataset(f"outcome/{flag}", (n,), dtype=bool, chunks=(min(n, 256),))
    f.create_dataset("outcome/reward", (n,), dtype="f8", chunks=(min(n, 256),))
    f.create_dataset("outcome/failure", (n,), dtype=h5py.string_dtype(), chunks=(min(n, 256),))
    for phase in header.phases:
        # half precision (0.05 % of the value, far below the sensor noise the models are trained with)
        f.create_dataset(f"forces/{phase}", (n, length, 6), dtype="f2", chunks=(min(n, rows), length, 6),
                         compression="gzip", compression_opts=9, shuffle=True)
        f.create_dataset(f"durations/{phase}", (n,), dtype="f4", chunks=(min(n, 256),))
    f.attrs.update(header.attrs())
    f.swmr_mode = True
    return f


def open_recording(path: Path):
    """A recording for reading, even one whose writer was killed (SWMR)."""
    h5py = _h5py()
    if not path.is_file():
        raise TaskTuneError(f"{path}: no such recording (make one with `tasktune record`)")
    try:
        return h5py.File(path, "r", libver="latest", swmr=True)
    except OSError:
        try:
            return h5py.File(path, "r")
        except OSError as exc:
            raise TaskTuneError(f"{path}: not a readable HDF5 recording ({exc.__class__.__name__}); "
                                "record it again") from None


def read_header(f, where: str) -> Header:
    header = Header.from_attrs(f.attrs, where)
    for name in ("offsets", "done", "wall_time", *(f"forces/{p}" for p in header.phases)):
        if name not in f:
            raise TaskTuneError(f"{where}: not a tasktune recording (no dataset '{name}')")
    return header


class Writer:
    """Appends executed grid points to a recording; every point is on disk before it counts as done."""

    def __init__(self, path: Path, header: Header, carried: dict[str, np.ndarray] | None = None,
                 rows: int = ROWS_WHILE_RECORDING):
        self.path, self.header = path, header
        self.file = _create(path, header, rows)
        if carried is not None:  # the complete points of an interrupted file
            for name, values in carried.items():
                self.file[name][...] = values
            self.file.flush()

    def done(self) -> np.ndarray:
        return self.file["done"][:]

    def write(self, indices: list[int], evaluations: list) -> None:
        f = self.file
        for i, ev in zip(indices, evaluations):
            judged = ev.judged(self.header.action)  # the recorded action's outcome
            for flag in FLAGS:
                f[f"outcome/{flag}"][i] = getattr(judged, flag)
            f["outcome/reward"][i] = judged.reward
            f["outcome/failure"][i] = judged.failure or ""
            f["wall_time"][i] = judged.wall_time_s
            for phase in self.header.phases:
                history, duration = ev.phases[phase]
                f[f"forces/{phase}"][i] = history
                f[f"durations/{phase}"][i] = duration
        f.flush()  # the points' data (and the file's end-of-allocation) on disk first ...
        for i in indices:
            f["done"][i] = True
        f.flush()  # ... then their done flags

    def close(self) -> None:
        self.file.close()


def _datasets(f) -> list[str]:
    names: list[str] = []
    f.visititems(lambda name, node: names.append(name) if hasattr(node, "shape") else None)
    return names


def _carry_over(path: Path) -> tuple[Header, dict[str, np.ndarray]]:
    """The complete points of a recording whose writer may have been killed: only their rows are
    read (an unfinished point's chunk may point past the end of the file)."""
    with open_recording(path) as f:
        header = read_header(f, str(path))
        done = np.flatnonzero(f["done"][:])
        carried = {}
        for name in _datasets(f):
            dataset = f[name]
            values = np.zeros(dataset.shape, dtype=dataset.dtype) if dataset.dtype.kind != "O" else \
                np.full(dataset.shape, "", dtype=object)
            if name == "offsets":
                values[...] = dataset[...]
            elif len(done):
                values[done] = dataset[done] if dataset.ndim == 1 else np.stack([dataset[i] for i in done])
            carried[name] = values
        return header, carried


def compact(path: Path) -> None:
    """Rewrite a recording with its points in blocks (ROWS_WHEN_COMPLETE), the same data."""
    header, carried = _carry_over(path)
    tmp = path.with_name(path.name + ".tmp")
    Writer(tmp, header, carried, rows=ROWS_WHEN_COMPLETE).close()
    os.replace(tmp, path)


def _start(kind: str | None, task_name: str, out: Path, resume: bool, overrides: list[str]) -> tuple:
    """The task, header and writer of a new recording, or of an interrupted one rewritten to go on."""
    if resume:
        header, carried = _carry_over(out)
        if kind is not None and kind != header.kind:
            raise TaskTuneError(f"--resume {out}: it is a '{header.kind}' recording, not '{kind}'")
        task = header.load_task()
        expected = Header.for_task(task, header.kind, header.task, header.overrides)
        if expected.task_hash != header.task_hash:
            raise TaskTuneError(f"--resume {out}: the task {header.task} changed since the recording started "
                                "(its content hash differs)")
        if (expected.grid, expected.action, expected.phases, expected.length) != \
                (header.grid, header.action, header.phases, header.length):
            raise TaskTuneError(f"--resume {out}: the task's '{header.kind}' grid or phases changed since the "
                                "recording started")
    else:
        if out.exists():
            raise TaskTuneError(f"{out} exists: continue it with `tasktune record --resume {out}`, or choose --out")
        if kind is None:
            raise TaskTuneError("record: give the recording (grasp, insertion, peg-in-hole) or --resume FILE")
        task = load_task(task_name, overrides)
        header, carried = Header.for_task(task, kind, task_name, overrides), None
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    writer = Writer(tmp if resume else out, header, carried)
    if resume:
        writer.close()
        os.replace(tmp, out)  # the rewritten file takes the interrupted one's place
        writer.file = _h5py().File(out, "r+", libver="latest")
        writer.file.swmr_mode = True
    return task, header, writer


def record(kind: str | None, task_name: str, out: Path, *, resume: bool = False, workers: int | None = None,
           ray: bool = False, ray_address: str | None = None, progress: bool = True,
           overrides: list[str] | None = None, cell: str = "pybullet") -> dict[str, Any]:
    """Make (or continue) a recording; returns its summary."""
    task, header, writer = _start(kind, task_name, out, resume, list(overrides or []))
    offsets = header.grid.offsets()
    todo = [int(i) for i in np.flatnonzero(~writer.done())]
    started = time.perf_counter()
    evaluator = make_evaluator(task, workers, ray, ray_address, cell=cell)
    batch = max(1, evaluator.workers) * 4
    try:
        with progress_bar(f"recording {header.kind}", progress) as bar:
            job = bar.add_task("points", total=header.grid.size, completed=header.grid.size - len(todo))
            jobs = [execution_of(task, header.grid, offsets[i], header.action) for i in todo]
            # streamed: no worker waits for a batch's slowest point; written (and resumable) per batch
            with closing(stream(evaluator, jobs)) as evaluations:
                for start in range(0, len(todo), batch):
                    indices = todo[start: start + batch]
                    writer.write(indices, list(islice(evaluations, len(indices))))
                    bar.advance(job, len(indices))
        complete = bool(writer.done().all())
    finally:
        evaluator.close()
        writer.close()
    if complete:
        compact(out)
    return summarize(out) | {"session_wall_time_s": round(time.perf_counter() - started, 1),
                             "executed": len(todo), "workers": evaluator.workers}


def record_task(kind: str | None, task: str, out: Path | None, resume: Path | None, **options) -> dict[str, Any]:
    """`tasktune record`: a new recording (default recordings/<task>-<kind>.h5) or `resume`d as it was started."""
    if resume is not None:
        if out is not None or options.get("overrides"):
            raise TaskTuneError("--resume continues a recording as it was started: no --out or --set with it")
        return record(kind, task, resume, resume=True, **options)
    name = load_task(task, options.get("overrides") or []).name
    return record(kind, task, out or paths.recording_file(name, kind), **options)


def record_family(members: list[tuple[Path, str, list[str]]], task_name: str, directory: Path,
                  **options) -> dict[str, Any]:
    """A family of recordings of one task, each member its file, its kind and its task-file overrides:
    every member not complete is recorded, an interrupted one resumed as it was started, a complete one
    left alone."""
    summaries = []
    for path, kind, overrides in members:
        started = path.is_file()
        if started and (done := summarize(path))["complete"]:
            summaries.append(done | {"executed": 0, "session_wall_time_s": 0.0, "workers": 0})
            continue
        summaries.append(record(kind, task_name, path, resume=started, overrides=[] if started else overrides,
                                **options))
    return {"directory": str(directory), "recordings": summaries,
            "simulation_time_s": round(sum(s["simulation_time_s"] for s in summaries), 1)}


def summarize(path: Path) -> dict[str, Any]:
    with open_recording(path) as f:
        header = read_header(f, str(path))
        done = f["done"][:]
        outcome = {flag: int(f[f"outcome/{flag}"][:][done].sum()) for flag in FLAGS}
        return {"recording": str(path), "kind": header.kind, "task": header.task, "points": header.grid.size,
                "done": int(done.sum()), "complete": bool(done.all()), "outcomes": outcome,
                "simulation_time_s": round(float(f["wall_time"][:][done].sum()), 1),
                "grid": header.grid.as_dict(), "phases": header.phases, "length": header.length}
