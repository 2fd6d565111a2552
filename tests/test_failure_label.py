"""A command the cell refuses is reported under the skill that sent it, even when it is refused in that
skill's first tick (py_trees' tip() then stops above it, at the task)."""

import py_trees
import pytest
from py_trees.common import Status

from tasktune.cell.protocol import CellError
from tasktune.task.execution import ticking


class Refused(py_trees.behaviour.Behaviour):
    def update(self):
        raise CellError("force limit")


class Done(py_trees.behaviour.Behaviour):
    def update(self):
        return Status.SUCCESS


def test_a_command_refused_in_a_first_tick_names_its_skill():
    action = py_trees.composites.Sequence("object_peg_in_hole", memory=True, children=[Done("approach"), Refused("insert")])
    root = py_trees.composites.Sequence("peg-in-hole", memory=True, children=[action])
    with pytest.raises(CellError):
        root.tick_once()
    assert root.tip() is None or root.tip().name != "insert"  # what named the task before
    assert ticking(root).name == "insert"
