"""Physical outcomes in the PyBullet cell: the peg is in the hole, or it is not."""

import numpy as np
import pytest

from tasktune.task.execution import Executor
from tasktune.spec.loader import load_task

PEG_WEIGHT = 0.2 * 9.81


def seated(result) -> bool:
    pos = np.array(result.object_poses["peg"]["position"])
    return pos[2] < 0.005 and np.linalg.norm(pos[:2] - [0.5, 0.15]) < 0.003


def test_nominal_parameters_seat_the_peg_in_the_hole(executor):
    result = executor.execute()
    assert result.failure is None
    assert result.grasped and result.centered and result.inserted and not result.collided
    assert seated(result)
    assert result.reward > 0.99


def test_one_centimetre_insertion_offset_jams_on_the_rim(executor):
    clean = executor.execute()
    jammed = executor.execute({"insert.x": 0.01})
    assert jammed.grasped and not jammed.inserted and not jammed.centered
    assert jammed.failure.startswith("insert: jammed")  # the depth check keeps it from being dropped on the rim
    assert jammed.object_poses["peg"]["position"][2] > 0.06  # resting on the rim, 7 cm deep hole
    assert jammed.reward < clean.reward


@pytest.mark.parametrize("offset", [{"grasp.x": 0.04}, {"grasp.z": 0.115}])
def test_a_grasp_the_fingers_cannot_recover_is_not_grasped(executor, offset):
    result = executor.execute(offset)
    assert not result.grasped and not result.inserted
    assert result.failure == "close: gripper closed on nothing"
    assert result.reward < -0.3


def test_fingers_landing_on_the_peg_are_a_collision(executor):
    result = executor.execute({"grasp.y": 0.02})
    assert result.collided and not result.grasped
    assert result.failure.startswith("approach_grasp: collision")
    assert -0.3 <= result.reward <= 0.3


def test_vision_error_fails_unless_corrected_through_the_parameters(executor):
    error = (0.004, 0.0)
    assert not executor.execute(vision_error=error).inserted
    assert executor.execute({"grasp.x": -0.004}, vision_error=error).inserted  # grasp the true centre
    assert executor.execute({"insert.x": 0.004}, vision_error=error).inserted  # or offset the insertion


def test_fingers_centre_the_peg_along_their_closing_axis(executor):
    """A 6 mm grasp error across the fingers is recovered; along the finger pads it is not."""
    assert executor.execute({"grasp.y": 0.006}).inserted
    assert not executor.execute({"grasp.x": 0.006}).inserted


def test_same_input_gives_the_same_result(executor):
    params = {"grasp.x": 0.003, "grasp.y": -0.004, "insert.x": 0.002}
    a = executor.execute(params, (0.001, 0.002))
    b = executor.execute(params, (0.001, 0.002))
    assert a.summary() | {"wall_time_s": 0} == b.summary() | {"wall_time_s": 0}


def test_result_does_not_depend_on_earlier_executions(peg_task, executor):
    params = {"grasp.x": 0.002, "insert.x": 0.0015}
    reference = executor.execute(params).summary()
    with Executor(peg_task) as other:
        other.execute({"grasp.x": 0.035, "grasp.y": 0.009})  # knocks the peg around
        other.execute({"insert.x": 0.01})
        again = other.execute(params).summary()
    assert again["object_poses"] == reference["object_poses"]
    assert again["reward"] == reference["reward"]


def test_wrist_sensor_feels_the_carried_peg(executor):
    result = executor.execute()
    approach = result.forces["approach_grasp"][:, 2].mean()
    transport = result.forces["move_above_hole"][:, 2].mean()
    assert transport - approach == pytest.approx(PEG_WEIGHT, abs=0.4)
    rate = result.force_sample_rate
    for name, history in result.forces.items():
        assert history.shape[1] == 6 and len(history) > 0, name
    # the tactile insertion ends when the peg meets the hole floor: the last sample exceeds the limit
    insert = result.forces["insert"]
    assert np.linalg.norm(insert[-1, :3] - insert[0, :3]) > 10.0
    duration = len(insert) / rate  # 60 Hz samples of a descent of ~8.5 cm at 0.1 m/s
    assert 0.7 < duration < 1.1


def test_grasp_only_task_lifts_the_peg():
    with Executor(load_task("peg-grasp")) as ex:
        result = ex.execute()
    assert result.grasped and result.success
    assert result.object_poses["peg"]["position"][2] > 0.1


def test_timeout_is_a_recorded_failure():
    task = load_task("peg-in-hole", ["physics.max_sim_time=1.0"])
    with Executor(task) as ex:
        result = ex.execute()
    assert not result.inserted
    assert "timeout after 1 s" in result.failure


