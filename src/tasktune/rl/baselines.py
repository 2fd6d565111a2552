"""Policies that learned nothing, to show how hard an environment is: one that proposes no correction
(the zero action: the programmed parameters, or the last proposal, again) and one that proposes
uniformly at random. They answer `predict` as a Stable-Baselines3 agent does, so the same episode
loop (evaluate.evaluate_agent) measures them and the trained models alike."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces


class ZeroPolicy:
    def __init__(self, observation_space: spaces.Box, action_space: spaces.Box, seed: int = 0):
        self.observation_space, self.action_space = observation_space, action_space

    def predict(self, obs, deterministic: bool = True):
        return np.zeros(self.action_space.shape, dtype=self.action_space.dtype), None


class RandomPolicy(ZeroPolicy):
    def __init__(self, observation_space: spaces.Box, action_space: spaces.Box, seed: int = 0):
        super().__init__(observation_space, action_space)
        self.action_space = spaces.Box(action_space.low, action_space.high, dtype=action_space.dtype, seed=seed)

    def predict(self, obs, deterministic: bool = True):
        return self.action_space.sample(), None


BASELINES = {"zero": ZeroPolicy, "random": RandomPolicy}
