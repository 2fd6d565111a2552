"""A trained model as an optimizer: it proposes the next parameters from its action on the observation
of the last execution, so RL models and training-free optimizers meet in one benchmark.

The observation is built by the model's own environment class, so the model sees what it saw in
training: a position model the parameters and the positions they produce; a force model also the
wrist force/torque history that the last execution measured in PyBullet. The reward it never sees.
"""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np

from ..errors import TaskTuneError
from ..optim.base import Optimizer
from .baselines import NearestRecordedPolicy
from .evaluate import load_run
from .hyperparams import load_hyperparameters


class PolicyOptimizer(Optimizer):
    """Sequential: execute, then move the model's parameters by its action (scaled by δmax)."""

    name = "rl"
    required_options = ("model",)
    default_mode = "joint"  # it proposes all of its parameters at once, as trained

    def __init__(self, space, start, seed=0, model: str | None = None):
        if model is None:
            raise TaskTuneError("the rl optimizer needs a trained model: --model RUN_DIR")
        super().__init__(space, start, seed, model=str(model))
        self.agent, self.env = self._policy(str(model))
        self.controlled = list(self.env.space.names)
        missing = [n for n in self.controlled if n not in space.names]
        if missing:
            raise TaskTuneError(f"the model {model} tunes {', '.join(self.controlled)} together; "
                                f"{', '.join(missing)} are not being tuned here (use --mode joint)")
        if tuple(self.agent.observation_space.shape) != tuple(self.env.observation_space.shape):
            env_id = getattr(self.env.spec, "id", "its environment")
            raise TaskTuneError(f"{model}: the model observes {self.agent.observation_space.shape}, "
                                f"{env_id} gives {self.env.observation_space.shape}")
        self.uses_forces = bool(getattr(self.env, "uses_forces", False))
        self.index = [space.names.index(n) for n in self.controlled]
        self.current = self.start.copy()
        self.last_forces = None

    @staticmethod
    def _policy(model: str):
        """The agent and the environment that builds its observations."""
        agent, config = load_run(Path(model))
        return agent, gym.make(config.env_id, **config.env_kwargs).unwrapped

    def for_task(self, task) -> None:
        """A generalist model observes the part it tunes: its environment is told the task (the others know
        only their own)."""
        if hasattr(self.env, "use_task"):
            self.env.use_task(task, task.name)

    def _ask(self, n):
        values = self.space.to_dict(self.current)
        observation = self.env.observation_for(values, self.last_forces)
        action, _ = self.agent.predict(observation, deterministic=True)
        proposal = self.current.copy()
        proposal[self.index] += np.clip(action, -1, 1) * self.env.space.delta_max
        return [np.clip(proposal, self.space.low, self.space.high)]

    def _tell_start(self, x, trial):
        self._tell([x], [trial])

    def _tell(self, candidates, trials):
        self.current = np.asarray(candidates[-1], dtype=float).copy()
        self.last_forces = trials[-1].forces

    def close(self) -> None:
        self.env.close()


class NearestRecordedOptimizer(PolicyOptimizer):
    """A force model's recording read backwards as an optimizer, with no training: each execution's
    wrench history is matched to the nearest recorded one, whose offset it corrects (baselines.py).
    Its model option names a force model of rl/hyperparams.yaml: `nearest@insertion-forces`."""

    name = "nearest"

    @staticmethod
    def _environment(model: str):
        """The settings of the force model named `model` in rl/hyperparams.yaml, and its environment."""
        config = load_hyperparameters(model)
        return config, gym.make(config.env_id, **config.env_kwargs).unwrapped

    @classmethod
    def model_files(cls, model: str) -> list[str]:
        """What its proposals depend on: the recordings its environment reads (by their bytes), and its
        environment's settings in rl/hyperparams.yaml (by their text), never only the name."""
        config, env = cls._environment(model)
        try:
            recordings = [str(path) for path in env.recordings()] if hasattr(env, "recordings") else []
        finally:
            env.close()
        return [*recordings, f"{model}: {config.env_id} {json.dumps(config.env_kwargs, sort_keys=True)}"]

    @classmethod
    def _policy(cls, model: str):
        _, env = cls._environment(model)
        try:
            return NearestRecordedPolicy(env), env
        except ValueError as exc:
            env.close()
            raise TaskTuneError(f"nearest@{model}: {exc}") from None
