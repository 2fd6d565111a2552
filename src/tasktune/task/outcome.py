"""Judge an execution from the physical end state of the simulated cell (see success.py)."""

from __future__ import annotations

import numpy as np

from ..sim.cell import Cell
from ..spec.schema import SIDES, ActionSpec, angular_play_deg, cavity_profile, fit_clearance, has_cavity, object_height
from ..success import ActionOutcome, Criteria, EndState, judge
from .context import ActionRecord


def end_state(cell: Cell, spec: ActionSpec, record: ActionRecord) -> EndState:
    obj = cell.objects[spec.object]
    base, _ = cell.base_pose(spec.object)
    seat = None
    if spec.target is not None:
        seat = seat_of(cell, spec)
    return EndState(
        grasped=record.grasped, collided=record.collided, grasp_target=record.grasp_target,
        object_centre=obj.frame + [0.0, 0.0, object_height(obj.spec) / 2], object_base=base,
        tilt_deg=cell.tilt_deg(spec.object), seat=seat, collisions=tuple(record.collisions),
        grasp_yaw=record.grasp_yaw,
    )


def seat_of(cell: Cell, spec: ActionSpec) -> np.ndarray:
    """Where the object's base belongs now: above the target's frame (where the target stands at
    the end) by the action's seat height, by default the cavity's floor (a hole's is the table, a
    container's its floor) or, for a fit over the target, the target's top."""
    target = cell.objects[spec.target]
    if target.fixed:
        x, y = target.position
        frame = np.array([x, y, 0.0])  # a hole's floor is the table
    else:
        frame, _ = cell.base_pose(spec.target)
    height = spec.success.seat_height
    if height is None:
        t = target.spec
        height = 0.0 if target.fixed else (object_height(t) if spec.fit == "over" else getattr(t, "floor", 0.0))
    return frame + [0.0, 0.0, height]


def criteria(cell: Cell, spec: ActionSpec) -> Criteria | None:
    if spec.target is None or spec.object is None:
        return None
    s = spec.success
    obj, target = cell.objects[spec.object].spec, cell.objects[spec.target].spec
    clearance = part_clearance = fit_clearance(obj, target, spec.fit)
    owner = target if spec.fit == "into" else obj
    profile = cavity_profile(owner) if has_cavity(owner) else "round"
    play = angular_play_deg(obj, target, spec.fit)
    sides = SIDES.get(profile, 4)
    if s.center_tolerance is not None:  # a tolerance the task file gives is a radius
        profile, clearance = "round", s.center_tolerance
    _, yaw = cell.current_frame(spec.target)
    # a polygon that must enter its cavity square must also be picked centred (success.Criteria)
    grasp_tolerance = None if play is None else part_clearance  # the fit's, not a task-file tolerance
    return Criteria(clearance, s.seat_tolerance, s.max_tilt_deg, profile, yaw, play, sides, grasp_tolerance)


def judge_action(cell: Cell, spec: ActionSpec, record: ActionRecord | None, reward: str) -> ActionOutcome:
    record = record or ActionRecord(spec.name)
    if spec.object is None:  # an action that handles no object: judged by its flags alone
        state = EndState(record.grasped, record.collided, np.zeros(3), np.zeros(3), np.zeros(3),
                         collisions=tuple(record.collisions))
        return judge(spec.name, state, None, reward)
    return judge(spec.name, end_state(cell, spec, record), criteria(cell, spec), reward)
