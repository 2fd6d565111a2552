"""The one definition of an action's outcome: from its physical end state to the success flags
and to eq. (6)'s distances and reward.

The truth adapter (truth.py) reads the end state off a simulated cell; the fictitious cell
(rl/cell_model.py) predicts it from geometry. Both hand it to `judge`, so they cannot disagree on
what "centered", "inserted" or a distance means; the stage goals of an optimization (`goal_reached`)
read the same record.

Reference points (the paper measures d_go to the *detected* object and d_ot from the detected
object to the target; we measure to the *true* object, see the README): d_go is from the grasp
position to the true object's centre, d_hgo its horizontal part, d_fo the grasp position's
height above the table, d_ot the path the object's base still has to travel at the end:
across to the seat's axis plus down (or up) to the seat.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..spec.geometry import flat_normals
from .rewards import REWARDS, Distances, grasp_reward, place_reward
from .state import EndState


@dataclass(frozen=True)
class Criteria:
    """When an object counts as seated: base within `seat_tolerance` of the seat, axis within
    `clearance` of the seat's axis (centered), tilted at most `max_tilt_deg`."""

    clearance: float
    seat_tolerance: float = 0.005
    max_tilt_deg: float = 5.0
    profile: str = "round"  # the cavity's: a polygon's clearance is per flat, not a circle
    yaw: float = 0.0  # the cavity's orientation about the vertical
    # how far the part may be turned from the cavity keeping half its clearance (schema.angular_play_deg),
    # and its symmetry (a square's turns repeat every 90 degrees); None: turning does not matter
    angular_play_deg: float | None = None
    sides: int = 4
    # how far from the part's axis, across the pads, a pick may close for the part to count as aligned;
    # None: anywhere. Pads that close off-centre across a flat part push it round as they meet it (the
    # container 1, 2.5 and 4 degrees at 2, 4 and 8 mm; the square peg 0.8 to 2 degrees), and how much
    # of that it keeps depends on the transport. Along the pads an offset turns neither (0.0 degrees
    # at up to 8 mm, diagnostics/grasp_turn.py): the part is held off-centre,
    # which the place stage corrects, so a pick is not asked to centre there
    grasp_tolerance: float | None = None
    # how far from the part's axis, horizontally in any direction, a pick may close (SuccessSpec's
    # pick_tolerance: a pick asked to centre); None: as grasp_tolerance says
    pick_tolerance: float | None = None

    # A flat face pressed against a flat wall gives way into it in PyBullet: the seated hexagon sat
    # 1.3 mm off its cavity's axis (1 mm per flat) after the lid closed over it and pressed it aside
    FLAT_CONTACT_SLOP = 0.0005

    def offset_within(self, offset: np.ndarray) -> bool:
        """Whether the object's axis, `offset` from the seat's, is within the clearance."""
        if self.profile == "round":
            return bool(np.linalg.norm(offset) <= self.clearance)
        normals = self.yaw + flat_normals(self.profile)
        reach = np.max(np.cos(normals) * offset[0] + np.sin(normals) * offset[1])
        return bool(reach <= self.clearance + self.FLAT_CONTACT_SLOP)

    def judges_pick(self) -> bool:
        """Whether a pick is judged on where it closed (grasp_reward), not only on holding."""
        return self.grasp_tolerance is not None or self.pick_tolerance is not None

    def turn_allowed(self, yaw: float | None) -> bool:
        """Whether a part held at `yaw` (radians) keeps half its clearance in the cavity, symmetry counted."""
        if self.angular_play_deg is None or yaw is None:
            return True
        period = 2 * np.pi / self.sides
        turn = (yaw - self.yaw + period / 2) % period - period / 2
        return bool(abs(np.degrees(turn)) <= self.angular_play_deg)


