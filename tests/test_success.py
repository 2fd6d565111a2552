"""One definition of success: the PyBullet judge and the fictitious cell give the same flags,
distances and reward for the same end state."""

import numpy as np
import pytest

from tasktune.rl.cell_model import outcome_of
from tasktune.rl.envs import PositionEnv


@pytest.mark.parametrize("params", [
    {},  # inserted
    {"insert.x": 0.01},  # jammed on the rim, held above it
    {"grasp.y": 0.02},  # a finger lands on the peg
    {"grasp.x": 0.04},  # closes on nothing
    {"insert.x": 0.0024},  # within the polygon's corner reach, not the inscribed radius
], ids=["inserted", "jammed", "collision", "missed", "near-rim"])
def test_both_judges_agree_on_the_same_end_state(params, executor):
    executed = executor.execute(params).actions[0]
    layout = PositionEnv().layout
    fictitious = outcome_of(executed.state.shifted(layout.object_frame), layout)
    flags = ("grasped", "collided", "centered", "inserted", "success")
    assert [getattr(fictitious, f) for f in flags] == [getattr(executed, f) for f in flags]
    assert fictitious.distances.as_dict() == pytest.approx(executed.distances.as_dict(), abs=1e-12)
    assert fictitious.reward == pytest.approx(executed.reward, abs=1e-12)


def test_a_jammed_peg_is_judged_by_what_it_still_has_to_travel(executor):
    jammed = executor.execute({"insert.x": 0.01}).actions[0]
    env = PositionEnv()
    predicted = env.execute(env.space.to_vector({**env.space.defaults, "insert.x": 0.01}))
    assert not jammed.inserted and not predicted.inserted
    # both: about 1 cm across plus the 7 cm of the hole still to go down
    assert jammed.distances.d_ot == pytest.approx(0.08, abs=0.006)
    assert predicted.distances.d_ot == pytest.approx(0.08, abs=0.006)


def test_a_flat_part_pressed_into_its_wall_is_still_centred_but_not_one_beside_it():
    """A polygon's flats give way by tenths of a millimetre into a flat wall in PyBullet; a round fit is
    judged on its clearance alone."""
    from tasktune.spec.schema import flat_normals
    from tasktune.success import Criteria

    hexagon = Criteria(clearance=0.001, profile="hexagon")
    flat = flat_normals("hexagon")[0]
    along = np.array([np.cos(flat), np.sin(flat)])
    assert hexagon.offset_within(0.0013 * along)
    assert not hexagon.offset_within(0.0016 * along)
    assert not Criteria(clearance=0.001).offset_within(np.array([0.0012, 0.0]))
