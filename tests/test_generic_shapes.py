"""The shape builders in PyBullet: each generic object is grasped and inserted with nominal parameters."""

import pytest

from tasktune.execution import Executor
from tasktune.rl.cell_model import ObjectGeometry
from tasktune.rl.generic_tasks import generic_task
from tasktune.sim.shapes import MAX_COMPOUND_PIECES, hole_wall_boxes


@pytest.mark.parametrize("obj", [
    ObjectGeometry("box", 0.025, 0.09), ObjectGeometry("cylinder", 0.02, 0.07),
    ObjectGeometry("cone", 0.022, 0.12), ObjectGeometry("sphere", 0.03, 0.06),
], ids=lambda o: o.shape)
def test_each_shape_is_grasped_and_inserted(obj):
    task = generic_task(obj)
    with Executor(task) as ex:
        result = ex.execute()
    assert result.grasped and result.inserted, result.failure
    assert result.object_poses["peg"]["position"][2] < 0.005  # on the hole's floor


def test_holes_stay_within_the_compound_shape_limit():
    task = generic_task(ObjectGeometry("box", 0.03, 0.1))
    for profile in ("round", "square"):
        hole = task.spec.objects["hole"].model_copy(update={"profile": profile})
        assert len(hole_wall_boxes(hole)) <= MAX_COMPOUND_PIECES
