"""Random search around the operator's guess: uniform in start +- radius * delta_max, within bounds.

The k-th candidate is drawn from its own stream (seed, k): asked ahead in a batch and cut at the
first success, the run is the one a one-at-a-time search makes."""

from __future__ import annotations

import numpy as np

from .base import Optimizer


class RandomSearch(Optimizer):
    name = "random"
    parallel = "batch"
    feedback_free = True

    def __init__(self, space, start, seed=0, radius: float = 2.0):
        super().__init__(space, start, seed, radius=radius)
        self.low = np.maximum(space.low, self.start - radius * space.delta_max)
        self.high = np.minimum(space.high, self.start + radius * space.delta_max)

    def _ask(self, n):
        told = len(self.history)
        return [np.random.default_rng([self.seed, told + i]).uniform(self.low, self.high) for i in range(n)]

    def _tell(self, candidates, trials):
        pass
