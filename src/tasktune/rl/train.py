"""Train a model with Stable-Baselines3 TD3: logs, periodic evaluation, checkpoints, exact resume.

A run directory holds config.yaml (the hyperparameters), model.zip (the final model),
best_model.zip (the best periodic evaluation), evaluations.npz, evaluation_times.json, logs/
(CSV and TensorBoard per session) and checkpoints/ (the latest complete training state).

Training advances in chunks of `eval_freq` steps; after each chunk the policy is evaluated and
the whole training state is checkpointed: the agent (networks, optimizers, counters, last
observation), the filled part of the replay buffer, the random generators (numpy, torch, Python)
and both environments as they stand, mid-episode included. A run killed at any moment (SIGKILL)
resumes from its last checkpoint and ends with exactly the model an uninterrupted run gives.
"""

from __future__ import annotations

import json
import os
import pickle
import random
import shutil
import time
from functools import partial
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import yaml

from ..errors import TaskTuneError
from ..optim.progress import progress_bar
from . import registration  # noqa: F401  (the ids, for gym.make)
from .demonstrations import demonstrator, learn_from_demonstrations, learn_in_twin, twin
from .evaluate import run_episode
from .hyperparams import Hyperparameters, from_file, load_hyperparameters

CHECKPOINTS = "checkpoints"
LATEST = "LATEST"


def make_env(config: Hyperparameters):
    """The model's environment as training and evaluation see it: the env's own reward, the time
    limit, and SB3's Monitor (episode statistics and the success rate)."""
    from stable_baselines3.common.monitor import Monitor

    env = gym.make(config.env_id, max_episode_steps=config.max_steps, **config.env_kwargs)
    return Monitor(env, info_keywords=("is_success",))


# ---------------------------------------------------------------------------- checkpoints


def _write_atomically(path: Path, data: bytes) -> None:
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _buffer_arrays(buffer) -> dict[str, Any]:
    """The filled part of a replay buffer (preallocated arrays would cost their full size on disk)."""
    size = buffer.buffer_size if buffer.full else buffer.pos
    names = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")
    return {"pos": buffer.pos, "full": buffer.full, **{n: getattr(buffer, n)[:size].copy() for n in names}}


def _restore_buffer(buffer, data: dict[str, Any]) -> None:
    for name, value in data.items():
        if isinstance(value, np.ndarray):
            getattr(buffer, name)[: len(value)] = value
    buffer.pos, buffer.full = data["pos"], data["full"]


def save_checkpoint(out: Path, agent, env, eval_env, progress: dict[str, Any]) -> None:
    import cloudpickle
    import torch

    directory = out / CHECKPOINTS / str(agent.num_timesteps)
    if directory.exists():
        shutil.rmtree(directory)
    directory.mkdir(parents=True)
    agent.save(directory / "agent.zip")
    state = {
        "buffer": _buffer_arrays(agent.replay_buffer),
        "rng": {"numpy": np.random.get_state(), "torch": torch.get_rng_state(), "python": random.getstate()},
        "env": env, "eval_env": eval_env, "progress": progress,
    }
    _write_atomically(directory / "state.pkl", cloudpickle.dumps(state))
    _write_atomically(out / CHECKPOINTS / LATEST, str(agent.num_timesteps).encode())
    for old in (out / CHECKPOINTS).iterdir():
        if old.is_dir() and old.name != str(agent.num_timesteps):
            shutil.rmtree(old)


def latest_checkpoint(out: Path) -> Path | None:
    pointer = out / CHECKPOINTS / LATEST
    if not pointer.is_file():
        return None
    directory = out / CHECKPOINTS / pointer.read_text().strip()
    return directory if (directory / "state.pkl").is_file() else None


def load_checkpoint(directory: Path):
    import torch
    from stable_baselines3 import TD3

    with open(directory / "state.pkl", "rb") as f:
        state = pickle.load(f)
    agent = TD3.load(directory / "agent.zip", env=state["env"], device="cpu", force_reset=False)
    _restore_buffer(agent.replay_buffer, state["buffer"])
    rng = state["rng"]
    np.random.set_state(rng["numpy"])
    torch.set_rng_state(rng["torch"])
    random.setstate(rng["python"])
    return agent, state["env"], state["eval_env"], state["progress"]


# ---------------------------------------------------------------------------- evaluation


