"""Policies that learned nothing, to show how hard an environment is: one that proposes no correction
(the zero action: the programmed parameters, or the last proposal, again), one that proposes uniformly
at random, and, for a force model's environment, the recording read backwards (the recorded point whose
history is nearest to the one just felt is taken for the offset). They answer `predict` as a
Stable-Baselines3 agent does, so the same episode loop (evaluate.evaluate_agent) measures them and the
trained models alike."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from .force_envs import COMPOSED, IN_HAND, ForceEnv
from .generic_force_env import GenericInsertionForcesEnv
from .in_hand import InHand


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


def reads_one_recording(env) -> bool:
    """A force model's environment of one recording (not the generalist's many): one it can be read backwards."""
    return isinstance(env.unwrapped, ForceEnv) and not isinstance(env.unwrapped, GenericInsertionForcesEnv)


class NearestRecordedPolicy(ZeroPolicy):
    """The training-free inversion of the recording a force model learns from: the features of every
    recorded point, noise-free, as the model would observe them; the nearest to those observed is taken
    for the offset, and the move to the recording's success centre is proposed. Each phase is read from
    the recording it comes from (a composed peg-in-hole: the grasp's and the insertion's, at 1 mm; in-hand:
    the insertion's of every member of the in-hand family, read as one table of relative offsets)."""

    def __init__(self, env, seed: int = 0):
        super().__init__(env)
        self.env = env.unwrapped
        if not reads_one_recording(env):
            raise ValueError("the nearest recorded history needs a force model's environment of one recording")
        u = self.env
        peg_in_hole = u.field.header.kind == "peg-in-hole" and u.source in COMPOSED
        self.in_hand = InHand(u.task_name, held=u.source == IN_HAND) if peg_in_hole else None
        tables = [(u.field, u.field.grid.offsets())] if self.in_hand is None else \
            [(self.in_hand.grasp, self.in_hand.grasp.grid.offsets())] + self.in_hand.insertion_tables()
        size = 6 * u.history_length + 1
        by_phases: dict[tuple, list] = {}  # the tables of the same phases read as one (the in-hand family)
        for field, offsets in tables:
            by_phases.setdefault(tuple(field.phases), []).append((offsets, self._features(field, field.grid.offsets())))
        self.tables = []  # (the feature indices of the tables' phases, their offsets, their features)
        for phases, parts in by_phases.items():
            columns = np.concatenate([np.arange(k * size, (k + 1) * size) for k, phase in enumerate(u.field.phases)
                                      if phase in phases])
            self.tables.append((columns, np.concatenate([o for o, _ in parts]),
                                np.concatenate([f for _, f in parts])[:, columns]))

    def _features(self, field, offsets) -> np.ndarray:
        """The features of every offset's lookup as the env computes them, phases the field does not
        hold left at zero."""
        u = self.env
        histories, durations = field.at(offsets)
        n = len(offsets)
        zeros = {p: np.zeros((n, u.field.length, 6)) for p in u.field.phases}
        return u.features(zeros | histories, {p: np.zeros(n) for p in u.field.phases} | durations)

    def predict(self, obs, deterministic: bool = True):
        felt = self.env.observed_features(obs)
        nearest = [offsets[np.argmin(((features - felt[columns]) ** 2).sum(axis=1))]
                   for columns, offsets, features in self.tables]
        offset = nearest[0] if self.in_hand is None else self.in_hand.join(*nearest)
        action = (self.env.correct - offset) / self.env.space.delta_max
        return np.clip(action, -1.0, 1.0).astype(self.action_space.dtype), None


BASELINES = {"zero": ZeroPolicy, "random": RandomPolicy}
