"""A short TD3 training run saves, resumes, loads and evaluates a model (full training is a benchmark)."""

import json

import numpy as np
import pytest
import yaml

from cli_helpers import json_output, tasktune
from tasktune.rl.evaluate import evaluate
from tasktune.rl.train import latest_checkpoint, load_hyperparameters, train

TINY = {"learning_starts": 50, "eval_freq": 100, "eval_episodes": 5, "checkpoint_freq": 100,
        "net_arch": [32, 32], "batch_size": 32}


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("position")
    train("position", out, steps=300, seed=1, progress=False, overrides=TINY)
    return out


def test_training_writes_model_config_logs_and_checkpoints(run_dir):
    for name in ("model.zip", "best_model.zip", "config.yaml", "evaluations.npz", "training_summary.json"):
        assert (run_dir / name).is_file(), name
    config = yaml.safe_load((run_dir / "config.yaml").read_text())
    assert config["env_id"] == "tasktune/Position-v0" and config["net_arch"] == [32, 32]
    assert config["learning_rate"] == load_hyperparameters("position")["learning_rate"]  # from the default block
    assert list((run_dir / "logs" / "session_0").glob("events.out.tfevents.*"))
    progress = (run_dir / "logs" / "session_0" / "progress.csv").read_text()
    assert "rollout/success_rate" in progress and "rollout/ep_len_mean" in progress
    assert latest_checkpoint(run_dir)[1] is not None  # the replay buffer is kept for a resume


def test_an_interrupted_training_resumes_where_it_stopped(run_dir, tmp_path):
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(run_dir, copy)
    summary = train("position", copy, steps=500, progress=False)
    assert summary["timesteps"] == 500  # 300 done before, 200 more, not 500 more
    assert (copy / "logs" / "session_1" / "progress.csv").is_file()
    evaluations = np.load(copy / "evaluations.npz")["timesteps"]
    assert list(evaluations) == [100, 200, 300, 400, 500]  # the first session's evaluations are kept


def test_evaluate_reports_success_and_required_steps(run_dir):
    report = evaluate(run_dir, episodes=5, seed=3)
    assert report["episodes"] == 5 and 0.0 <= report["success_rate"] <= 1.0
    again = evaluate(run_dir, episodes=5, seed=3)
    assert report == again  # seeded episodes, deterministic policy


def test_cli_evaluate_plot_and_rl_optimizer(run_dir, tmp_path):
    out = json_output(tasktune("evaluate", str(run_dir), "--episodes", "3", "--json"))
    for key in ("success_rate", "required_steps_mean", "required_steps_median", "required_steps_max", "episodes"):
        assert key in out
    proc = tasktune("plot", str(run_dir))
    assert proc.returncode == 0, proc.stderr
    assert (run_dir / "learning.png").stat().st_size > 5000
    opt = json_output(tasktune("optimize", "--optimizer", "rl", "--model", str(run_dir), "--budget", "3",
                               "--vision-error", "none", "--out", str(tmp_path / "rl"), "--json"))
    assert opt["optimizer"] == "rl" and opt["executions"] >= 1
    first = json.loads((tmp_path / "rl" / "runlog.jsonl").read_text().splitlines()[1])
    assert first["i"] == 1


def test_warm_start_hands_the_model_s_best_to_the_optimizer(run_dir, tmp_path):
    out = json_output(tasktune("optimize", "--warm-start", str(run_dir), "--seed", "1", "--budget", "8",
                               "--until", "budget", "--out", str(tmp_path / "warm"), "--json"))
    records = [json.loads(l) for l in (tmp_path / "warm" / "runlog.jsonl").read_text().splitlines()[1:]]
    assert out["executions"] == len(records) == 8
    assert [r["action"] for r in records[:3]] == [None, None, None]  # the model's proposals, all parameters
    assert all(r["action"] == "object_peg_in_hole" for r in records[3:])  # then stage by stage