def evaluate_policy(agent, eval_env, episodes: int) -> tuple[list[float], list[int], list[bool]]:
    """Deterministic episodes on the evaluation environment, which keeps drawing fresh ones."""
    rewards, lengths, successes = zip(*(run_episode(agent, eval_env) for _ in range(episodes)))
    return list(rewards), list(lengths), list(successes)


def _write_evaluations(out: Path, progress: dict[str, Any]) -> None:
    ev = progress["evaluations"]
    np.savez(out / "evaluations.npz", timesteps=np.array(ev["timesteps"]), results=np.array(ev["results"]),
             ep_lengths=np.array(ev["lengths"]), successes=np.array(ev["successes"]))
    (out / "evaluation_times.json").write_text(json.dumps(ev["times"]))


# ---------------------------------------------------------------------------- training


def _new_run(config: Hyperparameters):
    from stable_baselines3 import TD3
    from stable_baselines3.common.noise import NormalActionNoise
    from stable_baselines3.common.vec_env import DummyVecEnv

    env = DummyVecEnv([lambda: make_env(config)])
    eval_env = make_env(config)
    eval_env.reset(seed=config.seed + 10_000)
    n_actions = env.action_space.shape[0]
    noise = NormalActionNoise(np.zeros(n_actions), config.action_noise_std * np.ones(n_actions))
    agent = TD3(  # seeds Python's, numpy's and torch's generators and the environment
        "MlpPolicy", env, learning_rate=config.learning_rate, buffer_size=config.buffer_size,
        learning_starts=config.learning_starts, batch_size=config.batch_size, tau=config.tau, gamma=config.gamma,
        train_freq=config.train_freq, gradient_steps=config.gradient_steps, policy_delay=config.policy_delay,
        target_policy_noise=config.target_policy_noise, action_noise=noise,
        policy_kwargs={"net_arch": list(config.net_arch)}, seed=config.seed, device="cpu", verbose=0,
    )
    progress = {"evaluations": {"timesteps": [], "results": [], "lengths": [], "successes": [], "times": []},
                "best_mean_reward": -np.inf, "wall_time_s": 0.0, "sessions": []}
    return agent, env, eval_env, progress


def _config(model: str, out: Path, steps: int | None, seed: int | None, overrides: dict[str, Any] | None,
            resuming: bool) -> Hyperparameters:
    """A new run's hyperparameters, or a resumed run's saved ones: a resume may repeat the options
    it was started with, but not change them."""
    path = out / "config.yaml"
    asked = {**(overrides or {}), **({} if seed is None else {"seed": seed})}
    if resuming and path.is_file():
        config = from_file(yaml.safe_load(path.read_text()), str(path))
        if config.model != model:
            raise TaskTuneError(f"{out} holds a training of '{config.model}', not '{model}'")
        wanted = load_hyperparameters(model, asked).model_dump()
        changed = [k for k in asked if wanted[k] != getattr(config, k)]
        if changed:
            raise TaskTuneError(f"{out} resumes with its saved config.yaml: {changed[0]}="
                                f"{getattr(config, changed[0])!r} there, not {wanted[changed[0]]!r}")
    else:
        config = load_hyperparameters(model, asked)
    if steps is not None:
        config = from_file(config.model_dump() | {"total_timesteps": steps}, "--steps")
    path.write_text(yaml.safe_dump(config.model_dump(), sort_keys=False))
    return config


