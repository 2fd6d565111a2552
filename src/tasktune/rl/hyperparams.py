"""Typed hyperparameters of the TD3 models, validated like task files: hyperparams.yaml has a
default block and one block per model (as in rl-baselines3-zoo); `--set KEY=VALUE` overrides a
field, and an unknown or mistyped field is a one-line error."""

from __future__ import annotations

from importlib import resources
from typing import Any, Iterable

import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    NonNegativeFloat,
    NonNegativeInt,
    PositiveFloat,
    PositiveInt,
    ValidationError,
    model_validator,
)

from ..errors import TaskTuneError


class Hyperparameters(BaseModel):
    """Everything that determines a training run (saved next to the model as config.yaml)."""

    model_config = ConfigDict(extra="forbid")

    model: str
    env_id: str
    env_kwargs: dict[str, Any] = {}
    seed: int = 0
    total_timesteps: PositiveInt
    max_steps: PositiveInt = 20  # the episode's time limit (gym's max_episode_steps)
    learning_rate: PositiveFloat
    # None keeps learning_rate throughout; a value makes it fall linearly to this at total_timesteps, so
    # that the last evaluations judge a policy that has stopped moving
    learning_rate_final: NonNegativeFloat | None = None
    buffer_size: PositiveInt
    learning_starts: NonNegativeInt
    batch_size: PositiveInt
    tau: float = Field(gt=0.0, le=1.0)
    gamma: float = Field(ge=0.0, le=1.0)
    train_freq: PositiveInt
    gradient_steps: int = Field(ge=-1)
    policy_delay: PositiveInt
    action_noise_std: NonNegativeFloat  # Gaussian exploration noise, in action units ([-1, 1])
    target_policy_noise: NonNegativeFloat = 0.2  # TD3's target smoothing noise (SB3's default), in action units
    net_arch: list[PositiveInt] = Field(min_length=1)
    eval_freq: PositiveInt  # learning steps between evaluations (and checkpoints)
    eval_episodes: PositiveInt
    torch_threads: PositiveInt = 1
    # learning from the recording read backwards (rl/demonstrations.py): executions of its proposals
    # first (learning steps like any other), in chunks of eval_freq, each followed by cloning_steps
    # behaviour-cloning gradient steps of the actor on all the demonstrations so far
    demonstrations: NonNegativeInt = 0
    cloning_steps: NonNegativeInt = 0
    # then executions of the actor's own noisy proposals in the env's PyBullet twin, each state labelled
    # with the correction the twin knows (it drew the errors), the actor cloned on them after each chunk:
    # what the recording cannot teach, how the simulator's histories differ from it
    twin_demonstrations: NonNegativeInt = 0

    @model_validator(mode="after")
    def _demonstrations_fit(self):
        shown = self.demonstrations + self.twin_demonstrations
        if shown > self.total_timesteps:
            twin = f" + twin_demonstrations ({self.twin_demonstrations})" if self.twin_demonstrations else ""
            raise ValueError(f"demonstrations ({self.demonstrations}){twin} exceed total_timesteps "
                             f"({self.total_timesteps})")
        if self.cloning_steps and not shown:
            raise ValueError("cloning_steps needs demonstrations to clone")
        if self.twin_demonstrations and not self.cloning_steps:
            raise ValueError("twin_demonstrations needs cloning_steps to learn from them")
        return self


def _blocks() -> dict[str, Any]:
    return yaml.safe_load(resources.files("tasktune.rl").joinpath("hyperparams.yaml").read_text())


def model_blocks() -> dict[str, Any]:
    """Every model's block as hyperparams.yaml writes it (the defaults not merged in): the report's Table 1."""
    return {name: block for name, block in _blocks().items() if name != "default"}


def model_names() -> list[str]:
    return list(model_blocks())


def _validated(data: dict[str, Any], where: str) -> Hyperparameters:
    try:
        return Hyperparameters.model_validate(data)
    except ValidationError as exc:
        first = exc.errors()[0]
        field = ".".join(str(p) for p in first["loc"])
        message = "unknown hyperparameter" if first["type"] == "extra_forbidden" else first["msg"]
        message = message.removeprefix("Value error, ")  # a check across fields names them itself
        raise TaskTuneError(f"{where}: {field}: {message}" if field else f"{where}: {message}") from None


def load_hyperparameters(model: str, overrides: dict[str, Any] | None = None) -> Hyperparameters:
    blocks = _blocks()
    if model not in blocks or model == "default":
        raise TaskTuneError(f"unknown model '{model}' (known: {', '.join(model_names())})")
    data = {**blocks["default"], **blocks[model], "model": model}
    base = _validated(data, "hyperparams.yaml")
    return _validated(base.model_dump() | dict(overrides or {}), "--set") if overrides else base


def parse_overrides(model: str, items: Iterable[str]) -> dict[str, Any]:
    """KEY=VALUE strings (values in YAML syntax), checked against the model's hyperparameters."""
    overrides: dict[str, Any] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise TaskTuneError(f"--set: expected KEY=VALUE, got '{item}'")
        try:
            overrides[key.strip()] = yaml.safe_load(value)
        except yaml.YAMLError:
            raise TaskTuneError(f"--set: {key.strip()}: '{value}' is not a value") from None
    load_hyperparameters(model, overrides)  # validates
    return overrides


def from_file(data: Any, where: str) -> Hyperparameters:
    """A saved config.yaml (a run directory's)."""
    if not isinstance(data, dict):
        raise TaskTuneError(f"{where}: not a mapping of hyperparameters")
    return _validated(data, where)
