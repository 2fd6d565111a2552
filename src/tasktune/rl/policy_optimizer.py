"""A trained position model as an optimizer: it proposes the next parameters from its action on
the current observation, so RL models and training-free optimizers meet in one benchmark."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import TaskTuneError
from ..optim.base import Optimizer
from .envs import PARAMETER_NAMES, PositionEnv


class PolicyOptimizer(Optimizer):
    """Sequential: execute, then move by the policy's action (scaled by delta_max) from there.

    The observation is the environment's own (the parameters and the positions they produce), so
    the model sees what it saw in training; the reward it cannot see, as in training.
    """

    name = "rl"
    required_options = ("model",)
    default_mode = "joint"  # it proposes all six parameters at once, as trained

    def __init__(self, space, start, seed=0, model: str | None = None):
        if model is None:
            raise TaskTuneError("the rl optimizer needs a trained model: --model RUN_DIR")
        super().__init__(space, start, seed, model=str(model))
        if tuple(space.names) != PARAMETER_NAMES:
            raise TaskTuneError(f"the rl optimizer tunes {', '.join(PARAMETER_NAMES)} together (use --mode joint)")
        from .evaluate import load_run

        self.agent, config = load_run(Path(model))
        self.env = PositionEnv(vision_error=config.env_kwargs.get("vision_error", False))
        self.current = self.start.copy()

    def _ask(self, n):
        self.env.params = self.current.copy()
        action, _ = self.agent.predict(self.env.observe(), deterministic=True)
        proposal = self.current + np.clip(action, -1, 1) * self.space.delta_max
        return [np.clip(proposal, self.space.low, self.space.high)]

    def _tell_start(self, x, trial):
        self.current = x.copy()

    def _tell(self, candidates, trials):
        self.current = np.asarray(candidates[-1], dtype=float).copy()