def train(model: str, out: Path, steps: int | None = None, seed: int | None = None, progress: bool = True,
          overrides: dict[str, Any] | None = None) -> dict[str, Any]:
    import torch
    from stable_baselines3.common.logger import configure

    out.mkdir(parents=True, exist_ok=True)
    checkpoint = latest_checkpoint(out)
    config = _config(model, out, steps, seed, overrides, resuming=checkpoint is not None)
    torch.set_num_threads(config.torch_threads)
    if checkpoint is not None:
        agent, env, eval_env, state = load_checkpoint(checkpoint)
    else:
        agent, env, eval_env, state = _new_run(config)
    session = len(state["sessions"])
    state["sessions"].append(int(agent.num_timesteps))  # where this session's logs start
    (out / "sessions.json").write_text(json.dumps(state["sessions"]))
    agent.set_logger(configure(str(out / "logs" / f"session_{session}"), ["csv", "tensorboard"]))
    started = time.perf_counter()
    with _progress_bar(config.total_timesteps, agent.num_timesteps, progress) as bar:
        lookup = demonstrator(env) if agent.num_timesteps < config.demonstrations else None
        in_twin = config.demonstrations + config.twin_demonstrations  # where the twin's demonstrations end
        twin_env = twin(config) if agent.num_timesteps < in_twin and config.twin_demonstrations else None
        while agent.num_timesteps < config.total_timesteps:
            chunk_start = time.perf_counter()
            showing = agent.num_timesteps < config.demonstrations  # the recording read backwards shows first
            twinned = not showing and agent.num_timesteps < in_twin  # then the PyBullet twin
            end = config.demonstrations if showing else in_twin if twinned else config.total_timesteps
            chunk = min(config.eval_freq, end - agent.num_timesteps)
            if showing:
                learn_from_demonstrations(agent, env, lookup, state.setdefault("demonstrations", {}), chunk,
                                          config.action_noise_std, config.cloning_steps, config.batch_size,
                                          config.seed)
            elif twinned:
                learn_in_twin(agent, twin_env, state.setdefault("twin", {}), chunk, config.action_noise_std,
                              config.cloning_steps, config.batch_size, config.seed)
            else:
                if config.learning_rate_final is not None:
                    agent.lr_schedule = partial(_chunk_learning_rate, config, agent.num_timesteps + chunk)
                agent.learn(chunk, callback=bar.callback(), reset_num_timesteps=False, log_interval=10)
            bar.progress.update(bar.task, completed=agent.num_timesteps)
            _evaluate_and_checkpoint(out, agent, env, eval_env, state, config, chunk_start, kept=twinned)
        if twin_env is not None:
            twin_env.close()
    elapsed = time.perf_counter() - started
    agent.save(out / "model.zip")
    summary = learning_summary(out) | {"session_wall_time_s": elapsed, "timesteps": int(agent.num_timesteps)}
    (out / "training_summary.json").write_text(json.dumps(summary, indent=2))
    cost = getattr(eval_env.unwrapped, "simulation_cost", None)
    if cost is not None:
        (out / "data.json").write_text(json.dumps(cost(), indent=2))
    env.close()
    eval_env.close()
    return summary


def _chunk_learning_rate(config: Hyperparameters, chunk_end: int, progress_remaining: float) -> float:
    """The training's linear learning-rate schedule over total_timesteps, as one learn() call sees it:
    SB3's progress there is 1 - num_timesteps / chunk_end."""
    done = (1.0 - progress_remaining) * chunk_end / config.total_timesteps
    return config.learning_rate + min(done, 1.0) * (config.learning_rate_final - config.learning_rate)


def _evaluate_and_checkpoint(out: Path, agent, env, eval_env, state: dict[str, Any], config: Hyperparameters,
                             chunk_start: float, kept: bool = False) -> None:
    """After a chunk of learning: the periodic evaluation, the best model, and the checkpoint. A `kept`
    chunk's model is the best whatever its evaluation: the fictitious environment cannot judge what the
    PyBullet twin taught (its histories are what the twin corrects)."""
    rewards, lengths, successes = evaluate_policy(agent, eval_env, config.eval_episodes)
    state["wall_time_s"] += time.perf_counter() - chunk_start
    ev = state["evaluations"]
    for key, value in (("timesteps", int(agent.num_timesteps)), ("results", rewards),
                       ("lengths", lengths), ("successes", successes)):
        ev[key].append(value)
    ev["times"].append([int(agent.num_timesteps), state["wall_time_s"]])
    if kept or np.mean(rewards) > state["best_mean_reward"]:
        state["best_mean_reward"] = float(np.mean(rewards))
        agent.save(out / "best_model.zip")
    _write_evaluations(out, state)
    save_checkpoint(out, agent, env, eval_env, state)


class _progress_bar:
    """A rich progress bar over the whole run (all chunks and sessions), with an ETA."""

    def __init__(self, total: int, done: int, enabled: bool):
        self.progress = progress_bar("learning steps", enabled)
        self.task = self.progress.add_task("train", total=total, completed=done)

    def __enter__(self):
        self.progress.__enter__()
        return self

    def __exit__(self, *exc):
        self.progress.__exit__(*exc)

    def callback(self):
        from stable_baselines3.common.callbacks import BaseCallback

        bar = self

        class Advance(BaseCallback):
            def _on_step(self) -> bool:
                bar.progress.update(bar.task, completed=self.num_timesteps)
                return True

        return Advance()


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
