"""R3, SIGKILL: real `tasktune optimize` and `tasktune bench optimizers` processes are killed mid-run
and resumed; the result is what an uninterrupted run gives, with no execution lost or duplicated.
(The same for `tasktune train` is in test_training.py.)"""

import csv
import json
from pathlib import Path

import pytest

from cli_helpers import assert_one_line_error, json_output, kill_when, tasktune_here

MODELS = Path(__file__).resolve().parents[1] / "models"
INSERTION = f"object_peg_in_hole={MODELS / 'insertion-forces'}"  # reads the wrist forces of every execution
def log_lines(run: Path) -> list[str]:
    path = run / "runlog.jsonl"
    return path.read_text().splitlines() if path.is_file() else []


def trajectory(run: Path) -> list[tuple]:
    """Every execution of a run: its index, parameters and outcome (wall time aside)."""
    out = []
    for line in log_lines(run)[1:]:
        e = json.loads(line)
        out.append((e["i"], e["action"], e["optimizer"], json.dumps(e["params"]), json.dumps(
            {k: v for k, v in e["task"].items() if k != "wall_time_s"})))
    return out


@pytest.mark.parametrize("extra", [[], ["--action-model", INSERTION]],  # a warm start is a phase like the others
                         ids=["bobyqa-stages", "force-model-warm-start"])
def test_a_killed_optimization_resumes_to_the_uninterrupted_trajectory(extra, tmp_path):
    args = ["optimize", "--seed", "4", "--budget", "14", "--until", "budget", *extra]
    straight = json_output(tasktune_here(*args, "--out", str(tmp_path / "straight"), "--json"))
    killed = tmp_path / "killed"
    kill_when([*args, "--out", str(killed)], lambda: len(log_lines(killed)) >= 7)
    assert 6 <= len(log_lines(killed)) - 1 < 14  # killed mid-run (the last line may be cut)
    resumed = json_output(tasktune_here("optimize", "--resume", str(killed), "--json"))
    assert trajectory(killed) == trajectory(tmp_path / "straight")
    assert [t[0] for t in trajectory(killed)] == list(range(1, 15))  # none lost, none twice
    for key in ("best_params", "best_reward", "executions", "executions_to_success", "executions_to_centering"):
        assert resumed[key] == straight[key], key


def test_a_resume_on_a_changed_task_file_is_refused(tmp_path):
    from importlib import resources

    task = tmp_path / "task.yaml"
    task.write_text(resources.files("tasktune.tasks").joinpath("peg-in-hole.yaml").read_text())
    run = tmp_path / "run"
    json_output(tasktune_here("optimize", str(task), "--budget", "2", "--until", "budget", "--out", str(run), "--json"))
    task.write_text(task.read_text().replace("radius: 0.032", "radius: 0.031"))
    assert_one_line_error(tasktune_here("optimize", "--resume", str(run), "--budget", "4"),
                          "cannot resume", "changed since the run started")
    task.write_text(task.read_text().replace("radius: 0.031", "radius: 0.032") + "\n# a comment does not count\n")
    assert json_output(tasktune_here("optimize", "--resume", str(run), "--budget", "4", "--json"))["executions"] == 4


def rows(path: Path) -> list[dict]:
    with open(path) as f:
        return sorted(({k: v for k, v in r.items() if not k.startswith("wall_time")} for r in csv.DictReader(f)),
                      key=lambda r: (r["optimizer"], int(r["run"]), r["budget"]))


def test_a_killed_benchmark_resumes_with_every_process_once(tmp_path):
    """Killed on 2 workers and resumed: the rows of an uninterrupted run on 1 worker (the workers decide the
    speed of a benchmark, never a row)."""
    args = ["bench", "optimizers", "--optimizers", "hill-climb:stages,cma", "--runs", "2", "--budget", "8",
            "--workers", "2"]
    straight, killed = tmp_path / "straight", tmp_path / "killed"
    done = tasktune_here(*args[:-1], "1", "--out", str(straight))
    assert done.returncode == 0, done.stderr
    csv_path = killed / "runs.csv"
    kill_when([*args, "--out", str(killed)], lambda: csv_path.is_file() and len(csv_path.read_text().splitlines()) >= 3)
    assert len(rows(csv_path)) < 4
    again = tasktune_here(*args, "--out", str(killed))
    assert again.returncode == 0, again.stderr
    assert rows(csv_path) == rows(straight / "runs.csv")  # four processes, each once, identical outcomes
    # a rerun with another budget adds its own rows and never mixes them into this table
    other = tasktune_here(*[a if a != "8" else "2" for a in args], "--out", str(killed))
    assert other.returncode == 0, other.stderr
    budgets = [r["budget"] for r in rows(csv_path)]
    assert budgets.count("8") == 4 and budgets.count("2") == 4
    assert "| cma | 2 |" in (killed / "table.md").read_text()


def test_workers_and_a_resume_on_other_workers_leave_the_run_log_as_it_is(tmp_path):
    """The issue's case: CMA-ES with seed 5 gave another best with --workers 2 than with --workers 1 (the
    workers set its population). Now 1 worker, 2 workers, and 1 worker resumed on 2 write the same log."""
    args = ["optimize", "-o", "cma", "--seed", "5", "--until", "budget", "--vision-error", "0.003,0.003", "--json"]
    one, two, resumed = tmp_path / "one", tmp_path / "two", tmp_path / "resumed"
    best = [json_output(tasktune_here(*args, "--budget", "16", "--workers", w, "--out", str(d)))["best_params"]
            for w, d in (("1", one), ("2", two))]
    json_output(tasktune_here(*args, "--budget", "8", "--workers", "1", "--out", str(resumed)))  # mid-population
    json_output(tasktune_here("optimize", "--resume", str(resumed), "--budget", "16", "--workers", "2", "--json"))
    assert best[0] == best[1]
    assert len(trajectory(one)) == 16 and trajectory(one) == trajectory(two) == trajectory(resumed)
