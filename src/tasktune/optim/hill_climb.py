"""The TOF hill climber (Algorithm 1, equations 1-5) and the variants of Table 3.

Algorithm 1: per parameter, choose increase / keep / decrease with probability variables
P(v_i), P(v_eq), P(v_d) (eqs. 2-4), move from the best parameters found so far by
delta_max * rand[0:1] (eq. 1), execute, and update the probabilities of the actions performed
with eq. (5): raised when the reward improved on the previous one, lowered otherwise.

The paper names the variants but gives no formulas; these are ours, with their constants exposed:

- Algorithm 2, adaptive search area: the step is scale * delta_max; the scale grows by `grow`
  when an execution improves the best reward and shrinks by `shrink` otherwise, within
  [`min_scale`, `max_scale`] (a (1+1)-ES-style success rule).
- Algorithm 3, recency: eq. (5) with the weight 1/k replaced by a constant `alpha`, so the
  probabilities are exponentially weighted averages in which recent rewards weigh more.
- Algorithm 4: both.

A probability is kept above `min_probability`: under eq. (5) one unlucky first move sets it to
0 and, with r_v = rand[0:P_s], that move could never be chosen again.
"""

from __future__ import annotations

import numpy as np

from .base import Optimizer, Trial

INCREASE, KEEP, DECREASE = 0, 1, 2


def select_actions(probabilities: np.ndarray, draws: np.ndarray) -> np.ndarray:
    """Eqs. (2)-(4): draws are rand[0:1] per parameter, scaled to r_v = rand[0:P_s]."""
    p_i, p_eq = probabilities[:, INCREASE], probabilities[:, KEEP]
    r_v = draws * probabilities.sum(axis=1)
    return np.where(r_v < p_i, INCREASE, np.where(r_v < p_i + p_eq, KEEP, DECREASE))


def modify_parameters(best: np.ndarray, actions: np.ndarray, step: np.ndarray, draws: np.ndarray) -> np.ndarray:
    """Eq. (1): p_k = p_b +- step * rand[0:1], or p_b."""
    sign = np.select([actions == INCREASE, actions == DECREASE], [1.0, -1.0], 0.0)
    return best + sign * step * draws


def update_probabilities(probabilities: np.ndarray, actions: np.ndarray, improved: bool, weight: float) -> np.ndarray:
    """Eq. (5) for the actions performed, with weight 1/k (or a constant for the recency variant)."""
    updated = probabilities.copy()
    rows = np.arange(len(actions))
    updated[rows, actions] = probabilities[rows, actions] * (1.0 - weight) + (weight if improved else 0.0)
    return updated


class HillClimber(Optimizer):
    """TOF Algorithm 1; `adaptive` gives Algorithm 2, `recency` Algorithm 3, both Algorithm 4."""

    name = "hill-climb"
    defaults = dict(adaptive=False, recency=False, alpha=0.3, grow=1.5, shrink=0.85,
                    min_scale=0.05, max_scale=2.0, min_probability=0.05)

    def __init__(self, space, start, seed=0, **options):
        unknown = set(options) - set(self.defaults)
        if unknown:
            raise ValueError(f"unknown hill-climber options: {sorted(unknown)}")
        super().__init__(space, start, seed, **{**self.defaults, **options})
        o = self.options
        self.adaptive, self.recency = o["adaptive"], o["recency"]
        self.probabilities = np.full((space.dim, 3), 1.0 / 3.0)
        self.scale = 1.0
        self.k = 0  # iteration number of eq. (5)
        self.p_best = self.start.copy()
        self.r_best = -np.inf
        self.r_previous = -np.inf  # R_o
        self._moves: list[np.ndarray] = []

    def _ask(self, n: int) -> list[np.ndarray]:
        candidates = []
        for _ in range(n):
            actions = select_actions(self.probabilities, self.rng.random(self.space.dim))
            step = self.scale * self.space.delta_max
            candidates.append(modify_parameters(self.p_best, actions, step, self.rng.random(self.space.dim)))
            self._moves.append(actions)
        return candidates

    def _tell_start(self, x: np.ndarray, trial: Trial) -> None:
        self.p_best, self.r_best, self.r_previous = x.copy(), trial.reward, trial.reward

    def _tell(self, candidates, trials) -> None:
        o = self.options
        for x, trial in zip(candidates, trials):
            actions = self._moves.pop(0)
            self.k += 1
            improved = trial.reward > self.r_previous
            weight = o["alpha"] if self.recency else 1.0 / self.k
            self.probabilities = np.maximum(
                update_probabilities(self.probabilities, actions, improved, weight), o["min_probability"]
            )
            if trial.reward > self.r_best:
                self.p_best, self.r_best = x.copy(), trial.reward
                if self.adaptive:
                    self.scale = min(o["max_scale"], self.scale * o["grow"])
            elif self.adaptive:
                self.scale = max(o["min_scale"], self.scale * o["shrink"])
            self.r_previous = trial.reward


class BatchHillClimber(HillClimber):
    """Our extension, for N executions in flight (not in the paper): each iteration draws N
    candidates around p_best with eqs. (1)-(4) from the same probabilities, executes them together,
    and updates eq. (5) from each of them, an improvement meaning a reward above the previous
    iteration's best (R_o). k counts iterations, so 1/k weighs a batch like one faithful step.
    With N = 1 it is Algorithm 1."""

    name = "hill-climb-batch"
    parallel = "batch"

    def __init__(self, space, start, seed=0, **options):
        super().__init__(space, start, seed, **options)
        self._batch: list[tuple[np.ndarray, Trial]] = []

    def _ask(self, n: int) -> list[np.ndarray]:
        self._expected = n
        return super()._ask(n)

    def _tell(self, candidates, trials) -> None:
        self._batch += list(zip(candidates, trials))
        if len(self._batch) < getattr(self, "_expected", 1):
            return  # the rest of the iteration's candidates are still being executed
        o = self.options
        self.k += 1
        weight = o["alpha"] if self.recency else 1.0 / self.k
        best_x, best_trial = max(self._batch, key=lambda pair: pair[1].reward)
        for x, trial in self._batch:
            actions = self._moves.pop(0)
            improved = trial.reward > self.r_previous
            self.probabilities = np.maximum(
                update_probabilities(self.probabilities, actions, improved, weight), o["min_probability"])
        if best_trial.reward > self.r_best:
            self.p_best, self.r_best = best_x.copy(), best_trial.reward
        self.r_previous = best_trial.reward
        self._batch = []
