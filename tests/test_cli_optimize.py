"""`tasktune optimize`, `optimizers` and `demo` as a user runs them: what they print and leave behind."""

import json
import re
import shutil
import tempfile

import numpy as np
from PIL import Image

from cli_helpers import assert_one_line_error, json_output, tasktune, tasktune_here

HOLE = np.array([0.5, 0.15])  # the built-in hole's position; its floor is the table


def assert_a_plot(path, min_width=400) -> None:
    """A PNG of a reasonable size with something drawn on it."""
    with Image.open(path) as image:
        assert image.format == "PNG" and image.size[0] >= min_width
        assert np.asarray(image.convert("L"), dtype=float).std() > 10


def test_optimize_succeeds_stops_there_and_leaves_its_artifacts(tmp_path):
    """The default (BOBYQA by stages) on a sampled scenario: it reaches success and stops at it."""
    out = json_output(tasktune_here("optimize", "peg-in-hole", "--seed", "2", "--budget", "150",
                                    "--out", str(tmp_path / "run"), "--json"))
    assert out["optimizer"] == "bobyqa" and out["seed"] == 2
    assert out["success"] and out["executions_to_success"] == out["executions"] <= 150
    assert out["executions_to_centering"] <= out["executions_to_success"]
    assert_a_plot(tmp_path / "run" / "reward.png")
    lines = (tmp_path / "run" / "runlog.jsonl").read_text().splitlines()
    assert len(lines) == out["executions"] + 1  # header + one line per execution
    last = json.loads(lines[-1])
    assert last["task"]["success"] and last["params"] == out["best_params"]
    assert json.loads((tmp_path / "run" / "summary.json").read_text())["best_params"] == out["best_params"]


def test_a_finished_run_continues_with_a_raised_budget_without_redoing(tmp_path):
    run = tmp_path / "run"
    first = json_output(tasktune_here("optimize", "--optimizer", "random", "--seed", "5", "--budget", "4",
                                      "--until", "budget", "--out", str(run), "--json"))
    assert first["executions"] == 4
    before = (run / "runlog.jsonl").read_text().splitlines()
    again = json_output(tasktune_here("optimize", "--resume", str(run), "--budget", "7", "--json"))
    after = (run / "runlog.jsonl").read_text().splitlines()
    assert again["executions"] == 7 and after[:5] == before
    assert [json.loads(l)["i"] for l in after[1:]] == list(range(1, 8))


def test_existing_run_directory_is_not_overwritten(tmp_path):
    """A second run into a run directory is refused (pointing at --resume) and leaves it as it was."""
    run = tmp_path / "run"
    json_output(tasktune_here("optimize", "--budget", "1", "--out", str(run), "--json"))
    before = {p.name: p.read_bytes() for p in run.iterdir()}
    assert_one_line_error(tasktune_here("optimize", "--budget", "1", "--out", str(run)), "--resume")
    assert {p.name: p.read_bytes() for p in run.iterdir()} == before


def test_bad_optimize_arguments_are_one_line(tmp_path):
    assert_one_line_error(tasktune_here("optimize", "--optimizer", "nope", "--out", str(tmp_path / "a")), "nope")
    assert_one_line_error(tasktune_here("optimize", "--programming-error", "grasp.q=1", "--out", str(tmp_path / "b")),
                          "grasp.q")
    assert_one_line_error(tasktune_here("optimize", "--budget", "0"), "--budget")
    assert_one_line_error(tasktune_here("optimize", "--resume", str(tmp_path / "missing")), "no run log")


def test_pybullet_s_own_output_stays_out_of_what_users_read():
    quiet = tasktune("run", "peg-grasp", "--json")
    assert quiet.returncode == 0
    for banner in ("pybullet build time", "argv[0]"):
        assert banner not in quiet.stdout + quiet.stderr
    json.loads(quiet.stdout)  # stdout is the JSON object and nothing else
    loud = tasktune("--verbose", "run", "peg-grasp", "--json")
    assert "pybullet build time" in loud.stdout + loud.stderr
    json.loads(loud.stdout)  # C-level output goes to stderr even then


def test_optimizers_lists_the_registry_one_a_line():
    """`tasktune optimizers`: every optimizer of the registry (the rl plugin included), each once, one a
    line, in the registry's order."""
    from tasktune.optim import registry

    proc = tasktune("optimizers")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines() == list(dict.fromkeys(registry.names()))
    assert {"hill-climb", "bobyqa", "cma", "tpe", "gp", "random", "rl"} <= set(proc.stdout.split())


def test_demo_finds_parameters_that_insert_the_peg():
    """`tasktune demo` (what `make demo` runs): the operator's programmed parameters jam, BOBYQA finds
    others within its 200 executions, and the `tasktune run` line it prints, run as printed (without
    the video), seats the peg in the hole in PyBullet."""
    proc = tasktune_here("demo")
    assert proc.returncode == 0, proc.stderr
    text = proc.stdout
    programmed, found = text.split("what bobyqa found")
    assert re.search(r"│ inserted\s+│ no", programmed) and re.search(r"│ inserted\s+│ yes", found)
    executions = int(re.search(r"executions to success: (\d+)", found)[1])
    assert 1 < executions <= 200
    command = " ".join(found.split("watch it:")[1].split())
    vision = re.search(r"--vision-error (\S+)", command)[1]
    sets = re.findall(r"--set (\S+)", command)
    assert [s.split("=")[0] for s in sets] == ["grasp.x", "grasp.y", "grasp.z", "insert.x", "insert.y", "insert.z"]
    assert command.startswith("tasktune run peg-in-hole") and "--video" in command
    replay = json_output(tasktune_here("run", "peg-in-hole", "--vision-error", vision,
                                       *sum((["--set", s] for s in sets), []), "--json"))
    assert replay["inserted"] and replay["vision_error"] == [float(v) for v in vision.split(",")]
    base = np.array(replay["object_poses"]["peg"]["position"])
    assert np.linalg.norm(base[:2] - HOLE) < 0.002 and abs(base[2]) < 0.005


def test_an_optimization_on_a_local_ray_is_the_serial_one(tmp_path, peg_task):
    """`optimize --ray --workers 2`: CMA-ES's generations run on two Ray actors of a local Ray the command
    starts (and stops); the run log is the one a serial run of the same plan writes."""
    from tools import require_module

    require_module("ray", "the Ray extra: pip install 'tasktune[ray]'")
    from tasktune.optim.evaluators import SerialEvaluator
    from tasktune.optim.run import Optimization, RunSpec
    from tasktune.optim.runlog import RunLog

    scratch = tempfile.mkdtemp(prefix="ray", dir="/tmp")  # short: Ray's socket paths have a length limit
    env = {"RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER": "0", "RAY_TMPDIR": scratch}
    try:
        out = json_output(tasktune("optimize", "-o", "cma", "--seed", "3", "--budget", "8", "--until", "budget",
                                   "--workers", "2", "--ray", "--out", str(tmp_path / "ray"), "--json", env=env))
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    header, entries = RunLog(tmp_path / "ray").read()
    assert len(entries) == out["executions"] == 8
    evaluator = SerialEvaluator(peg_task)
    try:
        serial = Optimization(RunSpec.from_dict(header), evaluator, task=peg_task).run()
    finally:
        evaluator.close()
    assert [r.params for r in serial.records] == [e["params"] for e in entries]
    assert [r.task.reward for r in serial.records] == [e["task"]["reward"] for e in entries]
    assert out["best_reward"] == max(e["task"]["reward"] for e in entries)
