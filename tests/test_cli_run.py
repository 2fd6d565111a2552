import re

import numpy as np
import pytest
from PIL import Image

from cli_helpers import assert_one_line_error, json_output, tasktune


HOLE = np.array([0.5, 0.15])  # the built-in hole's position (its floor is the table), 7 cm deep


def test_run_json_reports_the_outcome_and_with_forces_the_wrist_histories():
    """The nominal execution, as JSON: inserted, and the peg physically there (its base on the hole's
    floor, on its axis). With --forces, a 60 Hz force/torque history per skill, six channels, as long as
    the skill took; the wrist feels the carried peg (0.2 kg: 1.96 N more along z in the transport than in
    the approach) and the insertion ends on a contact."""
    out = json_output(tasktune("run", "peg-in-hole", "--json", "--forces"))
    for key in ("grasped", "collided", "centered", "inserted", "reward", "sim_steps", "wall_time_s", "failure"):
        assert key in out
    assert out["inserted"] and out["failure"] is None and out["sim_steps"] > 100
    base = np.array(out["object_poses"]["peg"]["position"])
    assert np.linalg.norm(base[:2] - HOLE) < 0.002 and abs(base[2]) < 0.005
    assert out["force_sample_rate_hz"] == 60.0
    forces = {name: np.array(history) for name, history in out["forces"].items()}
    assert list(forces) == ["approach_grasp", "close", "move_above_hole", "insert", "release", "retreat"]
    assert all(h.ndim == 2 and h.shape[1] == 6 and len(h) > 0 for h in forces.values())
    carried = forces["move_above_hole"][:, 2].mean() - forces["approach_grasp"][:, 2].mean()
    assert carried == pytest.approx(0.2 * 9.81, abs=0.4)
    assert np.linalg.norm(forces["insert"][-1, :3] - forces["insert"][0, :3]) > 10.0  # the 10 N force limit
    assert 0.7 < len(forces["insert"]) / 60.0 < 1.1  # about 8.5 cm at 0.1 m/s


def test_run_set_and_vision_error_change_the_outcome():
    out = json_output(tasktune("run", "peg-in-hole", "--vision-error", "0.004,0", "--json"))
    assert not out["inserted"] and "forces" not in out  # histories only with --forces
    out = json_output(tasktune("run", "peg-in-hole", "--vision-error", "0.004,0", "--set", "grasp.x=-0.004", "--json"))
    assert out["inserted"]


def table_rows(stdout: str) -> dict[str, str]:
    """The rows of a printed table (a rich box: '│ field │ value │'), wrapped values joined."""
    rows, last = {}, None
    for line in stdout.splitlines():
        cells = [c.strip() for c in line.strip().strip("│").split("│")]
        if len(cells) != 2:
            continue
        if cells[0]:
            last = cells[0]
            rows[last] = cells[1]
        elif last is not None:
            rows[last] += " " + cells[1]
    return rows


def test_run_table_is_readable():
    """The table of a peg jammed on the rim: its flags, the failure, the offset that caused it, and a
    final pose that explains the eq. (6) reward shown (grasped: 1 - (what is left to the hole's axis
    and floor)), computed here from the printed pose."""
    proc = tasktune("run", "peg-in-hole", "--set", "insert.x=0.01")
    assert proc.returncode == 0, proc.stderr
    rows = table_rows(proc.stdout)
    assert [rows[f] for f in ("grasped", "collided", "centered", "inserted")] == ["yes", "no", "no", "no"]
    assert rows["failure"].startswith("insert: jammed") and "insert.x=+0.0100" in rows["parameters"]
    x, y, z = (float(v) for v in re.findall(r"[xyz]=([+-][0-9.]+)", rows["peg final"]))
    assert z > 0.06  # held on the rim of the 7 cm deep hole
    assert float(rows["reward (eq. 6)"]) == pytest.approx(1 - (np.hypot(x - HOLE[0], y - HOLE[1]) + z), abs=3e-4)


