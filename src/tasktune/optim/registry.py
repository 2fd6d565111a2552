"""Optimizer names as the CLI and the benchmark know them.

The training-free optimizers are built in. Other packages add theirs through the
`tasktune.optimizers` entry-point group (tasktune's rl package registers `rl` there), or at run
time with `register`; an entry point is imported only when its optimizer is asked for.
"""

from __future__ import annotations

import inspect
from functools import partial
from importlib.metadata import entry_points
from typing import Any, Callable

from ..errors import TaskFileError, TaskTuneError
from .bobyqa import BOBYQA
from .cmaes import CMAES
from .hill_climb import BatchHillClimber, HillClimber
from .optuna_samplers import TPE, GaussianProcess
from .programmed import Programmed
from .random_search import RandomSearch

ENTRY_POINT_GROUP = "tasktune.optimizers"
MODES = ("joint", "actions", "stages")

_BUILTIN: dict[str, Callable[..., Any]] = {
    "hill-climb": partial(HillClimber),
    "hill-climb-adaptive": partial(HillClimber, adaptive=True),
    "hill-climb-recency": partial(HillClimber, recency=True),
    "hill-climb-adaptive-recency": partial(HillClimber, adaptive=True, recency=True),
    "hill-climb-batch": BatchHillClimber,
    "random": RandomSearch,
    "cma": CMAES,
    "tpe": TPE,
    "gp": GaussianProcess,
    "bobyqa": BOBYQA,
    "bobyqa-linear": partial(BOBYQA, linear=True),
    "programmed": Programmed,
}
_registered: dict[str, Callable[..., Any]] = {}


def register(name: str, factory: Callable[..., Any]) -> None:
    """Add an optimizer: `factory(space, start, seed, **options)` returns an Optimizer."""
    _registered[name] = factory


def _plugins() -> dict[str, Any]:
    return {ep.name: ep for ep in entry_points(group=ENTRY_POINT_GROUP)}


def names() -> list[str]:
    """Every optimizer that can be asked for (plugins are listed, not imported)."""
    return list(dict.fromkeys([*_BUILTIN, *_registered, *_plugins()]))  # a loaded plugin is registered too


def factory(name: str) -> Callable[..., Any]:
    if name in _BUILTIN:
        return _BUILTIN[name]
    if name not in _registered:
        plugin = _plugins().get(name)
        if plugin is None:
            raise TaskTuneError(f"unknown optimizer '{name}' (known: {', '.join(names())})")
        _registered[name] = plugin.load()
    return _registered[name]


def _class(name: str) -> Any:
    made = factory(name)
    return made.func if isinstance(made, partial) else made


def _attribute(name: str, attribute: str, default: Any) -> Any:
    return getattr(_class(name), attribute, default)


def option_names(name: str) -> tuple[str, ...]:
    """The options the optimizer's constructor takes besides its space, start and seed."""
    return tuple(p for p in inspect.signature(_class(name)).parameters if p not in ("space", "start", "seed"))


def required_options(name: str) -> tuple[str, ...]:
    """Options the optimizer cannot run without (a trained model's directory, say)."""
    return tuple(_attribute(name, "required_options", ()))


def model_files(name: str, model: str) -> list[str]:
    """What a model option's proposals depend on, for fingerprints: a trained model's directory itself, or
    what the optimizer names instead (a lookup: the recordings it reads and its settings)."""
    files = _attribute(name, "model_files", None)
    return [str(model)] if files is None else list(files(str(model)))


def default_mode(name: str) -> str:
    """How the optimizer is used when no --mode is given (stage by stage, or all parameters at once)."""
    return _attribute(name, "default_mode", "stages")


def check_task_options(task) -> None:
    """A task file's `optimizers` section names known optimizers and options their constructors take."""
    for name, options in task.spec.optimizers.items():
        if name not in names():
            raise TaskFileError(task.source, f"optimizers.{name}", f"unknown optimizer (known: {', '.join(names())})")
        unknown = [option for option in options if option not in option_names(name)]
        if unknown:
            raise TaskFileError(task.source, f"optimizers.{name}.{unknown[0]}", f"not an option of {name}")


def check(name: str, options: dict[str, Any], option_flags: dict[str, str] | None = None) -> None:
    """Refuse an unknown optimizer or a missing required option before anything runs."""
    for option in required_options(name):
        if options.get(option) is None:
            flag = (option_flags or {}).get(option, option)
            raise TaskTuneError(f"optimizer '{name}' needs {flag}")


def parallel_kind(name: str) -> str:
    """'batch' (several candidates at once) or 'sequential'."""
    return _attribute(name, "parallel", "sequential")


def feedback_free(name: str) -> bool:
    """Whether its proposals need no results (random search): asked ahead, it runs as one at a time."""
    return bool(_attribute(name, "feedback_free", False))


def make_optimizer(name: str, space, start, seed: int, batch: int | None = None, **options):
    """The optimizer, set up for the run's plan of `batch` candidates per ask where it can propose that
    many (None or 1: its natural batch). The plan comes from the run's options, never from the number of
    workers, so that a run's result does not depend on the machine it runs on."""
    made = factory(name)
    if (batch or 1) > 1 and parallel_kind(name) == "batch":
        options = {**_class(name).parallel_options(batch, space.dim), **options}
    optimizer = made(space, start, seed, **options)
    optimizer.name = name
    return optimizer


ASK_AHEAD = 8  # batches per worker a feedback-free optimizer proposes at once


def planned_batch(optimizer, batch: int | None) -> int:
    """Candidates per ask: the run's --batch, else the optimizer's natural one (a CMA-ES generation;
    one for every other method)."""
    if batch:
        return batch
    size = getattr(optimizer, "ask_size", None)
    return size() if callable(size) else 1


def ask_size(optimizer, batch: int, workers: int) -> int:
    """How many candidates to ask at once: the plan's batch; a feedback-free optimizer (random search,
    whose k-th proposal is fixed in advance) is asked ahead for its workers, which changes no result."""
    if optimizer.feedback_free and workers > 1:
        return max(batch, workers * ASK_AHEAD)
    return batch
