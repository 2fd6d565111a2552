"""The shape builders in PyBullet: each generic object is grasped and inserted with nominal parameters."""

import pytest

from tasktune.task.execution import Executor
from tasktune.rl.cell_model import ObjectGeometry
from tasktune.rl.generic_tasks import generic_task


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
