"""RL Zoo's hyperparameter files for the position models, TD3's and SAC's, generated from the typed
hyperparameters that `tasktune train` uses (hyperparams.yaml), so they cannot drift apart. SAC gets the
settings the two off-policy algorithms share (learning rate, buffer, batch, tau, gamma, training frequency,
networks, steps) and keeps its own entropy tuning (SB3's automatic coefficient); TD3 adds its policy delay
and exploration noise. `python -m tasktune.rl.zoo` writes both; a test checks the shipped files are what
this generates."""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from .hyperparams import load_hyperparameters
from .ids import MAX_EPISODE_STEPS

ZOO_MODELS = ("position", "generic-position")
ALGORITHMS = ("td3", "sac")


def zoo_file(algo: str = "td3") -> Path:
    return Path(str(resources.files("tasktune.rl").joinpath(f"rl_zoo_{algo}.yml")))


def zoo_hyperparameters(algo: str = "td3") -> dict[str, dict[str, Any]]:
    """RL Zoo's block per environment id for `algo`, from the typed hyperparameters of `tasktune train`."""
    blocks = {}
    for model in ZOO_MODELS:
        h = load_hyperparameters(model)
        block = {
            "n_timesteps": h.total_timesteps, "policy": "MlpPolicy", "learning_rate": h.learning_rate,
            "buffer_size": h.buffer_size, "learning_starts": h.learning_starts, "batch_size": h.batch_size,
            "tau": h.tau, "gamma": h.gamma, "train_freq": h.train_freq, "gradient_steps": h.gradient_steps,
        }
        if algo == "td3":
            block |= {"policy_delay": h.policy_delay, "noise_type": "normal", "noise_std": h.action_noise_std}
        block |= {"policy_kwargs": f"dict(net_arch={list(h.net_arch)})", "env_kwargs": dict(h.env_kwargs)}
        blocks[h.env_id] = block
    return blocks


def zoo_file_text(algo: str = "td3") -> str:
    header = (f"# RL Zoo (rl_zoo3) {algo.upper()} hyperparameters for tasktune's position models, generated from\n"
              "# tasktune/rl/hyperparams.yaml by `python -m tasktune.rl.zoo` (the settings `tasktune train`\n"
              "# uses). The reward is the environment's own and the time limit its registration's\n"
              f"# ({MAX_EPISODE_STEPS} steps). Usage:\n"
              f"#   python -m rl_zoo3.train --algo {algo} --env tasktune/Position-v0 --gym-packages tasktune \\\n"
              f"#       --conf-file $(python -c 'import tasktune.rl.zoo as z; print(z.zoo_file(\"{algo}\"))')\n")
    return header + yaml.safe_dump(zoo_hyperparameters(algo), sort_keys=False)


if __name__ == "__main__":
    for algo in ALGORITHMS:
        zoo_file(algo).write_text(zoo_file_text(algo))
        print(zoo_file(algo))
