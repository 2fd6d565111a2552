"""Train a position model with Stable-Baselines3 TD3: logs, periodic evaluation, checkpoints, resume.

A run directory holds config.yaml (the merged hyperparameters), model.zip (the final model),
best_model.zip (the best periodic evaluation), evaluations.npz, logs/ (CSV and TensorBoard per
session) and checkpoints/ (model and replay buffer), from which an interrupted run resumes.
"""

from __future__ import annotations

import json
import re
import time
from importlib import resources
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import yaml

from ..errors import TaskTuneError

MODELS = ("position", "generic-position")


def load_hyperparameters(model: str, overrides: dict[str, Any] | None = None) -> dict[str, Any]:
    data = yaml.safe_load(resources.files("tasktune.rl").joinpath("hyperparams.yaml").read_text())
    if model not in data or model == "default":
        raise TaskTuneError(f"unknown model '{model}' (known: {', '.join(MODELS)})")
    config = {**data["default"], **data[model], "model": model}
    config.update(overrides or {})
    return config


class RewardOffset(gym.RewardWrapper):
    """Training-side shift of eq. (6): reaching success ends a stream of negative rewards."""

    def __init__(self, env: gym.Env, offset: float):
        super().__init__(env)
        self.offset = offset

    def reward(self, reward):
        return reward + self.offset


def make_env(config: dict[str, Any]):
    """The model's environment as training sees it (the evaluation that picks the best model too,
    so that "best" means fastest to succeed, not longest holding a positive reward)."""
    from stable_baselines3.common.monitor import Monitor

    env = gym.make(config["env_id"], max_steps=config["max_steps"], **config.get("env_kwargs", {}))
    return Monitor(RewardOffset(env, config["reward_offset"]), info_keywords=("is_success",))


def latest_checkpoint(directory: Path) -> tuple[Path, Path | None] | None:
    models = sorted(directory.glob("checkpoints/td3_*_steps.zip"),
                    key=lambda p: int(re.search(r"_(\d+)_steps", p.name).group(1)))
    if not models:
        return None
    model = models[-1]
    steps = re.search(r"_(\d+)_steps", model.name).group(1)
    buffer = directory / "checkpoints" / f"td3_replay_buffer_{steps}_steps.pkl"
    return model, buffer if buffer.is_file() else None


def train(model: str, out: Path, steps: int | None = None, seed: int = 0, progress: bool = True,
          overrides: dict[str, Any] | None = None) -> dict[str, Any]:
    import torch
    from stable_baselines3 import TD3
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback
    from stable_baselines3.common.logger import configure
    from stable_baselines3.common.noise import NormalActionNoise

    TimedEvalCallback = _timed_eval_callback()
    out.mkdir(parents=True, exist_ok=True)
    config_path = out / "config.yaml"
    resume = latest_checkpoint(out)
    if resume is not None and config_path.is_file():
        config = yaml.safe_load(config_path.read_text())
        if steps is not None:
            config["total_timesteps"] = steps
            config_path.write_text(yaml.safe_dump(config, sort_keys=False))
    else:
        config = load_hyperparameters(model, overrides)
        if steps is not None:
            config["total_timesteps"] = steps
        config["seed"] = seed
        config_path.write_text(yaml.safe_dump(config, sort_keys=False))
    torch.set_num_threads(int(config["torch_threads"]))
    env, eval_env = make_env(config), make_env(config)
    env.reset(seed=config["seed"])
    eval_env.reset(seed=config["seed"] + 10_000)
    n_actions = env.action_space.shape[0]
    noise = NormalActionNoise(np.zeros(n_actions), config["action_noise_std"] * np.ones(n_actions))
    if resume is not None:
        agent = TD3.load(resume[0], env=env, device="cpu")
        if resume[1] is not None:
            agent.load_replay_buffer(resume[1])
        agent.action_noise = noise
    else:
        agent = TD3(
            "MlpPolicy", env, learning_rate=config["learning_rate"], buffer_size=config["buffer_size"],
            learning_starts=config["learning_starts"], batch_size=config["batch_size"], tau=config["tau"],
            gamma=config["gamma"], train_freq=config["train_freq"], gradient_steps=config["gradient_steps"],
            policy_delay=config["policy_delay"], action_noise=noise,
            policy_kwargs={"net_arch": list(config["net_arch"])}, seed=config["seed"], device="cpu", verbose=0,
        )
    session = len(list((out / "logs").glob("session_*"))) if (out / "logs").is_dir() else 0
    agent.set_logger(configure(str(out / "logs" / f"session_{session}"), ["csv", "tensorboard"]))
    remaining = int(config["total_timesteps"]) - agent.num_timesteps
    times_path = out / "evaluation_times.json"
    earlier = json.loads(times_path.read_text())[-1][1] if times_path.is_file() else 0.0
    evaluation = TimedEvalCallback(
        eval_env, n_eval_episodes=config["eval_episodes"], eval_freq=config["eval_freq"],
        best_model_save_path=str(out), log_path=str(out), deterministic=True, verbose=0,
        times_path=times_path, earlier=earlier)
    if resume is not None:
        _continue_evaluations(evaluation, out, agent.num_timesteps)
    callbacks = CallbackList([
        evaluation,
        CheckpointCallback(config["checkpoint_freq"], str(out / "checkpoints"), name_prefix="td3",
                           save_replay_buffer=True, verbose=0),
    ])
    started = time.perf_counter()
    if remaining > 0:
        agent.learn(remaining, callback=callbacks, progress_bar=progress, reset_num_timesteps=False,
                    log_interval=10)
    elapsed = time.perf_counter() - started
    agent.save(out / "model.zip")
    summary = learning_summary(out) | {"session_wall_time_s": elapsed, "timesteps": agent.num_timesteps}
    (out / "training_summary.json").write_text(json.dumps(summary, indent=2))
    env.close()
    eval_env.close()
    return summary


