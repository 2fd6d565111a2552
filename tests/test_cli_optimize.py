import json

from cli_helpers import assert_one_line_error, json_output, tasktune


def test_optimize_json_and_artifacts(tmp_path):
    out = json_output(tasktune("optimize", "peg-in-hole", "--optimizer", "hill-climb", "--seed", "2",
                               "--budget", "60", "--out", str(tmp_path / "run"), "--json"))
    for key in ("optimizer", "seed", "success", "executions_to_success", "executions_to_centering",
                "best_reward", "best_params"):
        assert key in out
    assert out["optimizer"] == "hill-climb" and out["seed"] == 2
    assert (tmp_path / "run" / "reward.png").stat().st_size > 1000
    lines = (tmp_path / "run" / "runlog.jsonl").read_text().splitlines()
    assert len(lines) == out["executions"] + 1  # header + one line per execution
    if out["success"]:
        assert out["executions_to_success"] == out["executions"]


def test_interrupted_run_resumes_without_redoing(tmp_path):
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
