"""CMA-ES (the `cma` package) in coordinates scaled by delta_max and centred on the start. `cma` (which
imports matplotlib and scipy.stats) is imported when a CMA-ES is made, not with the registry, so that a
command that runs another optimizer does not pay for it."""

from __future__ import annotations

import numpy as np

from .base import Optimizer


class CMAES(Optimizer):
    """Asks whole generations; a batch smaller than the population is served from the current one."""

    name = "cma"
    parallel = "batch"

    @classmethod
    def parallel_options(cls, workers: int, dim: int) -> dict:
        """A population that is a multiple of the workers, at least CMA-ES's default 4 + 3 ln n."""
        default = 4 + int(3 * np.log(dim))
        return {"popsize": int(np.ceil(default / workers) * workers)}

    def __init__(self, space, start, seed=0, sigma0: float = 1.0, popsize: int | None = None):
        super().__init__(space, start, seed, sigma0=sigma0, popsize=popsize)
        self.scale = space.delta_max
        lower = (space.low - self.start) / self.scale
        upper = (space.high - self.start) / self.scale
        opts = {"seed": self.seed + 1, "bounds": [lower.tolist(), upper.tolist()], "verbose": -9}
        if popsize:
            opts["popsize"] = popsize
        # cma reads seed 0 as "random": the offset keeps every run reproducible. cma draws from
        # numpy's global generator; it gets a private state so interleaved optimizers stay apart.
        import cma

        outside = np.random.get_state()
        self.es = cma.CMAEvolutionStrategy(np.zeros(space.dim), sigma0, opts)
        self._np_state = np.random.get_state()
        np.random.set_state(outside)
        self._generation: list[np.ndarray] = []  # scaled solutions not yet handed out
        self._asked: list[np.ndarray] = []  # handed out, waiting for results
        self._results: list[tuple[np.ndarray, float]] = []

    def to_params(self, z: np.ndarray) -> np.ndarray:
        return self.start + self.scale * z

    def _ask(self, n):
        if not self._generation and not self._asked:
            outside = np.random.get_state()
            np.random.set_state(self._np_state)
            try:
                self._generation = [np.asarray(z) for z in self.es.ask()]
            finally:
                self._np_state = np.random.get_state()
                np.random.set_state(outside)
        if not self._generation:  # the rest of this generation is still being executed
            raise RuntimeError("tell the outstanding CMA-ES candidates before asking again")
        out, self._generation = self._generation[:n], self._generation[n:]
        self._asked += out
        return [self.to_params(z) for z in out]

    def _tell_start(self, x, trial):
        """The start is the initial mean; CMA-ES learns from its own generations only."""

    def _tell(self, candidates, trials):
        for trial in trials:
            self._results.append((self._asked.pop(0), -trial.reward))  # cma minimizes
        if not self._generation and not self._asked and self._results:
            solutions, values = zip(*self._results)
            self.es.tell(list(solutions), list(values))
            self._results = []

    def ask_size(self) -> int:
        return self.es.popsize
