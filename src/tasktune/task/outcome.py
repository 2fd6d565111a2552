"""Judge an execution from the physical end state of the simulated cell (see success.py)."""

from __future__ import annotations

import numpy as np

from ..sim.cell import Cell
from ..spec.schema import ActionSpec, object_height, radial_clearance
from ..success import ActionOutcome, Criteria, EndState, judge
from .context import ActionRecord


def end_state(cell: Cell, spec: ActionSpec, record: ActionRecord) -> EndState:
    obj = cell.objects[spec.object]
    base, _ = cell.base_pose(spec.object)
    seat = None
    if spec.target is not None:
        x, y = cell.objects[spec.target].position
        seat = np.array([x, y, 0.0])  # a hole's floor is the table
    return EndState(
        grasped=record.grasped, collided=record.collided, grasp_target=record.grasp_target,
        object_centre=obj.frame + [0.0, 0.0, object_height(obj.spec) / 2], object_base=base,
        tilt_deg=cell.tilt_deg(spec.object), seat=seat, collisions=tuple(record.collisions),
    )


def criteria(cell: Cell, spec: ActionSpec) -> Criteria | None:
    if spec.target is None or spec.object is None:
        return None
    s = spec.success
    clearance = radial_clearance(cell.objects[spec.target].spec, cell.objects[spec.object].spec)
    return Criteria(s.center_tolerance or clearance,
                    s.seat_tolerance, s.max_tilt_deg)


def judge_action(cell: Cell, spec: ActionSpec, record: ActionRecord | None, reward: str) -> ActionOutcome:
    record = record or ActionRecord(spec.name)
    if spec.object is None:  # an action that handles no object: judged by its flags alone
        state = EndState(record.grasped, record.collided, np.zeros(3), np.zeros(3), np.zeros(3),
                         collisions=tuple(record.collisions))
        return judge(spec.name, state, None, reward)
    return judge(spec.name, end_state(cell, spec, record), criteria(cell, spec), reward)