@pytest.mark.parametrize(
    "args, fragments",
    [
        (("run", "no-such-task"), ["no-such-task", "no such task file"]),
        (("run", "peg-in-hole", "--set", "objects.hole.nope=1"), ["objects.hole.nope", "unknown field"]),
        (("run", "peg-in-hole", "--set", "grasp.x=1"), ["grasp.x", "outside its bounds"]),
        (("run", "peg-in-hole", "--vision-error", "abc"), ["--vision-error", "X,Y"]),
        (("run", "peg-in-hole", "--nope"), ["--nope"]),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args, fragments):
    assert_one_line_error(tasktune(*args), *fragments)


def test_malformed_task_file_is_one_line(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("name: broken\nobjects:\n  peg: {shape: cylinder, radius: 0.03\n")
    assert_one_line_error(tasktune("run", str(path)), "broken.yaml", "malformed YAML")


def gif_frames(path) -> list[np.ndarray]:
    with Image.open(path) as gif:
        frames = []
        for k in range(gif.n_frames):
            gif.seek(k)
            frames.append(np.asarray(gif.convert("L"), dtype=float))
        return frames


def assert_a_film(path, size=(320, 240)) -> None:
    """An animated GIF of `size` whose pictures are not blank and change: the robot moves."""
    frames = gif_frames(path)
    assert len(frames) > 10 and frames[0].shape == (size[1], size[0])
    assert all(f.std() > 10 for f in frames)
    assert np.abs(frames[0] - frames[len(frames) // 2]).mean() > 0.5


def test_video_is_an_animated_gif(tmp_path):
    """`run --video`: a film of the execution at the camera's size, and the table says where it is."""
    path = tmp_path / "run.gif"
    proc = tasktune("run", "peg-grasp", "--video", str(path))
    assert proc.returncode == 0, proc.stderr
    assert_a_film(path)
    assert f"video:{path}" in "".join(proc.stdout.split())  # the console wraps a long path


def test_stills_show_the_scene_changing_at_each_chosen_skill(tmp_path):
    """One panel per moment (the initial state, then each --after skill): the grasp lifts the peg off
    the table and the insertion puts it into the hole, so the panels differ."""
    import numpy as np

    from tasktune.spec.loader import load_task
    from tasktune.task.stills import film_stills, still_moments

    task = load_task("peg-in-hole")
    assert still_moments(task, []) == ["retreat"]  # by default: the end of each action
    picture = film_stills(task, tmp_path / "stills.png", ["close", "insert"])
    assert picture["success"] and picture["stills"] == 3
    with Image.open(tmp_path / "stills.png") as image:
        width, height = image.size
        panels = np.asarray(image.convert("L"), dtype=float)
    assert width > 2.5 * height  # three panels side by side
    thirds = np.array_split(panels[int(height * 0.15):], 3, axis=1)
    assert min(np.abs(a[:, :min(a.shape[1], b.shape[1])] - b[:, :min(a.shape[1], b.shape[1])]).mean()
               for a, b in zip(thirds, thirds[1:])) > 0.5


def test_stills_and_video_of_one_execution(tmp_path):
    """Both pictures of one execution: the film, and two stills side by side (the initial state and
    after the gripper closed), the peg lifted off the table between them."""
    proc = tasktune("run", "peg-grasp", "--video", str(tmp_path / "run.gif"), "--stills", str(tmp_path / "run.png"),
                    "--after", "close")
    assert proc.returncode == 0, proc.stderr
    assert_a_film(tmp_path / "run.gif")
    with Image.open(tmp_path / "run.png") as image:
        width, height = image.size
        panels = np.asarray(image.convert("L"), dtype=float)
    assert 1.5 * height < width < 2.5 * height  # two panels
    first, second = np.array_split(panels[int(height * 0.15):], 2, axis=1)
    common = min(first.shape[1], second.shape[1])
    assert first.std() > 10 and np.abs(first[:, :common] - second[:, :common]).mean() > 0.5


@pytest.mark.parametrize("args, fragments", [
    (("--stills", "x.jpg"), ["--stills", ".png", "x.jpg"]),
    (("--stills", "x.png", "--after", "nope"), ["--after", "nope", "close"]),
    (("--after", "close"), ["--after", "--stills"]),
])
def test_stills_bad_input_is_one_line(tmp_path, args, fragments):
    assert_one_line_error(tasktune("run", "peg-in-hole", *args), *fragments)


def test_gui_without_a_display_is_a_clear_error():
    assert_one_line_error(tasktune("run", "peg-grasp", "--gui", env={"DISPLAY": ""}), "--gui needs a display")
