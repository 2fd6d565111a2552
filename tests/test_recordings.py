"""Force recordings: the grid, the HDF5 file (resumable after SIGKILL, identical serially and with two
workers), the interpolation over offsets, and the physics behind it (the offset is the contact's)."""

import json
from pathlib import Path

import h5py
import numpy as np
import pytest
from PIL import Image

from cli_helpers import assert_one_line_error, json_output, kill_when, tasktune_here
from tasktune.task.execution import Executor
from tasktune.forces.field import ForceField
from tasktune.forces.grid import Grid, execution_of
from tasktune.forces.recording import record
from tasktune.spec.loader import load_task

SMALL = ["forces.recordings.insertion.points=5"]  # 25 points, 1 cm apart


def datasets(path: Path) -> dict[str, np.ndarray]:
    with h5py.File(path, "r") as f:
        names = []
        f.visititems(lambda name, node: names.append(name) if hasattr(node, "shape") else None)
        return {name: f[name][...] for name in names if name != "wall_time"}


def assert_same_recording(a: Path, b: Path) -> None:
    first, second = datasets(a), datasets(b)
    assert first.keys() == second.keys()
    for name in first:
        assert np.array_equal(first[name], second[name]), name


@pytest.fixture(scope="module")
def serial(tmp_path_factory, once_per_session):
    """The small recording made serially (read only: the reference of the other recordings)."""
    def make():
        path = tmp_path_factory.mktemp("rec") / "serial.h5"
        record("insertion", "peg-in-hole", path, progress=False, overrides=SMALL)
        return str(path)

    return Path(once_per_session("recordings-serial", make))


def test_forty_points_over_four_centimetres_are_the_centres_of_millimetre_cells():
    spec = load_task("peg-in-hole").spec.forces.recordings
    fine, coarse = Grid.of(spec["grasp"]), Grid.of(spec["peg-in-hole"])
    assert fine.values[0] == pytest.approx(-0.0195) and fine.values[-1] == pytest.approx(0.0195)
    assert np.allclose(np.diff(fine.values), 0.001) and fine.size == 1600
    assert coarse.values.tolist() == pytest.approx([-0.0175, -0.0125, -0.0075, -0.0025, 0.0025, 0.0075, 0.0125, 0.0175])
    assert coarse.size == 4096 and coarse.offsets().shape == (4096, 4)


def test_an_offset_is_the_true_object_moved_with_the_commanded_path_unchanged():
    """Moving the hole by -5 mm while the robot believes it in place is the same contact as commanding
    the insertion 5 mm off: the same outcome and nearly the same final wrench."""
    task = load_task("peg-in-hole")
    grid = Grid.of(task.spec.forces.recordings["insertion"])
    params, vision, moved, _ = execution_of(task, grid, np.array([0.005, 0.0]))
    assert params == task.space.defaults and moved == {"hole": (-0.005, 0.0)} and vision == {"hole": (0.005, -0.0)}
    with Executor(task) as ex:
        recorded = ex.execute(params, vision, displacement=moved)
        commanded = ex.execute({"insert.x": 0.005})
        nominal = ex.execute(params, {"hole": (0.0, 0.0)}, displacement={"hole": (0.0, 0.0)})
    assert not recorded.inserted and not commanded.inserted and nominal.inserted
    assert np.allclose(recorded.phases["insertion"][0][-1, :3], commanded.phases["insertion"][0][-1, :3], atol=1.0)
    assert recorded.phases["insertion"][1] < 0.5 * nominal.phases["insertion"][1]  # jammed early


