"""One definition of success, checked from two independent sides: the PyBullet judge against the
geometry of the physical end pose (the task file's sizes and eq. (6) written out as the paper states
it), and the fictitious cell's own prediction (rl/cell_model.predict, from the parameters and the
vision error, no physics) against what PyBullet did."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from tasktune.rl.cell_model import predict
from tasktune.rl.envs import PositionEnv

FLAGS = ("grasped", "collided", "centered", "inserted", "success")

# The peg-in-hole task file, written out: a cylinder of radius 3 cm and height 10 cm standing at
# (0.5, -0.15), a hole of radius 3.2 cm at (0.5, 0.15) whose floor is the table; "seated" is a base
# within 5 mm of that floor and tilted under 5 degrees (README, "The execution result").
PEG_AT, HOLE_AT = np.array([0.5, -0.15]), np.array([0.5, 0.15])
PEG_RADIUS, PEG_HEIGHT, HOLE_RADIUS = 0.03, 0.10, 0.032
SEAT_TOLERANCE, MAX_TILT_DEG = 0.005, 5.0


def eq6(grasped: bool, collided: bool, d_go: float, d_hgo: float, d_fo: float, d_ot: float) -> float:
    """Eq. (6) of the paper with its saturations (d_ot, d_go in [0, 0.7]; d_hgo, d_fo in [0, 0.3])."""
    d_go, d_ot = min(d_go, 0.7), min(d_ot, 0.7)
    d_hgo, d_fo = min(d_hgo, 0.3), min(d_fo, 0.3)
    if grasped:
        return 1 - d_ot
    if collided:
        return 0.0 - d_hgo + d_fo
    return -0.3 - d_go


# (parameters, vision error, what happens physically: grasped, collided). The fingers open 8 cm, so a
# grasp 2 cm across them puts a finger on the 3 cm peg; 4 cm along the pads they close beside it.
CASES = {
    "inserted": ({}, (0.0, 0.0), True, False),
    "jammed": ({"insert.x": 0.01}, (0.0, 0.0), True, False),  # held on the rim, 1 cm off the axis
    "collision": ({"grasp.y": 0.02}, (0.0, 0.0), False, True),
    "missed": ({"grasp.x": 0.04}, (0.0, 0.0), False, False),
    "near-rim": ({"insert.x": 0.0024}, (0.0, 0.0), True, False),  # the 2 mm clearance, just
    "vision-corrected": ({"grasp.x": -0.003, "insert.x": 0.001}, (0.003, 0.002), True, False),
    "held-off-centre": ({"grasp.x": 0.004}, (0.0, 0.0), True, False),  # along the pads: 4 mm stays in the hand
}


@pytest.mark.parametrize("case", CASES)
def test_the_pybullet_judge_is_the_geometry_of_the_end_pose(case, executor):
    """Flags, distances and reward from where the peg physically ended (read from the simulator) and
    where the robot was told to grasp (the detected peg, the true one plus the vision error, plus the
    grasp offsets), computed here as the README and eq. (6) define them."""
    params, vision, grasped, collided = CASES[case]
    result = executor.execute(params, vision)
    judged = result.actions[0]
    assert (judged.grasped, judged.collided) == (grasped, collided), result.failure
    base = np.array(result.object_poses["peg"]["position"])
    tilt = np.degrees(np.arccos(np.clip(Rotation.from_quat(result.object_poses["peg"]["orientation"]).apply(
        [0, 0, 1])[2], -1, 1)))
    off_axis = np.linalg.norm(base[:2] - HOLE_AT)
    if grasped:  # carried to the hole, else left where it stood
        assert off_axis < 0.015
    else:
        assert np.linalg.norm(base[:2] - PEG_AT) < 0.01
    centered = bool(off_axis <= HOLE_RADIUS - PEG_RADIUS)
    inserted = grasped and centered and base[2] <= SEAT_TOLERANCE and tilt <= MAX_TILT_DEG
    assert [getattr(judged, f) for f in FLAGS] == [grasped, collided, centered, inserted, inserted]

    values = {**executor.task.space.defaults, **params}
    grasp = np.array([*(PEG_AT + vision + [values["grasp.x"], values["grasp.y"]]), values["grasp.z"]])
    to_centre = grasp - [*PEG_AT, PEG_HEIGHT / 2]
    expected = {"d_go": np.linalg.norm(to_centre), "d_hgo": np.linalg.norm(to_centre[:2]), "d_fo": grasp[2],
                "d_ot": off_axis + abs(base[2])}
    assert judged.distances.as_dict() == pytest.approx({k: min(v, 0.7 if k in ("d_go", "d_ot") else 0.3)
                                                        for k, v in expected.items()}, abs=2e-5)
    assert judged.reward == pytest.approx(eq6(grasped, collided, **expected), abs=2e-5)
    assert result.reward == judged.reward and result.success == inserted


AGREEING = [c for c in CASES if c != "near-rim"]  # 2.4 mm off: PyBullet's faceted hole admits it, the
# calibrated cell's insertion tolerance (2 mm) does not: the one case here where they are known to differ


@pytest.mark.parametrize("case", AGREEING)
def test_the_fictitious_cell_predicts_what_pybullet_does(case, executor):
    """The fictitious cell, given only the parameters and the vision error (no end state, no physics),
    predicts PyBullet's flags, and eq. (6)'s distances and reward to within a millimetre."""
    params, vision, *_ = CASES[case]
    env = PositionEnv()
    x = env.space.to_vector({**env.space.defaults, **params})
    predicted = predict(x[:3], x[3:], np.asarray(vision), env.geometry, env.layout, env.constants)
    executed = executor.execute(params, vision).actions[0]
    assert [getattr(predicted, f) for f in FLAGS] == [getattr(executed, f) for f in FLAGS]
    assert predicted.distances.as_dict() == pytest.approx(executed.distances.as_dict(), abs=0.001)
    assert predicted.reward == pytest.approx(executed.reward, abs=0.001)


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
    from tasktune.spec.geometry import flat_normals
    from tasktune.judge.criteria import Criteria

    hexagon = Criteria(clearance=0.001, profile="hexagon")
    flat = flat_normals("hexagon")[0]
    along = np.array([np.cos(flat), np.sin(flat)])
    assert hexagon.offset_within(0.0013 * along)
    assert not hexagon.offset_within(0.0016 * along)
    assert not Criteria(clearance=0.001).offset_within(np.array([0.0012, 0.0]))


@pytest.mark.parametrize("grasp, vision, tolerance", [
    ((0.0, 0.0), (0.0, 0.0), 0.002),  # the nominal pick
    ((0.003, 0.0), (0.0, 0.0), 0.002),  # 3 mm along the pads: held, but not where it was asked to close
    ((-0.001, 0.0), (0.0025, 0.0), 0.002),  # a 2.5 mm vision error, 1 mm of it corrected: 1.5 mm off
    ((0.003, 0.0), (0.0, 0.0), None),  # no pick tolerance: any hold is aligned (the shipped task)
], ids=["nominal", "along", "partly-corrected", "anywhere"])
def test_a_pick_asked_to_centre_is_aligned_only_within_its_tolerance(grasp, vision, tolerance):
    """A task file's pick_tolerance (bench transfer's centred pick): the pick of a round peg counts as
    aligned only where the fingers closed within it of the true peg's axis, horizontally, and the pick
    stage is then told how far (grasp_reward, 1 - d^2 / 0.3)."""
    from tasktune.spec.loader import load_task
    from tasktune.task.execution import Executor

    overrides = [] if tolerance is None else [f"actions.0.success.pick_tolerance={tolerance}"]
    with Executor(load_task("peg-in-hole", overrides)) as executor:
        pick = executor.execute({"grasp.x": grasp[0], "grasp.y": grasp[1]}, vision).actions[0]
    d = float(np.hypot(grasp[0] + vision[0], grasp[1] + vision[1]))
    assert pick.grasped
    assert pick.aligned == (tolerance is None or d <= tolerance)
    if tolerance is None:
        assert pick.grasp_reward is None  # a round part's pick: eq. (6), as the paper's
    else:
        assert pick.grasp_reward == pytest.approx(1 - d ** 2 / 0.3, abs=1e-9)
