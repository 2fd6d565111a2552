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


def test_gui_without_a_display_is_a_clear_error():
    assert_one_line_error(tasktune("run", "peg-grasp", "--gui", env={"DISPLAY": ""}), "--gui needs a display")
