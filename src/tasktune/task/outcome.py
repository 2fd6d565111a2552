"""Judge an execution from the physical end state: grasped, collided, centered, inserted, eq. (6)."""

from __future__ import annotations

import numpy as np

from ..result import ActionOutcome
from ..rewards import REWARDS, Distances
from ..sim.cell import Cell
from .context import ActionRecord
from ..spec.schema import ActionSpec, Hole, object_half_width, object_height
from ..sim.shapes import ROUND_HOLE_WALLS


def radial_clearance(hole: Hole, obj) -> float:
    """Largest offset of the object's axis inside the hole (to the polygon's corners for a round hole)."""
    reach = hole.radius / np.cos(np.pi / ROUND_HOLE_WALLS) if hole.profile == "round" else hole.radius
    return reach - object_half_width(obj)


def judge_action(cell: Cell, spec: ActionSpec, record: ActionRecord | None, reward: str) -> ActionOutcome:
    record = record or ActionRecord(spec.name)
    grasped, collided = record.grasped, record.collided
    centered = inserted = False
    d_ot = 0.0
    d_go = d_hgo = d_fo = 0.0
    if spec.object is not None:
        obj = cell.objects[spec.object]
        centre = obj.frame + [0.0, 0.0, object_height(obj.spec) / 2]
        if record.grasp_target is not None:
            delta = record.grasp_target - centre
            d_go, d_hgo, d_fo = np.linalg.norm(delta), np.linalg.norm(delta[:2]), record.grasp_target[2]
        else:  # never reached a grasp: as far as it gets
            d_go, d_hgo, d_fo = np.inf, np.inf, 0.0
        base, _ = cell.base_pose(spec.object)
        if spec.target is not None:
            hole_obj = cell.objects[spec.target]
            hole: Hole = hole_obj.spec
            seat = np.array([*hole.position, 0.0])  # the hole's floor is the table
            # The path the object still has to travel: across to the hole's axis, then down to its
            # floor. The straight-line distance would hide the horizontal error of a peg jammed on
            # the rim under its 7 cm height (rewards within 0.002 of each other over +-12 mm).
            d_ot = float(np.linalg.norm(base[:2] - seat[:2]) + abs(base[2] - seat[2]))
            tolerance = spec.success.center_tolerance or radial_clearance(hole, obj.spec)
            centered = bool(np.linalg.norm(base[:2] - seat[:2]) <= tolerance)
            inserted = bool(
                grasped and centered and base[2] <= spec.success.seat_tolerance
                and cell.tilt_deg(spec.object) <= spec.success.max_tilt_deg
            )
    distances = Distances.saturated(d_go, d_hgo, d_fo, d_ot)
    success = inserted if spec.target is not None else grasped
    return ActionOutcome(
        name=spec.name, grasped=grasped, collided=collided, centered=centered, inserted=inserted,
        success=success, reward=REWARDS[reward](grasped, collided, distances), distances=distances,
        collisions=list(record.collisions),
    )
