"""A task as a behaviour tree: a sequence of action sequences of skills, bound once to a blackboard
namespace where each execution puts its context (py_trees' way of handing a tree its data)."""

from __future__ import annotations

import py_trees
from py_trees.common import Access

from ..spec.schema import ActionSpec, GripperSpec, MoveToSpec, TaskSpec
from .skills import CONTEXT, SKILLS, MoveTo


def _grasp_approaches(spec: ActionSpec) -> set[int]:
    """The moves right before a gripper closes: where they aim is the action's grasp."""
    return {i for i, (skill, after) in enumerate(zip(spec.skills, spec.skills[1:]))
            if isinstance(skill, MoveToSpec) and isinstance(after, GripperSpec) and after.command == "close"}


class ActionNode(py_trees.composites.Sequence):
    """A TOF action: its skills in order; the first failing skill fails the action and the task."""

    def __init__(self, spec: ActionSpec, namespace: str):
        approaches = _grasp_approaches(spec)
        children = [MoveTo(name, skill, namespace, grasp_approach=i in approaches) if isinstance(skill, MoveToSpec)
                    else SKILLS[skill.skill](name, skill, namespace)
                    for i, (name, skill) in enumerate(zip(spec.skill_names(), spec.skills))]
        super().__init__(spec.name, memory=True, children=children)
        self.spec = spec
        self.board = self.attach_blackboard_client(name=spec.name, namespace=namespace)
        self.board.register_key(CONTEXT, access=Access.READ)

    def initialise(self) -> None:
        self.board.get(CONTEXT).begin_action(self.spec.name, self.spec.object)


def build_tree(spec: TaskSpec, namespace: str) -> py_trees.composites.Sequence:
    return py_trees.composites.Sequence(spec.name, memory=True,
                                        children=[ActionNode(a, namespace) for a in spec.actions])
