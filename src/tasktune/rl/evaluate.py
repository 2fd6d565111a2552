"""Evaluate a trained model: success rate and required steps (executions to success) on fresh
seeded episodes, in the fictitious environment or, with `sim`, in its PyBullet twin."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import yaml

from ..errors import TaskTuneError
from ..optim.progress import track
from . import registration  # noqa: F401  (the ids, for gym.make)
from .hyperparams import Hyperparameters, from_file
from .ids import EVALUATION_SEED, SIM_TWINS, TASK_FILE_IDS


def model_path(run_dir: Path) -> Path:
    """The best periodic evaluation's model if there is one, else the final model."""
    for name in ("best_model.zip", "model.zip"):
        if (run_dir / name).is_file():
            return run_dir / name
    raise TaskTuneError(f"{run_dir}: no model.zip (train one with `tasktune train`)")


def load_config(run_dir: Path) -> Hyperparameters:
    path = run_dir / "config.yaml"
    if not run_dir.is_dir():
        raise TaskTuneError(f"{run_dir}: no such model directory")
    if not path.is_file():
        raise TaskTuneError(f"{run_dir}: no config.yaml next to the model")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError:
        raise TaskTuneError(f"{path}: malformed YAML") from None
    return from_file(data, str(path))


def load_run(run_dir: Path):
    from stable_baselines3 import TD3

    config = load_config(run_dir)
    path = model_path(run_dir)
    try:
        agent = TD3.load(path, device="cpu")
    except Exception as exc:  # a zip that SB3 cannot read: name the file, not the internals
        raise TaskTuneError(f"{path}: not a Stable-Baselines3 TD3 model ({exc.__class__.__name__})") from None
    return agent, config


def sim_twin(env_id: str) -> str:
    if env_id not in SIM_TWINS:
        raise TaskTuneError(f"--sim: no simulator-backed environment for {env_id}")
    return SIM_TWINS[env_id]


def evaluate(run_dir: Path, episodes: int = 100, seed: int = EVALUATION_SEED, sim: bool = False,
             vision_error: bool | None = None, max_steps: int | None = None, progress: bool = False,
             cell: str = "pybullet", task: Path | None = None, per_episode: bool = False) -> dict[str, Any]:
    """A training run's model on fresh seeded episodes of its environment (or of its twin, every step
    executed in `cell`; a generalist's twin executes `task`, a task file, if given)."""
    config = load_config(run_dir)  # the options are checked before the model loads
    env_id = sim_twin(config.env_id) if sim else config.env_id
    kwargs = dict(config.env_kwargs) | ({"cell": cell} if sim else {})
    if vision_error is not None:
        kwargs["vision_error"] = vision_error
    if task is not None:
        if not sim and sim_twin(env_id) in TASK_FILE_IDS:
            raise TaskTuneError(f"--task {task}: a task file is executed in a cell: add --sim")
        if env_id not in TASK_FILE_IDS:
            raise TaskTuneError(f"--task: {run_dir} ({env_id}) knows only its own task; a task file is "
                                f"executed by a generalist's simulator-backed env ({', '.join(TASK_FILE_IDS)}, "
                                "with --sim)")
        kwargs["task"] = str(task)
    agent, _ = load_run(run_dir)
    report = evaluate_agent(agent, env_id, kwargs, max_steps or config.max_steps, episodes, seed, progress,
                            where=str(run_dir), per_episode=per_episode)
    return report | {"model": str(model_path(run_dir))} | ({"task": str(task)} if task is not None else {})


def evaluate_agent(agent, env_id: str, env_kwargs: dict[str, Any], max_steps: int, episodes: int, seed: int,
                   progress: bool = False, where: str = "the model", per_episode: bool = False) -> dict[str, Any]:
    """Any Stable-Baselines3 agent (ours, RL Zoo's) on `episodes` episodes seeded seed, seed + 1, ...;
    `per_episode` also lists each episode's steps and success."""
    env = gym.make(env_id, max_episode_steps=max_steps, **env_kwargs)
    if env.observation_space.shape != agent.observation_space.shape:
        raise TaskTuneError(f"{where}: the model observes {agent.observation_space.shape}, "
                            f"{env_id} gives {env.observation_space.shape}")
    first = getattr(env.unwrapped, "executions_at_reset", 0)  # a force model's first look costs one execution
    episodes_run = [run_episode(agent, env, seed + episode) for episode in track(range(episodes), "episodes", progress)]
    steps = [first + length for _, length, _ in episodes_run]
    successes = [ok for _, _, ok in episodes_run]
    env.close()
    solved = np.array([s for s, ok in zip(steps, successes) if ok])
    cap = first + max_steps  # a failed episode spent every step it was allowed: counted there
    return {
        "env_id": env_id, "episodes": episodes, "seed": seed,
        "vision_error": env_kwargs.get("vision_error", False),
        "success_rate": float(np.mean(successes)),
        "success_rate_within_5": float(np.mean([ok and s <= 5 for s, ok in zip(steps, successes)])),
        "required_steps_mean": float(solved.mean()) if solved.size else None,
        "required_steps_median": float(np.median(solved)) if solved.size else None,
        "required_steps_max": int(solved.max()) if solved.size else None,
        "step_cap": cap,
        "required_steps_median_counting_failures": float(np.median([s if ok else cap
                                                                    for s, ok in zip(steps, successes)])),
    } | ({"steps": steps, "successes": successes} if per_episode else {})


def run_episode(agent, env, seed: int | None = None) -> tuple[float, int, bool]:
    """One deterministic episode (seeded, or the environment's next): its return, steps and success."""
    obs, _ = env.reset(seed=seed)
    total, steps, done, info = 0.0, 0, False, {}
    while not done:
        action, _ = agent.predict(obs, deterministic=True)
        obs, reward, terminated, truncated, info = env.step(action)
        total, steps, done = total + float(reward), steps + 1, terminated or truncated
    return total, steps, bool(info.get("is_success", False))
