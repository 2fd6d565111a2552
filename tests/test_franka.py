"""The Franka cell through franky-control, rehearsed against franky-sim's MuJoCo Franka over the libfranka
network protocol (127.0.0.1). Real-time executions take seconds each: a few tests, each checking what
happened physically (MuJoCo's peg on the hole's floor, or not)."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest
import yaml

from tasktune.cell.franka.cell import WorkspaceError
from tasktune.cell.registry import CellChoice
from tasktune.spec.loader import load_task
from tasktune.task.execution import Executor
from cli_helpers import tasktune_in_process

pytest.importorskip("franky")
pytest.importorskip("franky_sim")

TASK = load_task("peg-in-hole")
FLOOR_TOLERANCE = 0.005  # m: the peg's base on the hole's floor (the table, z = 0)


def run_cli(argv, cwd=None) -> tuple[int, list[str]]:
    """The exit code and the non-empty stderr lines of one command."""
    code, _, err = tasktune_in_process(argv, cwd or ".")
    return code, [line for line in err.splitlines() if line.strip()]


def franka_sim_with(cell_file):
    return Executor(TASK, cell=CellChoice.of("franka-sim", "observable", cell_file=str(cell_file)))


def peg_on_the_floor(cell) -> bool:
    base, _ = cell.truth.base_pose("peg")
    hole = cell.truth.start_frame("hole")
    radius = TASK.spec.objects["hole"].radius
    return base[2] < FLOOR_TOLERANCE and np.linalg.norm(base[:2] - hole[:2]) < radius


@pytest.fixture(scope="module")
def franka_sim():
    with Executor(TASK, cell="franka-sim", judge="observable") as executor:
        yield executor


def test_the_nominal_peg_in_hole_succeeds_and_a_4_mm_vision_error_fails(franka_sim):
    result = franka_sim.execute(None, (0.0, 0.0))
    assert peg_on_the_floor(franka_sim.cell), result.failure
    assert result.success and result.truth_record()["success"]
    assert result.sim_time_s > 1.0  # the robot's own clock: seconds of motion
    result = franka_sim.execute(None, (0.004, 0.0))
    assert not peg_on_the_floor(franka_sim.cell)
    # on the rim: the insertion stops high ("jammed"), or, when the host polls late, the force limit stops it
    assert not result.success and ("jammed" in str(result.failure) or "force limit" in str(result.failure))
    assert not result.truth_record()["success"]


def test_the_force_limit_stops_a_jam_and_the_next_execution_runs(tmp_path):
    cell_file = tmp_path / "cell.yaml"
    cell_file.write_text(yaml.safe_dump({"force_limit": 30.0}))  # above carrying loads (a lift reads ~10 N)
    pressing = load_task("peg-in-hole", ["actions.0.skills.3.force_limit=500"])  # the insertion never stops itself
    rim = (0.010, 0.0)  # 8 mm of the peg's base on the rim: at 4 mm, 30 N once pushed it past the 2 mm clearance
    with Executor(pressing, cell=CellChoice.of("franka-sim", "observable", cell_file=str(cell_file))) as executor:
        jammed = executor.execute(None, rim)
        assert str(jammed.failure).startswith("insert: robot: force limit") and not jammed.success
        assert not peg_on_the_floor(executor.cell)
        executor.cell.reset({})  # recovered: at rest at home, nothing pressing on the wrist
        home = np.asarray(TASK.spec.home, dtype=float)
        assert np.linalg.norm(executor.cell.tcp()[0] - home) < 0.001
        assert np.linalg.norm(executor.cell.wrench_source.read()[:3]) < 3.0  # the simulated Franka's ~1 N chatter
        again = executor.execute(None, rim)  # the robot was stopped, and runs the next one
        assert again.robot_time_s > 1.0 and str(again.failure).startswith("insert: robot: force limit"), again.failure


def test_a_target_outside_the_workspace_is_refused_before_any_motion(tmp_path):
    cell_file = tmp_path / "cell.yaml"
    cell_file.write_text(yaml.safe_dump({"workspace": {"low": [0.2, -0.1, 0.0], "high": [0.8, 0.45, 0.6]}}))
    with franka_sim_with(cell_file) as executor:
        before = executor.cell.tcp()[0]
        with pytest.raises(WorkspaceError, match="outside the cell's workspace"):
            executor.execute(None, (0.0, 0.0))  # the peg stands at y = -0.15
        time.sleep(0.3)
        assert np.linalg.norm(executor.cell.tcp()[0] - before) < 0.001  # nothing moved
    code, lines = run_cli(["run", "peg-in-hole", "--cell", "franka-sim", "--cell-file", str(cell_file)])
    assert code == 2 and len(lines) == 1 and "outside the cell's workspace" in lines[0]


def test_an_unreachable_robot_is_one_line_within_30_s():
    start = time.monotonic()
    code, lines = run_cli(["run", "peg-in-hole", "--cell", "franka", "--robot", "127.0.0.9"])
    assert code == 2 and len(lines) == 1 and "cannot reach the robot at 127.0.0.9" in lines[0]
    assert time.monotonic() - start < 30


def test_a_bad_cell_file_names_its_field(tmp_path):
    cell_file = tmp_path / "cell.yaml"
    cell_file.write_text(yaml.safe_dump({"dynamics": 3.0}))
    code, lines = run_cli(["run", "peg-in-hole", "--cell", "franka", "--cell-file", str(cell_file), "--dry-run"])
    assert code == 2 and len(lines) == 1 and "cell.yaml" in lines[0] and "dynamics" in lines[0]


def test_a_killed_optimization_on_franka_sim_resumes_to_success_with_every_execution_once(tmp_path):
    """BOBYQA by stages with the observable judge, from a 5 mm insertion error (its first step, 5 mm along
    x, is the hole: two executions, seconds each): killed after its first execution (the embedded robot
    server dies with it), resumed in a new process, it reaches success; the run log holds executions 1..n
    once each."""
    from cli_helpers import kill_when
    from tests.test_kill_resume import log_lines

    run = tmp_path / "run"
    args = ["optimize", "peg-in-hole", "--cell", "franka-sim", "--judge", "observable", "--vision-error", "none",
            "--programming-error", "insert.x=-0.005", "--budget", "12", "--out", str(run)]
    kill_when(args, lambda: len(log_lines(run)) >= 2, timeout=240, niceness=0)
    before = len(log_lines(run)) - 1
    code, out, err = tasktune_in_process(["optimize", "--resume", str(run), "--json"], tmp_path)
    assert code == 0, err
    report = json.loads(out)
    entries = [json.loads(line) for line in log_lines(run)[1:]]
    indices = [e["i"] for e in entries]
    assert indices == list(range(1, len(indices) + 1)) and len(indices) > before
    assert not entries[0]["task"]["success"]  # the programmed insertion, 5 mm off, jams on the rim
    assert report["success"] and report["executions_to_success"] <= 12


def test_the_example_cell_file_is_valid_and_places_the_task_frame():
    from pathlib import Path

    from tasktune.cell.franka.cellfile import load_cell_file

    config = load_cell_file(Path(__file__).resolve().parents[1] / "examples" / "franka-cell.yaml")
    assert config.robot == "172.16.0.2" and config.sources.poses == "file"
    moved = config.task_frame.model_copy(update={"position": (0.1, 0.2, 0.0), "yaw": np.pi / 2})
    assert np.allclose(moved.to_base([0.5, 0.0, 0.1]), [0.1, 0.7, 0.1])
    assert np.allclose(moved.from_base(moved.to_base([0.3, -0.2, 0.05])), [0.3, -0.2, 0.05])
    assert config.workspace.outside([0.5, 0.0, -0.01]) and not config.workspace.outside([0.5, 0.0, 0.1])


def test_the_transfer_summary_counts_what_its_rows_say():
    from tasktune.bench.transfer import markdown, summarize

    rows = [{"part": "b", "cell": "franka-sim", "judge": "observable", "scenario": str(i), "entry": "bobyqa:stages",
             "success": str(i < 3), "executions": "9", "executions_to_success": str(5 + i) if i < 3 else "",
             "robot_time_to_success_s": str(20.0 + i) if i < 3 else "", "robot_time_s": "40"} for i in range(4)]
    report = summarize(rows, 4) | {"robot_time_per_execution_s": {"0.2": 4.8}}
    (part,) = report["parts"]
    assert part["success_rate"] == 0.75 and part["executions_to_success_median"] == 6.0
    assert part["robot_time_to_success_median_s"] == 21.0
    assert "| (b) BOBYQA by stages | franka-sim | observable | 4 | 75 % [30, 95] | 6.0 | 21.0 s |" in markdown(report)
