import json

from cli_helpers import assert_one_line_error, json_output, tasktune


def test_optimize_succeeds_stops_there_and_leaves_its_artifacts(tmp_path):
    """The default (BOBYQA by stages) on a sampled scenario: it reaches success and stops at it."""
    out = json_output(tasktune("optimize", "peg-in-hole", "--seed", "2", "--budget", "150",
                               "--out", str(tmp_path / "run"), "--json"))
    assert out["optimizer"] == "bobyqa" and out["seed"] == 2
    assert out["success"] and out["executions_to_success"] == out["executions"] <= 150
    assert out["executions_to_centering"] <= out["executions_to_success"]
    assert (tmp_path / "run" / "reward.png").stat().st_size > 1000
    lines = (tmp_path / "run" / "runlog.jsonl").read_text().splitlines()
    assert len(lines) == out["executions"] + 1  # header + one line per execution
    last = json.loads(lines[-1])
    assert last["task"]["success"] and last["params"] == out["best_params"]
    assert json.loads((tmp_path / "run" / "summary.json").read_text())["best_params"] == out["best_params"]


def test_a_finished_run_continues_with_a_raised_budget_without_redoing(tmp_path):
    run = tmp_path / "run"
    first = json_output(tasktune("optimize", "--optimizer", "random", "--seed", "5", "--budget", "4",
                                 "--until", "budget", "--out", str(run), "--json"))
    assert first["executions"] == 4
    before = (run / "runlog.jsonl").read_text().splitlines()
    again = json_output(tasktune("optimize", "--resume", str(run), "--budget", "7", "--json"))
    after = (run / "runlog.jsonl").read_text().splitlines()
    assert again["executions"] == 7 and after[:5] == before
    assert [json.loads(l)["i"] for l in after[1:]] == list(range(1, 8))


def test_existing_run_directory_is_not_overwritten(tmp_path):
    run = tmp_path / "run"
    json_output(tasktune("optimize", "--budget", "1", "--out", str(run), "--json"))
    assert_one_line_error(tasktune("optimize", "--budget", "1", "--out", str(run)), "--resume")


def test_bad_optimize_arguments_are_one_line(tmp_path):
    assert_one_line_error(tasktune("optimize", "--optimizer", "nope", "--out", str(tmp_path / "a")), "nope")
    assert_one_line_error(tasktune("optimize", "--programming-error", "grasp.q=1", "--out", str(tmp_path / "b")),
                          "grasp.q")
    assert_one_line_error(tasktune("optimize", "--budget", "0"), "--budget")
    assert_one_line_error(tasktune("optimize", "--resume", str(tmp_path / "missing")), "no run log")


def test_pybullet_s_own_output_stays_out_of_what_users_read():
    quiet = tasktune("run", "peg-grasp", "--json")
    assert quiet.returncode == 0
    for banner in ("pybullet build time", "argv[0]"):
        assert banner not in quiet.stdout + quiet.stderr
    json.loads(quiet.stdout)  # stdout is the JSON object and nothing else
    loud = tasktune("--verbose", "run", "peg-grasp", "--json")
    assert "pybullet build time" in loud.stdout + loud.stderr
    json.loads(loud.stdout)  # C-level output goes to stderr even then
