"""A standard client trains the environments: RL Zoo with the shipped hyperparameter file (the full
30,000-step training is `tasktune bench zoo`)."""

import pytest
import yaml

from tasktune.bench.rl_zoo import train_with_zoo, zoo_file, zoo_hyperparameters

pytest.importorskip("rl_zoo3")


def test_the_shipped_rl_zoo_file_is_the_training_hyperparameters():
    shipped = yaml.safe_load(zoo_file().read_text())
    assert shipped == zoo_hyperparameters()
    assert shipped["tasktune/Position-v0"]["env_kwargs"] == {"vision_error": False}


def test_rl_zoo_trains_a_position_model_that_our_evaluation_reads(tmp_path):
    from stable_baselines3 import TD3

    from tasktune.rl.evaluate import evaluate_agent

    model = train_with_zoo("tasktune/Position-v0", 400, 0, tmp_path, ["--hyperparams", "learning_starts:100"])
    agent = TD3.load(model, device="cpu")
    assert agent.num_timesteps == 400
    report = evaluate_agent(agent, "tasktune/Position-v0", {}, 20, episodes=3, seed=5)
    assert report["episodes"] == 3 and 0 <= report["success_rate_within_5"] <= report["success_rate"]
