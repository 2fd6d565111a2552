"""Learning in the PyBullet twin: the twin knows the correction that inserts the peg, its executions of the
actor's own proposals are learning steps labelled with that correction, the actor learns them, and a run
killed between the twin's chunks resumes to the same actor."""

import pickle
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from cli_helpers import json_output, kill_when, tasktune, tasktune_here
from tasktune.errors import TaskTuneError
from tasktune.rl.evaluate import load_run
from tasktune.rl.hyperparams import load_hyperparameters
from tasktune.rl.train import latest_checkpoint, train
from tests.test_training import assert_same_policy, policy_parameters

MODEL = "peg-in-hole-forces-twin"
# 40 demonstrations from the recording, then 12 executions in PyBullet in two chunks of 6
SMALL = {"demonstrations": 40, "twin_demonstrations": 12, "cloning_steps": 300, "eval_freq": 6, "eval_episodes": 5,
         "net_arch": [64, 64], "batch_size": 32}
SMALL_SET = [item for k, v in SMALL.items() for item in ("--set", f"{k}={v}")]


def test_the_twins_correction_inserts_the_peg_the_programmed_parameters_do_not():
    env = gym.make("tasktune/PegInHoleForcesSim-v0", vision_error=True)
    env.reset(seed=7, options={"params": {"grasp.x": 0.004, "insert.y": -0.005}})
    _, _, terminated, _, info = env.step(np.zeros(4, dtype=np.float32))
    assert not terminated and not info["is_success"]
    _, _, terminated, _, info = env.step(env.unwrapped.correction())
    assert terminated and info["is_success"]  # the peg is in the hole, from one move
    env.close()


@pytest.fixture(scope="module")
def twinned(tmp_path_factory):
    out = tmp_path_factory.mktemp("twinned")
    train(MODEL, out, steps=52, seed=3, progress=False, overrides=SMALL)
    return out


def twin_states(run_dir):
    with open(latest_checkpoint(run_dir) / "state.pkl", "rb") as f:
        return pickle.load(f)["progress"]["twin"]


def test_the_twins_executions_are_learning_steps_and_the_actor_learns_their_corrections(twinned, tmp_path):
    assert latest_checkpoint(twinned).name == "52"
    assert list(np.load(twinned / "evaluations.npz")["timesteps"])[-3:] == [40, 46, 52]  # one per twin chunk
    twin = twin_states(twinned)
    observations, corrections = twin["observations"], twin["corrections"]
    assert observations.shape[0] == corrections.shape[0] == 12 and twin["episodes"] >= 2
    assert np.all(np.abs(corrections) <= 1) and np.abs(corrections).max() > 0.05  # real moves, not zeros
    # the same run without the twin (the same seed: the same actor up to its demonstrations' end)
    train(MODEL, tmp_path, steps=40, seed=3, progress=False, overrides={**SMALL, "twin_demonstrations": 0})

    def error(run_dir):
        agent, _ = load_run(run_dir)
        return np.mean([(agent.predict(o, deterministic=True)[0] - c) ** 2 for o, c in zip(observations, corrections)])

    assert error(twinned) < 0.5 * error(tmp_path)


def test_a_run_killed_between_the_twins_chunks_resumes_to_the_same_actor(twinned, tmp_path):
    args = ["train", MODEL, "--steps", "52", "--seed", "3", *SMALL_SET, "--out", str(tmp_path)]
    pointer = tmp_path / "checkpoints" / "LATEST"
    # not niced: the last chunk alone (6 PyBullet executions, seconds) stands between "46" and the end
    kill_when(args, lambda: pointer.is_file() and pointer.read_text() == "46", timeout=300, niceness=0)
    assert not (tmp_path / "model.zip").exists()  # it did not finish
    assert tasktune(*args).returncode == 0
    assert_same_policy(policy_parameters(twinned), policy_parameters(tmp_path))
    assert np.array_equal(twin_states(twinned)["observations"], twin_states(tmp_path)["observations"])


def test_twin_demonstrations_need_cloning_a_budget_and_a_force_models_twin(tmp_path):
    with pytest.raises(TaskTuneError, match="twin_demonstrations needs cloning_steps"):
        load_hyperparameters(MODEL, {"cloning_steps": 0, "demonstrations": 0})
    budget = r"demonstrations \(5000\) \+ twin_demonstrations \(1500\) exceed total_timesteps \(6000\)"
    with pytest.raises(TaskTuneError, match=budget):
        load_hyperparameters(MODEL, {"twin_demonstrations": 1500})
    with pytest.raises(TaskTuneError, match="does not know its correction"):
        train("position", tmp_path, steps=10, progress=False,
              overrides={"twin_demonstrations": 5, "cloning_steps": 5, "eval_freq": 5})


def test_the_shipped_twin_model_inserts_the_peg_in_pybullet_within_five_executions():
    """Seeds 1000-1003: episodes of neither its training (the twin's are seeded from 1,000,000) nor bench rl."""
    shipped = Path(__file__).resolve().parents[1] / "models" / MODEL
    report = json_output(tasktune_here("evaluate", str(shipped), "--sim", "--episodes", "4", "--seed", "1000", "--json"))
    assert report["success_rate"] == 1.0 and report["required_steps_max"] <= 5