def test_per_axis_force_limits_stop_the_insertion_like_a_total_limit():
    task = load_task("peg-in-hole", ["actions.0.skills.3.force_limit=null",
                                      "actions.0.skills.3.axis_limits=[100, 100, 10, 100, 100, 100]"])
    with Executor(task) as ex:
        result = ex.execute()
    assert result.inserted
    assert abs(result.forces["insert"][-1, 2] - result.forces["insert"][0, 2]) > 10.0


def test_a_rotated_tool_centres_the_peg_along_the_other_axis():
    """Turned 90 degrees about the vertical, the fingers close along x: a grasp.x error is recovered."""
    turn = ["actions.0.skills.0.rotation=[0, 0, 1.5708]", "actions.0.skills.2.rotation=[0, 0, 1.5708]"]
    with Executor(load_task("peg-in-hole", turn)) as ex:
        assert ex.execute({"grasp.x": 0.006}).inserted
        assert not ex.execute({"grasp.y": 0.006}).inserted


def test_a_one_millimetre_clearance_admits_less_error_than_two():
    """The README's variant: a 1 mm clearance hole (radius 3.1 cm) is only a --set away; an offset of
    1.5 mm that the paper's 2 mm clearance forgives now jams."""
    with Executor(load_task("peg-in-hole")) as wide, Executor(load_task("peg-in-hole", ["objects.hole.radius=0.031"])) as tight:
        assert tight.execute().inserted
        assert wide.execute({"insert.x": 0.0015}).inserted
        assert not tight.execute({"insert.x": 0.0015}).inserted


BOX_IN_SQUARE_HOLE = ["objects.peg={shape: box, size: [0.05, 0.05, 0.10], position: [0.5, -0.15], mass: 0.2}",
                      "objects.hole.profile=square", "objects.hole.radius=0.027"]


def test_a_box_goes_into_a_square_hole_within_its_clearance_only():
    with Executor(load_task("peg-in-hole", BOX_IN_SQUARE_HOLE)) as ex:
        assert ex.execute().inserted
        assert ex.execute({"insert.x": 0.0015}).inserted
        for offset in ({"insert.x": 0.003}, {"insert.y": 0.003}):
            result = ex.execute(offset)
            assert result.grasped and not result.inserted
            assert result.object_poses["peg"]["position"][2] > 0.06  # held above the rim


def test_a_yawed_box_is_grasped_along_its_sides_and_turned_to_a_yawed_hole():
    """The object's frame carries its yaw, so the gripper closes across the box's faces; the hole's
    frame carries its own, so the box arrives turned to fit (1 mm per side, no room for 0.2 rad)."""
    from scipy.spatial.transform import Rotation

    yawed = [BOX_IN_SQUARE_HOLE[0].replace("mass: 0.2", "mass: 0.2, yaw: 0.5"), *BOX_IN_SQUARE_HOLE[1:],
             "objects.hole.yaw=0.3"]
    with Executor(load_task("peg-in-hole", yawed)) as ex:
        result = ex.execute()
    assert result.inserted, result.failure
    yaw = Rotation.from_quat(result.object_poses["peg"]["orientation"]).as_euler("xyz")[2]
    assert (yaw - 0.3 + np.pi / 4) % (np.pi / 2) - np.pi / 4 == pytest.approx(0.0, abs=0.02)  # square: mod 90 deg


def test_a_grasp_x_offset_lies_along_the_pads_and_is_the_one_the_grasp_forces_reveal():
    """The flat-finger question, with its axis pinned: the fingers close along world y, so grasp.x (the peg
    moved along world x in the grasp recording) is the offset along the pads. It is the observable one
    (the held peg's weight acts at it: a torque the wrist reads); the offset across the pads, which the
    closing fingers push out, is the weak one. The paper's claim (along the pads invisible) does not hold
    in this cell."""
    from tasktune.forces.pictures import load, observability
    from tasktune.rl.force_envs import shipped_recording

    with Executor(load_task("peg-in-hole")) as executor:
        executor.execute(None, (0.0, 0.0))
        cell = executor.cell
        left, right = (np.array(cell.bullet.getLinkState(cell.robot.body, j)[0]) for j in cell.robot.FINGER_JOINTS)
    gap = np.abs(left - right)
    assert gap[1] > 10 * gap[0]  # the fingers face each other across world y
    data = load(shipped_recording("peg-in-hole", "grasp"))
    axes = {a.parameter: (a.object, a.axis) for a in load_task("peg-in-hole").spec.forces.recordings["grasp"].axes}
    assert axes["grasp.x"] == ("peg", "x") and axes["grasp.y"] == ("peg", "y")
    held = observability(data, mask=data["done"] & data["outcome"]["grasped"])
    assert held["grasp.x"]["r2"] > 0.9 > 0.7 > held["grasp.y"]["r2"]
