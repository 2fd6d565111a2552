"""Evaluate a trained model: success rate and required steps (executions to success) on fresh
seeded episodes, in the fictitious environment or, with `sim`, in the PyBullet cell."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import yaml
from rich.progress import track

from ..errors import TaskTuneError

SIM_IDS = {"tasktune/Position-v0": "tasktune/PositionSim-v0"}


def model_path(run_dir: Path) -> Path:
    """The best periodic evaluation's model if there is one, else the final model."""
    for name in ("best_model.zip", "model.zip"):
        if (run_dir / name).is_file():
            return run_dir / name
    raise TaskTuneError(f"{run_dir}: no model.zip (train one with `tasktune train`)")


def load_run(run_dir: Path):
    from stable_baselines3 import TD3

    config_path = run_dir / "config.yaml"
    if not config_path.is_file():
        raise TaskTuneError(f"{run_dir}: no config.yaml next to the model")
    config = yaml.safe_load(config_path.read_text())
    return TD3.load(model_path(run_dir), device="cpu"), config


def evaluate(run_dir: Path, episodes: int = 100, seed: int = 12345, sim: bool = False,
             vision_error: bool | None = None, max_steps: int | None = None, progress: bool = False) -> dict[str, Any]:
    agent, config = load_run(run_dir)
    env_id = config["env_id"]
    if sim:
        if env_id not in SIM_IDS:
            raise TaskTuneError(f"--sim: no simulator-backed environment for {env_id}")
        env_id = SIM_IDS[env_id]
    kwargs = dict(config.get("env_kwargs", {}))
    if vision_error is not None:
        kwargs["vision_error"] = vision_error
    env = gym.make(env_id, max_steps=max_steps or config["max_steps"], **kwargs)
    steps, successes = [], []
    episodes_iter = range(episodes)
    for episode in track(episodes_iter, description="episodes") if progress else episodes_iter:
        obs, _ = env.reset(seed=seed + episode)
        for step in range(1, env.unwrapped.max_steps + 1):
            action, _ = agent.predict(obs, deterministic=True)
            obs, _, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                break
        successes.append(bool(info["is_success"]))
        steps.append(step)
    env.close()
    solved = np.array([s for s, ok in zip(steps, successes) if ok])
    return {
        "env_id": env_id, "episodes": episodes, "seed": seed,
        "vision_error": kwargs.get("vision_error", False),
        "success_rate": float(np.mean(successes)),
        "success_rate_within_5": float(np.mean([ok and s <= 5 for s, ok in zip(steps, successes)])),
        "required_steps_mean": float(solved.mean()) if solved.size else None,
        "required_steps_median": float(np.median(solved)) if solved.size else None,
        "required_steps_max": int(solved.max()) if solved.size else None,
        "model": str(model_path(run_dir)),
    }