@dataclass
class ActionOutcome:
    """How one action ended: its flags, eq. (6)'s distances and reward, and the state they came from."""

    name: str
    grasped: bool
    collided: bool
    centered: bool
    inserted: bool
    success: bool
    reward: float
    distances: Distances
    aligned: bool = False  # grasped, and turned in the hand no more than the fit allows
    grasp_reward: float | None = None  # what its pick stage is judged on (rewards.grasp_reward); None: eq. (6)
    place_reward: float | None = None  # what a model-based place stage is judged on (rewards.place_reward)
    collisions: list[str] = field(default_factory=list)
    state: EndState | None = field(default=None, repr=False, compare=False)


def distances(state: EndState) -> Distances:
    if state.grasp_target is not None:
        delta = state.grasp_target - state.object_centre
        d_go, d_hgo, d_fo = np.linalg.norm(delta), np.linalg.norm(delta[:2]), state.grasp_target[2]
    else:  # never reached a grasp: as far as it gets
        d_go, d_hgo, d_fo = np.inf, np.inf, 0.0
    # The path still to travel, not the straight line: that would hide the horizontal error of a peg
    # jammed on the rim under its 7 cm height (rewards within 0.002 over +-12 mm).
    d_ot = float(sum(to_seat(state))) if state.seat is not None else 0.0
    return Distances.saturated(d_go, d_hgo, d_fo, d_ot)


def to_seat(state: EndState) -> tuple[float, float]:
    """How far the object's base still is from its seat: horizontally to the seat's axis, and vertically."""
    return (float(np.linalg.norm(state.object_base[:2] - state.seat[:2])),
            float(abs(state.object_base[2] - state.seat[2])))


def across_the_pads(state: EndState) -> float:
    """How far from the part's axis the fingers closed, across the pads (the whole horizontal distance
    where the closing direction is not known); infinite where the gripper never closed at a grasp."""
    if state.grasp_target is None:
        return np.inf
    delta = (state.grasp_target - state.object_centre)[:2]
    if state.grasp_across is None:
        return float(np.linalg.norm(delta))
    return abs(float(np.dot(delta, state.grasp_across)))


def judge(name: str, state: EndState, criteria: Criteria | None, reward: str = "eq6") -> ActionOutcome:
    """Flags, distances and reward of one action; `criteria` is None for an action without a target."""
    centered = inserted = False
    if state.seat is not None and criteria is not None:
        centered = criteria.offset_within(state.object_base[:2] - state.seat[:2])
        inserted = bool(state.grasped and centered and state.object_base[2] - state.seat[2] <= criteria.seat_tolerance
                        and state.tilt_deg <= criteria.max_tilt_deg)
    d = distances(state)
    success = inserted if state.seat is not None else state.grasped
    aligned = state.grasped and (criteria is None or (
        criteria.turn_allowed(state.grasp_yaw)
        and (criteria.grasp_tolerance is None or across_the_pads(state) <= criteria.grasp_tolerance)
        and (criteria.pick_tolerance is None or d.d_hgo <= criteria.pick_tolerance)))
    return ActionOutcome(
        name=name, grasped=state.grasped, collided=state.collided, centered=centered, inserted=inserted,
        success=success, reward=REWARDS[reward](state.grasped, state.collided, d), distances=d,
        collisions=list(state.collisions), state=state, aligned=aligned,
        grasp_reward=grasp_reward(d) if criteria is not None and criteria.judges_pick() else None,
        place_reward=None if state.seat is None or reward != "eq6" else place_reward(
            state.grasped, state.collided, d, *to_seat(state)),
    )


def goal_reached(goal: str, judged, whole, decides_task: bool) -> bool:
    """Whether a stage's goal holds, from the record of the action tuned (`judged`) and of the whole task.
    The last action's success is the task's: it must also leave every earlier part in place (the lid may
    close the container and knock it out of the holder). An earlier action must also have run all its
    skills: a container that slid into its seat after its insertion gave up is seated, but the task stops
    there and the next part is never placed."""
    if goal == "success" and decides_task:
        return judged.success and whole.success
    if goal == "success":
        return judged.success and whole.failure is None
    return bool(getattr(judged, goal))
