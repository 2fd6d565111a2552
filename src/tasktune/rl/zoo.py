"""RL Zoo's hyperparameter file for the position models, generated from the typed hyperparameters that
`tasktune train` uses (hyperparams.yaml), so the two cannot drift apart. `python -m tasktune.rl.zoo`
writes it; a test checks the shipped file is what this generates."""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from .hyperparams import load_hyperparameters
from .ids import MAX_EPISODE_STEPS

ZOO_MODELS = ("position", "generic-position")


def zoo_file() -> Path:
    return Path(str(resources.files("tasktune.rl").joinpath("rl_zoo_td3.yml")))


def zoo_hyperparameters() -> dict[str, dict[str, Any]]:
    """RL Zoo's TD3 block per environment id, from the typed hyperparameters of `tasktune train`."""
    blocks = {}
    for model in ZOO_MODELS:
        h = load_hyperparameters(model)
        blocks[h.env_id] = {
            "n_timesteps": h.total_timesteps, "policy": "MlpPolicy", "learning_rate": h.learning_rate,
            "buffer_size": h.buffer_size, "learning_starts": h.learning_starts, "batch_size": h.batch_size,
            "tau": h.tau, "gamma": h.gamma, "train_freq": h.train_freq, "gradient_steps": h.gradient_steps,
            "policy_delay": h.policy_delay, "noise_type": "normal", "noise_std": h.action_noise_std,
            "policy_kwargs": f"dict(net_arch={list(h.net_arch)})", "env_kwargs": dict(h.env_kwargs),
        }
    return blocks


def zoo_file_text() -> str:
    header = ("# RL Zoo (rl_zoo3) hyperparameters for tasktune's position models, generated from\n"
              "# tasktune/rl/hyperparams.yaml by `python -m tasktune.rl.zoo` (the same TD3 settings). The reward is\n"
              f"# the environment's own and the time limit its registration's ({MAX_EPISODE_STEPS} steps). Usage:\n"
              "#   python -m rl_zoo3.train --algo td3 --env tasktune/Position-v0 --gym-packages tasktune \\\n"
              "#       --conf-file $(python -c 'import tasktune.rl.zoo as z; print(z.zoo_file())')\n")
    return header + yaml.safe_dump(zoo_hyperparameters(), sort_keys=False)


if __name__ == "__main__":
    zoo_file().write_text(zoo_file_text())
    print(zoo_file())