def _timed_eval_callback():
    from stable_baselines3.common.callbacks import EvalCallback

    class TimedEvalCallback(EvalCallback):
        """Also records the training wall time of every evaluation (Table 2's learning time);
        `earlier` is the wall time of previous sessions of a resumed run."""

        def __init__(self, *args, times_path: Path, earlier: float, **kwargs):
            super().__init__(*args, **kwargs)
            self.times_path, self.earlier, self.started = times_path, earlier, time.perf_counter()

        def _on_step(self) -> bool:
            evaluating = self.eval_freq > 0 and self.n_calls % self.eval_freq == 0
            keep_going = super()._on_step()
            if evaluating:
                times = json.loads(self.times_path.read_text()) if self.times_path.is_file() else []
                times.append([int(self.num_timesteps), self.earlier + time.perf_counter() - self.started])
                self.times_path.write_text(json.dumps(times))
            return keep_going

    return TimedEvalCallback


def _continue_evaluations(callback, out: Path, upto: int) -> None:
    """A resumed run keeps its earlier evaluations (up to the checkpoint) and its best so far;
    SB3's EvalCallback would otherwise start its history, and its best model, from scratch."""
    path = out / "evaluations.npz"
    if path.is_file():
        data = np.load(path)
        keep = data["timesteps"] <= upto
        callback.evaluations_timesteps = data["timesteps"][keep].tolist()
        callback.evaluations_results = data["results"][keep].tolist()
        callback.evaluations_length = data["ep_lengths"][keep].tolist()
        if "successes" in data:
            callback.evaluations_successes = data["successes"][keep].tolist()
        if keep.any():
            callback.best_mean_reward = float(data["results"][keep].mean(axis=1).max())
    times_path = out / "evaluation_times.json"
    if times_path.is_file():
        times = [t for t in json.loads(times_path.read_text()) if t[0] <= upto]
        times_path.write_text(json.dumps(times))
        callback.earlier = times[-1][1] if times else 0.0


def learning_summary(out: Path) -> dict[str, Any]:
    """Table 2's learning steps: the first evaluation from which every evaluation succeeded fully."""
    path = out / "evaluations.npz"
    if not path.is_file():
        return {"learning_steps": None}
    data = np.load(path)
    steps, successes = data["timesteps"], data["successes"].mean(axis=1) if "successes" in data else None
    if successes is None or len(successes) == 0:
        return {"learning_steps": None}
    learned = None
    for i in range(len(steps)):
        if np.all(successes[i:] >= 1.0):
            learned = int(steps[i])
            break
    times_path = out / "evaluation_times.json"
    times = dict(map(tuple, json.loads(times_path.read_text()))) if times_path.is_file() else {}
    return {"learning_steps": learned, "learning_time_s": times.get(learned),
            "eval_timesteps": steps.tolist(), "eval_success_rate": successes.tolist(),
            "eval_mean_length": data["ep_lengths"].mean(axis=1).tolist()}
