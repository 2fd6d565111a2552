import pytest
from PIL import Image

from cli_helpers import assert_one_line_error, json_output, tasktune


def test_run_json_reports_the_outcome():
    out = json_output(tasktune("run", "peg-in-hole", "--json"))
    for key in ("grasped", "collided", "centered", "inserted", "reward", "sim_steps", "wall_time_s", "failure"):
        assert key in out
    assert out["inserted"] and out["failure"] is None and out["sim_steps"] > 100


def test_run_set_and_vision_error_change_the_outcome():
    out = json_output(tasktune("run", "peg-in-hole", "--vision-error", "0.004,0", "--json"))
    assert not out["inserted"]
    out = json_output(tasktune("run", "peg-in-hole", "--vision-error", "0.004,0", "--set", "grasp.x=-0.004", "--json"))
    assert out["inserted"]


def test_run_table_is_readable():
    proc = tasktune("run", "peg-in-hole", "--set", "insert.x=0.01")
    assert proc.returncode == 0, proc.stderr
    assert "inserted" in proc.stdout and "reward" in proc.stdout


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


def test_video_is_an_animated_gif(tmp_path):
    path = tmp_path / "run.gif"
    proc = tasktune("run", "peg-grasp", "--video", str(path))
    assert proc.returncode == 0, proc.stderr
    with Image.open(path) as gif:
        assert gif.n_frames > 10
        assert gif.size == (320, 240)


def test_stills_show_the_scene_changing_at_each_chosen_skill(tmp_path):
    """One panel per moment (the initial state, then each --after skill): the grasp lifts the peg off
    the table and the insertion puts it into the hole, so the panels differ."""
    import numpy as np

    from tasktune.spec.loader import load_task
    from tasktune.stills import film_stills, still_moments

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
    proc = tasktune("run", "peg-grasp", "--video", str(tmp_path / "run.gif"), "--stills", str(tmp_path / "run.png"),
                    "--after", "close")
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "run.gif").stat().st_size > 1000 and (tmp_path / "run.png").stat().st_size > 1000


@pytest.mark.parametrize("args, fragments", [
    (("--stills", "x.jpg"), ["--stills", ".png", "x.jpg"]),
    (("--stills", "x.png", "--after", "nope"), ["--after", "nope", "close"]),
    (("--after", "close"), ["--after", "--stills"]),
])
def test_stills_bad_input_is_one_line(tmp_path, args, fragments):
    assert_one_line_error(tasktune("run", "peg-in-hole", *args), *fragments)


def test_gui_without_a_display_is_a_clear_error():
    assert_one_line_error(tasktune("run", "peg-grasp", "--gui", env={"DISPLAY": ""}), "--gui needs a display")
