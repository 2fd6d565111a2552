"""The truth judge's adapter: an action's end state read off a simulator's ground truth (where the objects
truly are, what the fingers truly hold). It decides nothing: criteria.judge does."""

from __future__ import annotations

import numpy as np

from ..cell.protocol import Truth
from ..spec.geometry import SIDES
from ..spec.schema import ActionSpec, angular_play_deg, cavity_profile, fit_clearance, has_cavity, object_height
from .criteria import ActionOutcome, Criteria, judge
from .state import ActionRecord, EndState

HELD_CLEAR = 0.01  # m: an object held this far above its support counts as grasped


def observe_hold(truth: Truth, record: ActionRecord, obj: str | None, holding: str | None) -> None:
    """After every skill: the action's object counts as grasped once both fingers hold it clear of the
    table (its yaw then is what the hand turned it to)."""
    if obj is None or holding != obj or record.grasped:
        return
    base, _ = truth.base_pose(obj)
    if base[2] > HELD_CLEAR and truth.held_by_both_fingers(obj):
        record.grasped = True
        record.grasp_yaw = truth.current_frame(obj)[1]


def end_state(truth: Truth, spec: ActionSpec, record: ActionRecord) -> EndState:
    base, _ = truth.base_pose(spec.object)
    seat = None
    if spec.target is not None:
        seat = seat_of(truth, spec)
    return EndState(
        grasped=record.grasped, collided=record.collided, grasp_target=record.grasp_target,
        object_centre=truth.start_frame(spec.object) + [0.0, 0.0, object_height(truth.object_spec(spec.object)) / 2],
        object_base=base, tilt_deg=truth.tilt_deg(spec.object), seat=seat, collisions=tuple(record.collisions),
        grasp_yaw=record.grasp_yaw, grasp_across=record.grasp_across,
    )


def seat_of(truth: Truth, spec: ActionSpec) -> np.ndarray:
    """Where the object's base belongs now: above the target's frame (where the target stands at
    the end) by the action's seat height, by default the cavity's floor (a hole's is the table, a
    container's its floor) or, for a fit over the target, the target's top."""
    target = truth.object_spec(spec.target)
    fixed = target.shape == "hole"
    if fixed:
        x, y = truth.start_frame(spec.target)[:2]
        frame = np.array([x, y, 0.0])  # a hole's floor is the table
    else:
        frame, _ = truth.base_pose(spec.target)
    height = spec.success.seat_height
    if height is None:
        height = 0.0 if fixed else (object_height(target) if spec.fit == "over" else getattr(target, "floor", 0.0))
    return frame + [0.0, 0.0, height]


def criteria(truth: Truth, spec: ActionSpec) -> Criteria | None:
    if spec.target is None or spec.object is None:
        return None
    s = spec.success
    obj, target = truth.object_spec(spec.object), truth.object_spec(spec.target)
    clearance = part_clearance = fit_clearance(obj, target, spec.fit)
    owner = target if spec.fit == "into" else obj
    profile = cavity_profile(owner) if has_cavity(owner) else "round"
    play = angular_play_deg(obj, target, spec.fit)
    sides = SIDES.get(profile, 4)
    if s.center_tolerance is not None:  # a tolerance the task file gives is a radius
        profile, clearance = "round", s.center_tolerance
    _, yaw = truth.current_frame(spec.target)
    # a polygon that must enter its cavity square must also be picked centred (criteria.Criteria)
    grasp_tolerance = None if play is None else part_clearance  # the fit's, not a task-file tolerance
    return Criteria(clearance, s.seat_tolerance, s.max_tilt_deg, profile, yaw, play, sides, grasp_tolerance,
                    s.pick_tolerance)


def judge_action(truth: Truth, spec: ActionSpec, record: ActionRecord | None, reward: str) -> ActionOutcome:
    record = record or ActionRecord(spec.name)
    if spec.object is None:  # an action that handles no object: judged by its flags alone
        state = EndState(record.grasped, record.collided, np.zeros(3), np.zeros(3), np.zeros(3),
                         collisions=tuple(record.collisions))
        return judge(spec.name, state, None, reward)
    return judge(spec.name, end_state(truth, spec, record), criteria(truth, spec), reward)
