"""Random search around the operator's guess: uniform in start +- radius * delta_max, within bounds."""

from __future__ import annotations

import numpy as np

from .base import Optimizer


class RandomSearch(Optimizer):
    name = "random"
    parallel = "batch"

    def __init__(self, space, start, seed=0, radius: float = 2.0):
        super().__init__(space, start, seed, radius=radius)
        self.low = np.maximum(space.low, self.start - radius * space.delta_max)
        self.high = np.minimum(space.high, self.start + radius * space.delta_max)

    def _ask(self, n):
        return [self.rng.uniform(self.low, self.high) for _ in range(n)]

    def _tell(self, candidates, trials):
        pass
