"""Learning from the recording read backwards: the lookup's executions fill TD3's replay buffer and count as
learning steps, the actor is cloned from its proposals, the same seed gives the same model, and the shipped
cloned container and lid models (and the lid's, tuned in its twin) insert their parts in PyBullet."""

import pickle
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from cli_helpers import assert_one_line_error, json_output, kill_when, tasktune, tasktune_here
from tasktune.rl.baselines import NearestRecordedPolicy
from tasktune.rl.evaluate import load_run
from tasktune.rl.train import latest_checkpoint, train
from tests.test_training import assert_same_policy, policy_parameters

MODEL = "assembly-container-insertion-cloned"
SMALL = {"demonstrations": 600, "cloning_steps": 800, "eval_freq": 200, "eval_episodes": 10, "net_arch": [64, 64],
         "batch_size": 64}
SMALL_SET = [item for k, v in SMALL.items() for item in ("--set", f"{k}={v}")]
SHIPPED = Path(__file__).resolve().parents[1] / "models" / MODEL


@pytest.fixture(scope="module")
def cloned(tmp_path_factory):
    out = tmp_path_factory.mktemp("cloned")
    train(MODEL, out, steps=600, seed=3, progress=False, overrides=SMALL)
    return out


def test_the_lookups_executions_fill_the_buffer_and_the_actor_imitates_its_proposals(cloned):
    with open(latest_checkpoint(cloned) / "state.pkl", "rb") as f:
        buffer = pickle.load(f)["buffer"]
    assert latest_checkpoint(cloned).name == "600"  # the demonstrations are learning steps
    assert list(np.load(cloned / "evaluations.npz")["timesteps"]) == [200, 400, 600]  # evaluated after each chunk
    observations, actions = buffer["observations"][:, 0], buffer["actions"][:, 0]
    assert len(observations) == 600
    agent, config = load_run(cloned)
    lookup = NearestRecordedPolicy(gym.make(config.env_id, **config.env_kwargs))
    proposals = np.array([lookup.predict(o)[0] for o in observations])
    noise = actions - proposals  # what was executed: the proposal plus the exploration noise
    assert 0.5 * config.action_noise_std < noise.std() < 1.5 * config.action_noise_std
    cloned_actions = np.array([agent.predict(o, deterministic=True)[0] for o in observations])
    imitation_error = np.abs(cloned_actions - proposals).mean()
    assert imitation_error < 0.3 * np.abs(proposals).mean()  # far nearer the lookup than the zero action


def test_the_same_seed_clones_the_same_actor(cloned, tmp_path):
    train(MODEL, tmp_path, steps=600, seed=3, progress=False, overrides=SMALL)
    assert_same_policy(policy_parameters(cloned), policy_parameters(tmp_path))


def test_a_run_killed_between_chunks_resumes_to_the_same_actor(cloned, tmp_path):
    args = ["train", MODEL, "--steps", "600", "--seed", "3", *SMALL_SET, "--out", str(tmp_path)]
    pointer = tmp_path / "checkpoints" / "LATEST"
    kill_when(args, lambda: pointer.is_file() and pointer.read_text() == "200")
    assert not (tmp_path / "model.zip").exists()  # it did not finish
    assert tasktune(*args).returncode == 0
    assert_same_policy(policy_parameters(cloned), policy_parameters(tmp_path))


def test_demonstrations_need_a_force_models_recording(tmp_path):
    result = tasktune_here("train", "position", "--set", "demonstrations=100", "--out", str(tmp_path / "p"))
    assert_one_line_error(result, "demonstrations: the nearest recorded history needs a force model's environment")
    result = tasktune_here("train", MODEL, "--steps", "100", "--out", str(tmp_path / "c"))
    assert_one_line_error(result, "--steps: demonstrations (5000) exceed total_timesteps (100)")


@pytest.mark.parametrize("shipped", [SHIPPED, SHIPPED.parent / "assembly-lid-insertion-cloned",
                                     SHIPPED.parent / "assembly-lid-insertion-twin"], ids=lambda p: p.name)
def test_a_shipped_cloned_assembly_model_inserts_its_part_in_pybullet(shipped):
    report = json_output(tasktune_here("evaluate", str(shipped), "--sim", "--episodes", "3", "--seed", "5", "--json"))
    assert report["success_rate"] == 1.0 and report["required_steps_median"] <= 5
