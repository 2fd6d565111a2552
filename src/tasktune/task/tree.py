"""A task as a behaviour tree: a sequence of action sequences of skills."""

from __future__ import annotations

import py_trees

from ..spec.schema import ActionSpec, TaskSpec
from .context import ExecutionContext
from .skills import SKILLS


class ActionNode(py_trees.composites.Sequence):
    """A TOF action: its skills in order; the first failing skill fails the action and the task."""

    def __init__(self, spec: ActionSpec):
        children = [SKILLS[skill.skill](name, skill) for name, skill in zip(spec.skill_names(), spec.skills)]
        super().__init__(spec.name, memory=True, children=children)
        self.spec = spec
        self.ctx: ExecutionContext | None = None

    def setup(self, **kwargs) -> None:
        self.ctx = kwargs["context"]

    def initialise(self) -> None:
        self.ctx.begin_action(self.spec.name, self.spec.object)


def build_tree(spec: TaskSpec) -> py_trees.composites.Sequence:
    return py_trees.composites.Sequence(spec.name, memory=True, children=[ActionNode(a) for a in spec.actions])


def bind(root: py_trees.behaviour.Behaviour, context: ExecutionContext) -> None:
    """Hand every node the context of the coming execution (py_trees' setup(**kwargs))."""
    py_trees.trees.setup(root, context=context)
