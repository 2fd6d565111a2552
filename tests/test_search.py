"""The spiral search skill (peg-in-hole-search): a force-guided spiral of taps after a jammed insertion.
Physical outcomes: the peg's base on the hole's floor, or the search giving up at its radius."""

from __future__ import annotations

import numpy as np
import pytest

from tasktune.spec.loader import load_task
from tasktune.task.execution import Executor

TASK = load_task("peg-in-hole-search")
PLAIN = load_task("peg-in-hole")


def seated(executor) -> bool:
    truth = executor.cell.truth
    base, _ = truth.base_pose("peg")
    hole = truth.start_frame("hole")
    return base[2] < 0.003 and np.linalg.norm(base[:2] - hole[:2]) < TASK.spec.objects["hole"].radius


@pytest.fixture(scope="module")
def search():
    with Executor(TASK) as executor:
        yield executor


def test_a_4_mm_vision_error_is_found_in_one_execution(search):
    """Twelve directions of a 4 mm error: the plain task jams on most (a y error is absorbed by the closing
    fingers); with the search every one is seated, the jammed ones after seconds of search."""
    jams = 0
    with Executor(PLAIN) as plain:
        for angle in np.linspace(0, 2 * np.pi, 12, endpoint=False):
            error = (0.004 * np.cos(angle), 0.004 * np.sin(angle))
            jammed = not plain.execute(None, error).success
            result = search.execute(None, error)
            assert result.success and seated(search), (angle, result.failure)
            if jammed:
                jams += 1
                assert len(result.forces["search"]) > 10 and result.sim_time_s > 5.0
    assert jams >= 6


def test_a_20_mm_error_gives_up_at_the_search_radius(search):
    result = search.execute(None, (0.02, 0.0))
    assert not result.success and not seated(search)
    assert "gave up at a radius of 7.0 mm" in str(result.failure)


def test_the_search_presses_within_its_force_limit(search):
    limit = TASK.spec.actions[0].skills[4].force_limit
    for error in [(0.004, 0.0), (0.02, 0.0)]:
        history = search.execute(None, error).forces["search"]
        assert np.linalg.norm(history[:, :3], axis=1).max() <= limit


def test_an_insertion_that_goes_in_needs_no_search(search):
    result = search.execute(None, (0.0, 0.0))
    assert result.success and seated(search)
    assert len(result.forces.get("search", ())) <= 1


def test_the_search_parameters_can_be_tuned(tmp_path):
    """A task file that names a parameter for the pitch: the optimizer tunes it with the place stage."""
    import yaml

    from tasktune.spec.loader import action_stages

    raw = yaml.safe_load(_task_path().read_text())
    raw["parameters"]["search.pitch"] = {"default": 0.002, "low": 0.001, "high": 0.004, "delta_max": 0.001}
    raw["actions"][0]["skills"][4]["pitch"] = "search.pitch"
    path = tmp_path / "task.yaml"
    path.write_text(yaml.safe_dump(raw))
    task = load_task(str(path))
    assert "search.pitch" in action_stages(task.spec, 0)[-1].parameters
    with Executor(task) as executor:
        assert executor.execute({"search.pitch": 0.0015}, (0.004, 0.0)).success


def _task_path():
    from importlib import resources

    return resources.files("tasktune.tasks").joinpath("peg-in-hole-search.yaml")


def test_the_search_benchmark_reports_what_one_execution_did(tmp_path):
    """`tasktune bench search` on 3 seeded directions of a 4 mm error: each row is an execution's own
    outcome and robot time, and searching costs robot time over an insertion that went straight in."""
    from tasktune.bench.search import run_search_benchmark

    report = run_search_benchmark(0.004, 3, seed=5, out=tmp_path / "search.json", progress=False)
    assert [np.hypot(*r["vision_error"]) for r in report["rows"]] == pytest.approx([0.004] * 3)
    assert report["success_rate"] == np.mean([r["success"] for r in report["rows"]]) == 1.0
    assert any(not r["plain_success"] for r in report["rows"])  # a jam the search had to resolve
    for r in report["rows"]:
        if not r["plain_success"]:
            assert r["robot_time_s"] > r["plain_robot_time_s"] + 1.0
    assert (tmp_path / "search.json").is_file() and "| peg-in-hole-search | 100 % |" in report["markdown"]
