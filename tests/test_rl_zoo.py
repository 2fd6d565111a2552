"""A standard client trains the environments: RL Zoo with the shipped hyperparameter file, as `tasktune
bench zoo` runs it (in full: 30,000 steps, three seeds; here a small run)."""

import json
from pathlib import Path

import yaml

from tasktune.bench.intervals import rate_cell
from tasktune.rl.zoo import zoo_file, zoo_file_text, zoo_hyperparameters
from tools import require_module

require_module("rl_zoo3", "the test extra: pip install 'tasktune[test]'")


def test_the_shipped_rl_zoo_file_is_the_training_hyperparameters():
    shipped = yaml.safe_load(zoo_file().read_text())
    assert shipped == zoo_hyperparameters()
    assert shipped["tasktune/Position-v0"]["env_kwargs"] == {"vision_error": False}


def assert_trained_from_the_shipped_file(agent, steps: int, learning_starts: int) -> None:
    """A model RL Zoo trained with our file: its TD3 settings are the file's (learning_starts as given)."""
    block = yaml.safe_load(zoo_file().read_text())["tasktune/Position-v0"]
    assert agent.num_timesteps == steps and agent.learning_starts == learning_starts
    settings = (agent.lr_schedule(1.0), agent.gamma, agent.batch_size, agent.tau, agent.policy_delay, agent.buffer_size)
    assert settings == tuple(block[k] for k in ("learning_rate", "gamma", "batch_size", "tau", "policy_delay",
                                                "buffer_size"))
    assert f"dict(net_arch={agent.policy.net_arch})" == block["policy_kwargs"]
    assert agent.action_noise._sigma.tolist() == [block["noise_std"]] * 6


def test_bench_zoo_trains_and_evaluates_each_seed(tmp_path):
    """`bench zoo`, small: RL Zoo's own training script on the shipped file, 1,100 steps (its first 1,000
    explore, then it learns), the model under --out a TD3 with our settings, which our evaluation reads
    and reports on fresh episodes (seeded 100000 + 1000 x the training seed) as rolled out here."""
    from stable_baselines3 import TD3

    from agents import assert_report_of, rollouts
    from cli_helpers import json_output, tasktune

    out = tmp_path / "zoo"
    report = json_output(tasktune("bench", "zoo", "--steps", "1100", "--seeds", "1", "--episodes", "3",
                                  "--reward-offset", "0", "--out", str(out), "--json"))
    assert json.loads((out / "report.json").read_text()) == report
    assert (report["env_id"], report["steps"], report["episodes"]) == ("tasktune/Position-v0", 1100, 3)
    # the ablation of the reward offset: RL Zoo built its env with the raw eq. (6), as it recorded
    (recorded,) = out.glob("logs/td3/*/tasktune-Position-v0/args.yml")
    assert dict(yaml.unsafe_load(recorded.read_text()))["env_kwargs"] == {"reward_offset": 0.0}
    assert report["reward_offset"] == 0.0
    (run,) = report["runs"]
    assert run["training_seed"] == 1 and run["evaluation_seed"] == 101_000
    model = Path(run["model"])
    assert model.is_file() and out / "logs" in model.parents
    agent = TD3.load(model, device="cpu")
    block = yaml.safe_load(zoo_file().read_text())["tasktune/Position-v0"]
    assert_trained_from_the_shipped_file(agent, 1100, block["learning_starts"])
    assert agent._n_updates > 0  # past learning_starts: it learned
    assert_report_of(run, rollouts(agent, "tasktune/Position-v0", {"vision_error": False, "reward_offset": 0.0},
                                   20, 3, 101_000), 20)
    assert report["success_rate_mean"] == report["success_rate_min"] == run["success_rate"]
    assert report["markdown"].splitlines()[2].startswith(f"| 1 | {rate_cell(run['success_rate'], 3)} of 3 |")


def test_the_shipped_sac_file_is_the_settings_sac_shares_with_td3():
    shipped = yaml.safe_load(zoo_file("sac").read_text())
    assert shipped == zoo_hyperparameters("sac")
    td3, sac = zoo_hyperparameters("td3")["tasktune/Position-v0"], shipped["tasktune/Position-v0"]
    assert set(td3) - set(sac) == {"policy_delay", "noise_type", "noise_std"}  # TD3's own settings only
    assert all(sac[k] == td3[k] for k in sac)


def test_bench_zoo_trains_sac_from_its_generated_file(tmp_path):
    """`bench zoo --algo sac`, small: RL Zoo's SAC trained from the shipped SAC file, its settings ours and its
    entropy coefficient SB3's automatic one, past learning_starts."""
    from stable_baselines3 import SAC

    from cli_helpers import json_output, tasktune

    out = tmp_path / "sac"
    report = json_output(tasktune("bench", "zoo", "--algo", "sac", "--steps", "1100", "--seeds", "0", "--episodes",
                                  "2", "--out", str(out), "--json"))
    assert report["algo"] == "sac"
    (run,) = report["runs"]
    agent = SAC.load(run["model"], device="cpu")
    block = yaml.safe_load(zoo_file("sac").read_text())["tasktune/Position-v0"]
    assert agent.num_timesteps == 1100 and agent._n_updates > 0
    settings = (agent.lr_schedule(1.0), agent.gamma, agent.batch_size, agent.tau, agent.buffer_size)
    assert settings == tuple(block[k] for k in ("learning_rate", "gamma", "batch_size", "tau", "buffer_size"))
    assert f"dict(net_arch={agent.policy.net_arch})" == block["policy_kwargs"]
    assert agent.ent_coef == "auto" and agent.log_ent_coef is not None  # tuned, not fixed