def test_the_recording_holds_every_point_with_its_outcome_and_attributes(serial):
    with h5py.File(serial, "r") as f:
        assert f["done"][:].all() and f["forces/insertion"].shape == (25, 64, 6)
        assert f["forces/insertion"].chunks == (25, 64, 6)  # complete: compacted into blocks of points
        assert f.attrs["kind"] == "insertion" and f.attrs["task_hash"] == load_task("peg-in-hole", SMALL).content_hash
        assert f.attrs["sample_rate"] == 60.0 and f.attrs["tasktune_version"]
        centre = 12  # offsets (0, 0) of the 5 x 5 grid
        assert np.allclose(f["offsets"][centre], 0.0)
        assert f["outcome/inserted"][centre] and f["outcome/inserted"][:].sum() == 1  # only there, 1 cm apart


def test_two_workers_record_the_same_file(serial, tmp_path):
    parallel = tmp_path / "parallel.h5"
    record("insertion", "peg-in-hole", parallel, workers=2, progress=False, overrides=SMALL)
    assert_same_recording(serial, parallel)


def test_a_recording_killed_with_sigkill_resumes_to_the_same_file(serial, tmp_path):
    killed = tmp_path / "killed.h5"
    def done() -> int:
        try:
            with h5py.File(killed, "r", libver="latest", swmr=True) as f:
                return int(f["done"][:].sum())
        except (OSError, KeyError):
            return 0

    # niced: on a busy machine the recording must not race past the 8 points this process polls for
    kill_when(["record", "insertion", "--set", SMALL[0], "--out", str(killed), "--json"], lambda: done() >= 8)
    assert 8 <= done() < 25
    with h5py.File(killed, "r", libver="latest", swmr=True) as f:
        assert f["forces/insertion"].chunks == (1, 64, 6)  # while recording, a point per chunk
    resumed = json_output(tasktune_here("record", "--resume", str(killed), "--json"))
    assert resumed["complete"] and resumed["executed"] < 25 - 7
    assert_same_recording(serial, killed)


def test_an_interrupted_recording_resumed_on_two_workers_is_the_serial_file(serial, tmp_path):
    """A recording whose points 10 to 24 never finished (their rows scribbled over, as a killed writer may
    leave them), resumed with `--workers 2`: only those 15 points are executed, on two workers (which
    finish them in any order), and the file is the uninterrupted serial recording's."""
    partial = tmp_path / "partial.h5"
    partial.write_bytes(serial.read_bytes())
    with h5py.File(partial, "r+") as f:
        f["done"][10:] = False
        f["forces/insertion"][10:] = 999.0
    resumed = json_output(tasktune_here("record", "--resume", str(partial), "--workers", "2", "--json"))
    assert resumed["complete"] and resumed["executed"] == 15 and resumed["workers"] == 2
    assert_same_recording(serial, partial)


def test_interpolation_is_exact_at_grid_points_between_them_in_between_and_zero_outside(serial):
    field = ForceField(serial)
    with h5py.File(serial, "r") as f:
        recorded, offsets = f["forces/insertion"][...], f["offsets"][...]
    for i in (0, 7, 12, 24):
        assert np.allclose(field(offsets[i]).histories["insertion"], recorded[i], atol=1e-5)
    a, b = field(offsets[12]).histories["insertion"], field(offsets[13]).histories["insertion"]
    middle = field((offsets[12] + offsets[13]) / 2).histories["insertion"]
    assert np.all(middle >= np.minimum(a, b) - 1e-6) and np.all(middle <= np.maximum(a, b) + 1e-6)
    assert np.allclose(middle, (a + b) / 2, atol=1e-5)
    outside = field([0.025, 0.0])
    assert not outside.in_known_range and not np.any(outside.histories["insertion"])
    assert field([0.016, -0.016]).in_known_range  # the grid's last points are at +-1.6 cm
    assert field.outcome([0.001, -0.002]) and not field.outcome([0.01, 0.0])


