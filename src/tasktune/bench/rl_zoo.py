"""The environments trained by a standard client: RL Zoo (rl_zoo3) with the shipped hyperparameter
file, the env's own reward, and our evaluation on fresh seeds (the same as `tasktune evaluate`).

The RL Zoo files (tasktune/rl/rl_zoo_td3.yml, rl_zoo_sac.yml) are our hyperparams.yaml translated to RL
Zoo's keys; `zoo_hyperparameters` is that translation, and a test keeps the shipped files equal to it.
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path
from typing import Any


from ..errors import TaskTuneError
from .. import paths
from ..rl.evaluate import evaluate_agent
from ..rl.envs import REWARD_OFFSET
from ..rl.ids import MAX_EPISODE_STEPS
from ..rl.zoo import zoo_file
from .intervals import rate_cell

def train_with_zoo(env_id: str, steps: int, seed: int, log_folder: Path, extra: list[str] | None = None,
                   algo: str = "td3") -> Path:
    """Run `python -m rl_zoo3.train` on the shipped file; returns the saved model's path."""
    command = [sys.executable, "-m", "rl_zoo3.train", "--algo", algo, "--env", env_id, "--gym-packages", "tasktune",
               "--conf-file", str(zoo_file(algo)), "-n", str(steps), "--seed", str(seed), "-f", str(log_folder),
               "--eval-freq", "-1", "--num-threads", "1", "--device", "cpu", "--vec-env", "dummy", "--verbose", "0",
               *(extra or [])]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or ["(no output)"])[-1]
        raise TaskTuneError(f"rl_zoo3.train failed: {last}")
    models = sorted(log_folder.glob(f"{algo}/{env_id.replace('/', '-')}_*/*.zip"), key=lambda p: p.stat().st_mtime)
    models = [m for m in models if not m.name.startswith("best_")]
    if not models:
        raise TaskTuneError(f"rl_zoo3.train saved no model under {log_folder}")
    return models[-1]


def run_zoo_benchmark(steps: int = 30_000, seeds: tuple[int, ...] = (0, 1, 2), episodes: int = 200,
                      out: Path = paths.ZOO, reward_offset: float | None = None, algo: str = "td3") -> dict[str, Any]:
    """Train tasktune/Position-v0 with RL Zoo's `algo` once per seed, evaluate each on fresh episodes.
    `reward_offset`: the env's own (None) or another, passed to its constructor (0: the raw eq. (6),
    the ablation of the offset)."""
    from stable_baselines3 import SAC, TD3

    env_id = "tasktune/Position-v0"
    kwargs = {} if reward_offset is None else {"reward_offset": float(reward_offset)}
    extra = ["--env-kwargs", *(f"{k}:{v!r}" for k, v in kwargs.items())] if kwargs else []
    runs = []
    for seed in seeds:
        started = time.perf_counter()
        model = train_with_zoo(env_id, steps, seed, out / "logs", extra, algo)
        wall = time.perf_counter() - started
        agent = {"td3": TD3, "sac": SAC}[algo].load(model, device="cpu")
        report = evaluate_agent(agent, env_id, {"vision_error": False, **kwargs}, MAX_EPISODE_STEPS, episodes,
                                seed=100_000 + 1000 * seed)
        runs.append({**report, "training_seed": seed, "evaluation_seed": report.pop("seed"), "model": str(model),
                     "train_wall_time_s": round(wall, 1)})
    rates = [r["success_rate"] for r in runs]
    summary = {"env_id": env_id, "algo": algo, "steps": steps, "episodes": episodes, "runs": runs,
               "reward_offset": kwargs.get("reward_offset", REWARD_OFFSET),
               "success_rate_mean": sum(rates) / len(rates), "success_rate_min": min(rates)}
    summary["markdown"] = markdown(summary)
    return summary


def markdown(summary: dict) -> str:
    return "\n".join(
        ["| training seed | success on fresh episodes (Wilson 95 %) | required steps (median / max) | "
         "training wall time |", "|---|---|---|---|"]
        + [f"| {r['training_seed']} | {rate_cell(r['success_rate'], r['episodes'])} of {r['episodes']} | "
           f"{r['required_steps_median']} / {r['required_steps_max']} | {r['train_wall_time_s']:.0f} s |"
           for r in summary["runs"]])
