"""Policies that learned nothing, to show how hard an environment is: one that proposes no correction
(the zero action: the programmed parameters, or the last proposal, again), one that proposes uniformly
at random, and, for a force model's environment, the recording read backwards (the recorded point whose
history is nearest to the one just felt is taken for the offset). They answer `predict` as a
Stable-Baselines3 agent does, so the same episode loop (evaluate.evaluate_agent) measures them and the
trained models alike."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from .force_envs import ForceEnv, InHand
from .generic_force_env import GenericInsertionForcesEnv


class ZeroPolicy:
    def __init__(self, env, seed: int = 0):
        self.observation_space, self.action_space = env.observation_space, env.action_space

    def predict(self, obs, deterministic: bool = True):
        return np.zeros(self.action_space.shape, dtype=self.action_space.dtype), None


class RandomPolicy(ZeroPolicy):
    def __init__(self, env, seed: int = 0):
        super().__init__(env)
        space = env.action_space
        self.action_space = spaces.Box(space.low, space.high, dtype=space.dtype, seed=seed)

    def predict(self, obs, deterministic: bool = True):
        return self.action_space.sample(), None


class NearestRecordedPolicy(ZeroPolicy):
    """The training-free inversion of the recording a force model learns from: the features of every
    recorded point, noise-free, as the model would observe them; the nearest to those observed is taken
    for the offset, and the move to the recording's success centre is proposed. Each phase is read from
    the recording it comes from (a composed peg-in-hole: the grasp's and the insertion's, at 1 mm)."""

    def __init__(self, env, seed: int = 0):
        super().__init__(env)
        self.env = env.unwrapped
        if not isinstance(self.env, ForceEnv) or isinstance(self.env, GenericInsertionForcesEnv):
            raise ValueError("the nearest recorded history needs a force model's environment of one recording")
        u = self.env
        self.in_hand = InHand(u.task_name) if u.field.header.kind == "peg-in-hole" and u.source == "composed" \
            else None
        fields = [u.field] if self.in_hand is None else [self.in_hand.grasp, self.in_hand.insertion]
        size = 6 * u.history_length + 1
        self.tables = []  # (the feature indices of the field's phases, its grid's offsets, their features)
        for field in fields:
            columns = np.concatenate([np.arange(k * size, (k + 1) * size) for k, phase in enumerate(u.field.phases)
                                      if phase in field.phases])
            offsets = field.grid.offsets()
            features = np.array([self._features(field(o)) for o in offsets])[:, columns]
            self.tables.append((columns, offsets, features))

    def _features(self, lookup) -> np.ndarray:
        """A lookup's features as the env computes them, phases it does not hold left at zero."""
        u = self.env
        zeros = {p: np.zeros((u.field.length, 6)) for p in u.field.phases}
        return u.features(zeros | lookup.histories, dict.fromkeys(u.field.phases, 0.0) | lookup.durations)

    def predict(self, obs, deterministic: bool = True):
        felt = self.env.observed_features(obs)
        nearest = [offsets[np.argmin(((features - felt[columns]) ** 2).sum(axis=1))]
                   for columns, offsets, features in self.tables]
        offset = nearest[0] if self.in_hand is None else self.in_hand.join(*nearest)
        action = (self.env.correct - offset) / self.env.space.delta_max
        return np.clip(action, -1.0, 1.0).astype(self.action_space.dtype), None


BASELINES = {"zero": ZeroPolicy, "random": RandomPolicy}