def test_bad_recording_input_is_one_line(serial, tmp_path):
    """In this process, as the fuzz tests run the entry point."""
    assert_one_line_error(tasktune_here("record", "insertion", "--set", SMALL[0], "--out", str(serial)), "--resume")
    assert_one_line_error(tasktune_here("record", "nope", "--out", str(tmp_path / "x.h5")), "no recording 'nope'")
    # a grid wider than the bounds on both sides (the check once read `not low_ok and high_ok`)
    assert_one_line_error(tasktune_here("record", "insertion", "--set", "forces.recordings.insertion.span=0.2",
                                        "--out", str(tmp_path / "wide.h5")), "does not fit insert.x's bounds")
    assert not (tmp_path / "wide.h5").exists()
    assert_one_line_error(tasktune_here("record", "--resume", str(tmp_path / "missing.h5")), "no such recording")
    garbage = tmp_path / "garbage.h5"
    garbage.write_bytes(b"not hdf5 at all")
    assert_one_line_error(tasktune_here("record", "--resume", str(garbage)), "not a readable HDF5 recording")
    other = tmp_path / "other.h5"
    other.write_bytes(serial.read_bytes())
    with h5py.File(other, "r+") as f:
        f.attrs["task_hash"] = "0" * 64
    assert_one_line_error(tasktune_here("record", "--resume", str(other)), "changed since the recording started")
    assert_one_line_error(tasktune_here("record", "--resume", str(serial), "--out", str(tmp_path / "y.h5")), "--resume")


def test_plot_of_the_shipped_grasp_recording_answers_the_flat_finger_question(tmp_path):
    """The peg is a cylinder: across the pads its offset shows in the contact (the fingers push it),
    so the history recovers it where the peg is held; the insertion recording has no grasp figure."""
    import shutil

    from tasktune.rl.force_envs import shipped_recording

    grasp = tmp_path / "grasp.h5"
    shutil.copyfile(shipped_recording("peg-in-hole", "grasp"), grasp)
    proc = tasktune_here("plot", str(grasp))
    assert proc.returncode == 0, proc.stderr
    for picture in ("grasp.png", "grasp-observability.png"):  # beside the recording, with something drawn
        with Image.open(tmp_path / picture) as image:
            assert image.size[0] >= 600 and np.asarray(image.convert("L"), dtype=float).std() > 10
    assert str(tmp_path / "grasp.png") in "".join(proc.stdout.split())  # the console wraps a long path
    held = {line.split(":")[0]: float(line.split("R² ")[1].split(",")[0])
            for line in proc.stdout.splitlines() if "where the part is held" in line}
    assert held["grasp.x"] > 0.8
    insertion = tmp_path / "insertion.h5"
    shutil.copyfile(shipped_recording("peg-in-hole", "insertion"), insertion)
    proc = tasktune_here("plot", str(insertion))
    assert proc.returncode == 0 and "where the part is held" not in proc.stdout
    assert not (tmp_path / "insertion-observability.png").exists()


def test_bench_record_times_a_small_recording(tmp_path):
    """`bench record` with a 3 x 3 insertion grid (--set): one row per recording with its points, workers
    and wall time, the rate the points and time give, the paper's minutes beside it; the JSON written
    to --out, and nothing else left behind (the recording goes to a temporary directory)."""
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    out = json_output(tasktune_here("bench", "record", "--kinds", "insertion", "--workers", "1",
                                    "--set", "forces.recordings.insertion.points=3",
                                    "--out", str(tmp_path / "rec.json"), "--json", cwd=cwd))
    assert json.loads((tmp_path / "rec.json").read_text()) == out
    (row,) = out["recordings"]
    assert (out["task"], row["kind"], row["points"], row["workers"], row["paper_minutes"]) == \
        ("peg-in-hole", "insertion", 9, 1, 300)
    assert 0 < row["executions_time_s"] <= row["wall_time_s"] + 0.1  # one worker: executions within the wall time
    assert row["points_per_s"] == pytest.approx(9 / row["wall_time_s"], rel=0.05)
    assert "| insertion | 9 |" in out["markdown"]
    assert list(cwd.iterdir()) == []
