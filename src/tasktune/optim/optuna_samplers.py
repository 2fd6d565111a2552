"""Optuna's TPE and Gaussian-process samplers behind the ask/tell protocol (maximize the reward). Optuna
is imported when a sampler is made, not with the registry (a command that runs BOBYQA does not load it)."""

from __future__ import annotations

import warnings
from functools import cache

from .base import Optimizer


@cache
def _optuna():
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return optuna


class OptunaOptimizer(Optimizer):
    name = "optuna"

    def __init__(self, space, start, seed=0, **options):
        super().__init__(space, start, seed, **options)
        optuna = _optuna()
        self.distributions = {
            n: optuna.distributions.FloatDistribution(float(lo), float(hi))
            for n, lo, hi in zip(space.names, space.low, space.high)
        }
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            self.study = optuna.create_study(direction="maximize", sampler=self.make_sampler())
        self._trials: list = []  # optuna.trial.Trial

    def make_sampler(self):  # pragma: no cover - overridden
        raise NotImplementedError

    def _ask(self, n):
        out = []
        for _ in range(n):
            trial = self.study.ask(self.distributions)
            self._trials.append(trial)
            out.append(self.space.to_vector(trial.params))
        return out

    def _tell_start(self, x, trial):
        self.study.add_trial(_optuna().trial.create_trial(
            params=self.space.to_dict(x), distributions=self.distributions, value=trial.reward))

    def _tell(self, candidates, trials):
        for _, result in zip(candidates, trials):
            self.study.tell(self._trials.pop(0), result.reward)


class TPE(OptunaOptimizer):
    """Tree-structured Parzen estimators; asked for several trials at once, the pending ones count as
    a constant lie (Optuna's constant_liar), so they are not proposed twice."""

    name = "tpe"
    parallel = "batch"

    def __init__(self, space, start, seed=0, n_startup_trials: int = 10, multivariate: bool = True,
                 constant_liar: bool = False):
        super().__init__(space, start, seed, n_startup_trials=n_startup_trials, multivariate=multivariate,
                         constant_liar=constant_liar)

    @classmethod
    def parallel_options(cls, workers: int, dim: int) -> dict:
        return {"constant_liar": True}

    def make_sampler(self):
        return _optuna().samplers.TPESampler(seed=self.seed, **self.options)


class GaussianProcess(OptunaOptimizer):
    """Bayesian optimization with a Gaussian process (Optuna's GPSampler, log EI); asked for several
    trials at once, it conditions each on the running ones (batch Bayesian optimization)."""

    name = "gp"
    parallel = "batch"

    def __init__(self, space, start, seed=0, n_startup_trials: int = 6):
        super().__init__(space, start, seed, n_startup_trials=n_startup_trials)

    def make_sampler(self):
        return _optuna().samplers.GPSampler(seed=self.seed, **self.options)
