"""One way to plan an optimization: an entry in one grammar, from every command, benchmark and figure.

An entry is a sequence of phases joined by '+', each an optimizer name with an optional decomposition
mode, `hill-climb:stages`, or `rl+bobyqa:stages` (a trained model proposes the first WARM_EXECUTIONS,
then BOBYQA refines stage by stage). A model-driven phase takes the given model, or its own:
`rl@models/peg-in-hole-forces+bobyqa:stages`. A leading `parts+` lets each action's own model propose
the first ACTION_WARM_EXECUTIONS of its place stage; a trailing `*N` plans a batch of N candidates per
ask (run on N workers of its own in a benchmark). A phase ending in `~K` hands over when it stops
improving instead of after a fixed count: `rl@models/peg-in-hole-forces~2+bobyqa:stages` lets the force
model propose until K executions in a row did not raise its best reward (at most HANDOVER_EXECUTIONS),
then BOBYQA goes on from its best. `tasktune optimize`'s options make the same entry.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..cell.registry import DEFAULT as DEFAULT_CELL, CellChoice
from ..errors import TaskTuneError
from ..spec.loader import TaskDefinition
from ..spec.scenario import Scenario
from . import registry
from .run import Phase, RunSpec

WARM_EXECUTIONS = 3  # executions of every phase but the last
HANDOVER_EXECUTIONS = 10  # at most, of a phase that hands over when it stops improving (`~K`)
ACTION_WARM_EXECUTIONS = 4  # executions of a part's own model before the optimizer, per action
DEFAULT_BUDGET = 500


@dataclass(frozen=True)
class Entry:
    """A parsed entry: its phases, whether the parts' own models start their place stages, its batch."""

    text: str
    phases: tuple[Phase, ...]
    parts: bool = False
    batch: int | None = None

    @property
    def mode(self) -> str:
        return self.phases[-1].mode


def split_batch(text: str) -> tuple[str, int | None]:
    """'cma:stages*2' -> ('cma:stages', 2)."""
    name, star, count = text.rpartition("*")
    if not star:
        return text, None
    if not count.isdigit() or int(count) < 1:
        raise TaskTuneError(f"--optimizers: '{text}': expected ENTRY*N with N a batch size")
    return name, int(count)


def parse_entry(text: str, options: dict[str, dict] | None = None, default_mode: str | None = "joint",
                model_flag: str = "--model DIR (or NAME@DIR in the entry)") -> Entry:
    """The phases of an entry, validated; `options`: per optimizer, options every phase of it takes;
    `default_mode`: a phase's mode when none is given (None: the optimizer's own)."""
    body, batch = split_batch(text.strip())
    parts = body.startswith("parts+")
    names = body.removeprefix("parts+").split("+")
    phases = []
    for i, part in enumerate(names):
        part, tilde, patience = part.strip().partition("~")
        if tilde and (not patience.isdigit() or int(patience) < 1 or i == len(names) - 1):
            raise TaskTuneError(f"--optimizers: '{text}': expected NAME~K with K >= 1 on a phase before the last")
        name, _, mode = part.partition(":")
        name, _, model = name.partition("@")  # rl@models/peg-in-hole-forces: this phase's own model
        if name not in registry.names():
            raise TaskTuneError(f"--optimizers: unknown optimizer '{name}' in '{text}' "
                                f"(known: {', '.join(registry.names())})")
        mode = mode or default_mode or registry.default_mode(name)
        if mode not in registry.MODES:
            raise TaskTuneError(f"--optimizers: unknown mode '{mode}' in '{text}' (known: {', '.join(registry.MODES)})")
        phase_options = dict((options or {}).get(name, {}))
        if model:
            if "model" not in registry.required_options(name):
                raise TaskTuneError(f"--optimizers: '{name}' in '{text}' uses no trained model")
            phase_options["model"] = model
        registry.check(name, phase_options, {"model": model_flag})
        last = i == len(names) - 1
        executions = None if last else HANDOVER_EXECUTIONS if tilde else WARM_EXECUTIONS
        phases.append(Phase(name, mode, phase_options, executions, int(patience) if tilde else None))
    return Entry(text, tuple(phases), parts, batch)


def option_entry(optimizer: str, mode: str | None = None, model: str | None = None, warm_start: str | None = None,
                 batch: int | None = None) -> str:
    """`tasktune optimize`'s options as an entry: -o NAME [--mode M] [--model DIR] [--warm-start DIR] [--batch N]."""
    registry.factory(optimizer)  # an unknown name fails here, naming the known ones
    if mode is not None and mode not in registry.MODES:
        raise TaskTuneError(f"--mode: unknown mode '{mode}' (known: {', '.join(registry.MODES)})")
    if model is not None and "model" not in registry.required_options(optimizer):
        raise TaskTuneError(f"--model: optimizer '{optimizer}' uses no trained model (did you mean --warm-start?)")
    text = f"{optimizer}{f'@{model}' if model else ''}:{mode or registry.default_mode(optimizer)}"
    if warm_start is not None:
        text = f"rl@{warm_start}+{text}"
    return text + (f"*{batch}" if batch else "")


def action_warm_starts(models: dict[str, str]) -> dict[str, Phase]:
    """Per action name, its model's phase (`parts+` entries, `optimize --action-model`): a trained model's
    directory, or NAME@MODEL for another optimizer that takes one (`nearest@assembly-lid-insertion`)."""
    return {action: _model_phase(str(model)) for action, model in models.items()}


def _model_phase(model: str) -> Phase:
    name, at, rest = model.partition("@")
    if at and name in registry.names() and "model" in registry.required_options(name):
        return Phase(name, "joint", {"model": rest}, ACTION_WARM_EXECUTIONS)
    return Phase("rl", "joint", {"model": model}, ACTION_WARM_EXECUTIONS)


def plan(task: TaskDefinition, task_name: str, entry: Entry, scenario: Scenario | dict[str, Any], seed: int,
         budget: int | None = None, until: str = "success", overrides=(), action_models: dict[str, str] | None = None,
         cell: "str | CellChoice | None" = None) -> RunSpec:
    """The RunSpec of one optimization process; `action_models` serve a `parts+` entry (or --action-model)."""
    if until not in ("success", "budget"):
        raise TaskTuneError(f"--until: expected 'success' or 'budget', got '{until}'")
    registry.check_task_options(task)
    if entry.parts and not action_models:
        raise TaskTuneError(f"--optimizers {entry.text}: 'parts+' needs --action-models ACTION=DIR,...")
    known = {a.name for a in task.spec.actions}
    unknown = [a for a in (action_models or {}) if a not in known]
    if unknown:
        raise TaskTuneError(f"--action-models: unknown action '{unknown[0]}' in {task.name}")
    scenario = scenario.as_dict() if isinstance(scenario, Scenario) else scenario
    return RunSpec(task=task_name, phases=list(entry.phases), seed=seed, budget=budget or DEFAULT_BUDGET, until=until,
                   batch=entry.batch, overrides=list(overrides), scenario=scenario,
                   action_warm_starts=action_warm_starts(action_models or {}), **cell_fields(cell))


def cell_fields(cell: "str | CellChoice | None") -> dict[str, Any]:
    """A RunSpec's cell, its options and its judge."""
    choice = CellChoice.of(cell or DEFAULT_CELL)
    return {"cell": choice.name, "cell_options": dict(choice.options), "judge": choice.judge}
