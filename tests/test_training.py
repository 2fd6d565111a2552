"""TD3 training: files, typed hyperparameters, a resume (after SIGKILL too) that ends with the model an
uninterrupted run gives, evaluation, and the trained model as an optimizer and a warm start."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from agents import assert_report_of, rollouts
from cli_helpers import assert_one_line_error, json_output, kill_when, tasktune, tasktune_here
from tasktune.errors import TaskTuneError
from tasktune.rl.evaluate import evaluate, load_run
from tasktune.rl.hyperparams import load_hyperparameters, parse_overrides
from tasktune.rl.train import latest_checkpoint, train

TINY = {"learning_starts": 50, "eval_freq": 100, "eval_episodes": 5, "net_arch": [32, 32], "batch_size": 32}
TINY_SET = [f"{k}={json.dumps(v)}" for k, v in TINY.items()]
SHIPPED = Path(__file__).resolve().parents[1] / "models" / "position"


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("position")
    train("position", out, steps=300, seed=1, progress=False, overrides=TINY)
    return out


def policy_parameters(run_dir: Path, name: str = "model.zip") -> dict:
    from stable_baselines3 import TD3

    return {k: v.numpy() for k, v in TD3.load(run_dir / name, device="cpu").policy.state_dict().items()}


def assert_same_policy(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for key in a:
        assert np.array_equal(a[key], b[key]), key


def model_moves(agent, records: list[dict]) -> None:
    """Each execution after the first is the last one moved by the model's action on what it observes
    there (a position model: the parameters and the TCP positions), scaled by delta_max and clipped."""
    from tasktune.rl.envs import PositionEnv

    env = PositionEnv()
    names = env.space.names
    current = np.array([records[0]["params"][n] for n in names])
    for record in records[1:]:
        env.params = current
        action, _ = agent.predict(env.observe(), deterministic=True)
        current = np.clip(current + np.clip(action, -1, 1) * env.space.delta_max, env.space.low, env.space.high)
        assert np.allclose([record["params"][n] for n in names], current, atol=1e-12)


def test_training_writes_model_config_logs_and_a_checkpoint(run_dir):
    for name in ("model.zip", "best_model.zip", "config.yaml", "evaluations.npz", "training_summary.json"):
        assert (run_dir / name).is_file(), name
    config = yaml.safe_load((run_dir / "config.yaml").read_text())
    assert config["env_id"] == "tasktune/Position-v0" and config["net_arch"] == [32, 32]
    assert config["learning_rate"] == load_hyperparameters("position").learning_rate  # from the default block
    assert list((run_dir / "logs" / "session_0").glob("events.out.tfevents.*"))
    progress = (run_dir / "logs" / "session_0" / "progress.csv").read_text()
    assert "rollout/success_rate" in progress and "rollout/ep_len_mean" in progress
    assert latest_checkpoint(run_dir).name == "300"
    assert list(np.load(run_dir / "evaluations.npz")["timesteps"]) == [100, 200, 300]


def test_a_falling_learning_rate_reaches_its_final_value_at_the_last_step(tmp_path):
    """learning_rate_final: SB3 measures progress per learn() call, the schedule runs over the training.
    (The run also sets TD3's target smoothing noise, which must reach the agent.)"""
    import csv

    from stable_baselines3 import TD3

    train("position", tmp_path, steps=600, seed=1, progress=False,
          overrides=TINY | {"learning_rate_final": 0.0, "target_policy_noise": 0.05})
    start = load_hyperparameters("position").learning_rate
    with open(tmp_path / "logs" / "session_0" / "progress.csv") as f:
        logged = [(int(r["time/total_timesteps"]), float(r["train/learning_rate"]))
                  for r in csv.DictReader(f) if r.get("train/learning_rate")]
    assert len(logged) >= 2 and logged[0][0] < 300 < logged[-1][0]  # logged in more than one chunk
    for steps, rate in logged:
        assert rate == pytest.approx(start * (1 - steps / 600), abs=start / 600), steps
    agent = TD3.load(tmp_path / "model.zip", device="cpu")
    assert agent.actor.optimizer.param_groups[0]["lr"] <= start / 600
    assert agent.target_policy_noise == 0.05 and load_hyperparameters("position").target_policy_noise == 0.2


@pytest.mark.parametrize("item, message", [
    ("learning_rat=0.1", "--set: learning_rat: unknown hyperparameter"),
    ("learning_rate=fast", "--set: learning_rate: Input should be a valid number"),
    ("gamma=2", "--set: gamma: Input should be less than or equal to 1"),
    ("net_arch=[]", "--set: net_arch: List should have at least 1 item"),
    ("learning_rate", "--set: expected KEY=VALUE"),
])
def test_hyperparameters_are_typed(item, message):
    with pytest.raises(TaskTuneError, match=message.replace("[", r"\[")):
        parse_overrides("position", [item])


@pytest.fixture(scope="module")
def straight(tmp_path_factory):
    """The run_dir's training, uninterrupted to 500 steps: what every resumed run must end with."""
    out = tmp_path_factory.mktemp("straight")
    train("position", out, steps=500, seed=1, progress=False, overrides=TINY)
    return out


def test_a_resumed_training_ends_with_the_uninterrupted_model(run_dir, straight, tmp_path):
    import shutil

    resumed = tmp_path / "resumed"
    shutil.copytree(run_dir, resumed)
    summary = train("position", resumed, steps=500, progress=False)
    assert summary["timesteps"] == 500  # 300 done before, 200 more
    assert (resumed / "logs" / "session_1" / "progress.csv").is_file()
    assert_same_policy(policy_parameters(resumed), policy_parameters(straight))
    a, b = np.load(resumed / "evaluations.npz"), np.load(straight / "evaluations.npz")
    for key in ("timesteps", "results", "ep_lengths", "successes"):
        assert np.array_equal(a[key], b[key]), key


def test_a_training_killed_with_sigkill_resumes_to_the_same_model(straight, tmp_path):
    """A real `tasktune train` is killed mid-run, after its first checkpoint and before its last; the
    same command resumes it. The result is the model of a run that was never interrupted."""
    args = ["train", "position", "--steps", "500", "--seed", "1", *sum((["--set", s] for s in TINY_SET), [])]
    killed = tmp_path / "killed"
    pointer = killed / "checkpoints" / "LATEST"
    kill_when([*args, "--out", str(killed)], lambda: pointer.is_file() and int(pointer.read_text() or 0) >= 200,
              niceness=0)
    assert not (killed / "model.zip").exists()  # it did not finish
    done = tasktune(*args, "--out", str(killed))
    assert done.returncode == 0, done.stderr
    assert_same_policy(policy_parameters(killed), policy_parameters(straight))
    assert np.array_equal(np.load(killed / "evaluations.npz")["results"], np.load(straight / "evaluations.npz")["results"])


def test_a_resume_refuses_other_hyperparameters(run_dir, tmp_path):
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(run_dir, copy)
    with pytest.raises(TaskTuneError, match="learning_rate=0.001 there, not 0.01"):
        train("position", copy, steps=400, progress=False, overrides={"learning_rate": 0.01})
    with pytest.raises(TaskTuneError, match="holds a training of 'position'"):
        train("generic-position", copy, steps=400, progress=False)


def test_evaluation_is_seeded_and_consistent(run_dir):
    """Seeded episodes and a deterministic policy: the same report twice, and the one episodes rolled out
    here give (episode k seeded 3 + k, within the model's 20-step limit)."""
    report = evaluate(run_dir, episodes=6, seed=3)
    assert report == evaluate(run_dir, episodes=6, seed=3)
    agent, config = load_run(run_dir)
    assert_report_of(report, rollouts(agent, config.env_id, dict(config.env_kwargs), config.max_steps, 6, 3),
                     config.max_steps)
    assert report["env_id"] == "tasktune/Position-v0" and report["seed"] == 3


def test_the_shipped_position_model_solves_fresh_episodes():
    report = evaluate(SHIPPED, episodes=40, seed=777)
    assert report["success_rate"] >= 0.95
    assert report["required_steps_median"] <= 2


def test_cli_evaluate_plot_and_rl_optimizer(run_dir, tmp_path):
    """`evaluate --json` reports the episodes rolled out here (its default seed 12345); `plot` draws the
    learning curves; `optimize -o rl` executes the programmed parameters, then the model's moves."""
    from PIL import Image

    out = json_output(tasktune_here("evaluate", str(run_dir), "--episodes", "3", "--json"))
    agent, config = load_run(run_dir)
    assert_report_of(out, rollouts(agent, config.env_id, dict(config.env_kwargs), config.max_steps, 3, 12345),
                     config.max_steps)
    proc = tasktune_here("plot", str(run_dir))
    assert proc.returncode == 0, proc.stderr
    assert "".join(proc.stdout.split()) == str(run_dir / "learning.png")  # the console wraps a long path
    with Image.open(run_dir / "learning.png") as picture:  # panels side by side, something drawn
        assert picture.size[0] > picture.size[1] >= 200
        assert np.asarray(picture.convert("L"), dtype=float).std() > 10
    opt = json_output(tasktune_here("optimize", "--optimizer", "rl", "--model", str(run_dir), "--budget", "3",
                                    "--until", "budget", "--vision-error", "none", "--out", str(tmp_path / "rl"),
                                    "--json"))
    records = [json.loads(line) for line in (tmp_path / "rl" / "runlog.jsonl").read_text().splitlines()[1:]]
    assert opt["optimizer"] == "rl" and opt["executions"] == len(records) == 3
    assert [r["i"] for r in records] == [1, 2, 3] and {r["optimizer"] for r in records} == {"rl"}
    model_moves(agent, records)


@pytest.fixture(scope="module")
def shipped_in_pybullet():
    """The shipped position model's first two episodes in its PyBullet twin (seeds 12345, 12346: the
    evaluation's default), rolled out here once for the tests of the commands that measure them."""
    agent, config = load_run(SHIPPED)
    return rollouts(agent, "tasktune/PositionSim-v0", dict(config.env_kwargs), config.max_steps, 2, 12345)


def test_evaluate_sim_runs_the_model_in_pybullet(shipped_in_pybullet):
    """`evaluate --sim`: the episodes execute in the PyBullet twin, and the report is theirs."""
    out = json_output(tasktune_here("evaluate", str(SHIPPED), "--sim", "--episodes", "2", "--json"))
    assert out["env_id"] == "tasktune/PositionSim-v0" and out["vision_error"] is False
    assert_report_of(out, shipped_in_pybullet, load_run(SHIPPED)[1].max_steps)
    assert out["model"] == str(SHIPPED / "best_model.zip")


def test_bench_rl_reports_table_2_for_a_model(shipped_in_pybullet, tmp_path):
    """`bench rl` on the shipped position model: its learning steps and time from its training summary,
    the simulation time behind it, success with and without vision errors (rolled out here), the goals
    as success >= 95 %, the PyBullet episodes; the JSON and its Markdown table written to --out."""
    agent, config = load_run(SHIPPED)
    out = json_output(tasktune_here("bench", "rl", str(SHIPPED), "--episodes", "4", "--sim-episodes", "2",
                                    "--out", str(tmp_path / "rl.json"), "--json"))
    (row,) = out["models"]
    assert json.loads((tmp_path / "rl.json").read_text()) == out
    summary = json.loads((SHIPPED / "training_summary.json").read_text())
    assert row["model"] == "position"
    assert (row["learning_steps"], row["learning_time_s"]) == (summary["learning_steps"], summary["learning_time_s"])
    assert row["simulation_time_s"] == json.loads((SHIPPED / "data.json").read_text())["simulation_time_s"]
    for vision, key in ((False, "success_rate"), (True, "success_rate_with_vision_error")):
        episodes = rollouts(agent, config.env_id, {**config.env_kwargs, "vision_error": vision}, config.max_steps, 4,
                            12345)
        assert row[key] == pytest.approx(sum(ok for ok, _ in episodes) / 4)
        counted = "required_steps_median_counting_failures"
        assert row[("vision_" if vision else "") + counted] == np.median([s if ok else config.max_steps
                                                                         for ok, s in episodes])
    assert row["programming_error_goal"] == (row["success_rate"] >= 0.95)
    assert row["vision_error_goal"] == (row["success_rate_with_vision_error"] >= 0.95)
    solved = [steps for ok, steps in shipped_in_pybullet if ok]
    assert row["sim_success_rate"] == pytest.approx(len(solved) / 2)
    assert row["sim_required_steps_max"] == (max(solved) if solved else None)
    assert row["sim_required_steps_median_counting_failures"] == np.median(
        [s if ok else config.max_steps for ok, s in shipped_in_pybullet])
    table = (tmp_path / "rl.md").read_text()
    assert table == out["table"] + "\n" and table.splitlines()[2].startswith("| position | ")


def test_a_shipped_model_is_small_and_acts_as_the_trained_one(run_dir, tmp_path):
    """The actor kept bit for bit, the critics zeroed, the optimizers' moments dropped: the same
    evaluation, a file a fraction of the size, still loadable by SB3."""
    from stable_baselines3 import TD3

    proc = tasktune_here("ship", str(run_dir), "--out", str(tmp_path / "shipped"))
    assert proc.returncode == 0, proc.stderr
    shipped = tmp_path / "shipped"
    assert (shipped / "best_model.zip").stat().st_size < 0.5 * (run_dir / "best_model.zip").stat().st_size
    for name in ("config.yaml", "evaluations.npz", "learning.png", "logs/session_0/progress.csv"):
        assert (shipped / name).is_file(), name
    assert evaluate(shipped, episodes=6, seed=3) == {**evaluate(run_dir, episodes=6, seed=3),
                                                      "model": str(shipped / "best_model.zip")}
    trained, slim = policy_parameters(run_dir, "best_model.zip"), policy_parameters(shipped, "best_model.zip")
    actor = [k for k in trained if k.startswith("actor.")]
    assert actor and all(np.array_equal(trained[k], slim[k]) for k in actor)
    assert all(not slim[k].any() for k in slim if k.startswith("critic"))
    assert TD3.load(shipped / "best_model.zip", device="cpu").actor.optimizer.state_dict()["state"] == {}


def test_the_warm_start_executes_what_the_model_proposes_then_refines_its_best(tmp_path):
    out = json_output(tasktune_here("optimize", "--warm-start", str(SHIPPED), "--seed", "1", "--budget", "8",
                                    "--until", "budget", "--out", str(tmp_path / "warm"), "--json"))
    lines = (tmp_path / "warm" / "runlog.jsonl").read_text().splitlines()
    header, records = json.loads(lines[0]), [json.loads(line) for line in lines[1:]]
    assert out["executions"] == len(records) == 8
    assert [p["optimizer"] for p in header["phases"]] == ["rl", "bobyqa"]
    assert [r["optimizer"] for r in records] == ["rl"] * 3 + ["bobyqa"] * 5
    # the first three are the programmed parameters, then the model's own moves from them
    agent, _ = load_run(SHIPPED)
    model_moves(agent, records[:3])
    # BOBYQA's first execution is the best of the model's three
    best = max(records[:3], key=lambda r: (r["task"]["success"], r["task"]["reward"]))
    assert records[3]["params"] == best["params"]


def test_bad_training_and_evaluation_input_is_one_line(tmp_path):
    """In this process: the entry point as the console calls it (the fuzz tests run it so too)."""
    assert_one_line_error(tasktune_here("train", "nope"), "unknown model 'nope'")
    assert_one_line_error(tasktune_here("train", "position", "--set", "learning_rat=1", "--out", str(tmp_path / "a")),
                          "learning_rat", "unknown hyperparameter")
    assert_one_line_error(tasktune_here("evaluate", str(tmp_path / "missing")), "no such model directory")
    assert_one_line_error(tasktune_here("bench", "rl", str(tmp_path / "missing")), "no such model directory")
    assert_one_line_error(tasktune_here("plot", str(tmp_path / "missing")), "missing")
    # a model whose config no longer builds the environment it was trained on (here: one more remembered
    # execution) is refused before its first execution, naming the environment
    changed = tmp_path / "changed"
    shutil.copytree(SHIPPED.parent / "peg-in-hole-forces-cloned", changed)
    config = yaml.safe_load((changed / "config.yaml").read_text())
    config["env_kwargs"]["memory"] = 1
    (changed / "config.yaml").write_text(yaml.safe_dump(config))
    assert_one_line_error(tasktune_here("optimize", "--optimizer", "rl", "--model", str(changed), "--budget", "2",
                                        "--vision-error", "none", "--out", str(tmp_path / "changed-run")),
                          "the model observes (204,)", "tasktune/PegInHoleForces-v0 gives (402,)")
