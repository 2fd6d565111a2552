"""Optimizer names as the CLI and the benchmark know them."""

from __future__ import annotations

from functools import partial

from ..errors import TaskTuneError
from .bobyqa import BOBYQA
from .cmaes import CMAES
from .hill_climb import HillClimber
from .optuna_samplers import TPE, GaussianProcess
from .random_search import RandomSearch

def _policy(space, start, seed, **options):
    from ..rl.policy_optimizer import PolicyOptimizer  # imports torch: only when asked for

    return PolicyOptimizer(space, start, seed, **options)


OPTIMIZERS = {
    "hill-climb": partial(HillClimber),
    "hill-climb-adaptive": partial(HillClimber, adaptive=True),
    "hill-climb-recency": partial(HillClimber, recency=True),
    "hill-climb-adaptive-recency": partial(HillClimber, adaptive=True, recency=True),
    "random": RandomSearch,
    "cma": CMAES,
    "tpe": TPE,
    "gp": GaussianProcess,
    "bobyqa": BOBYQA,
    "rl": _policy,
}

def make_optimizer(name: str, space, start, seed: int, **options):
    try:
        factory = OPTIMIZERS[name]
    except KeyError:
        raise TaskTuneError(f"unknown optimizer '{name}' (known: {', '.join(OPTIMIZERS)})") from None
    optimizer = factory(space, start, seed, **options)
    optimizer.name = name
    return optimizer


def default_batch(optimizer) -> int:
    """Candidates per ask: a CMA-ES generation, else one (the hill climber is sequential, as in the paper)."""
    size = getattr(optimizer, "ask_size", None)
    return size() if callable(size) else 1
