"""Rewards as pure functions of measured distances: eq. (6) of the position models and eq. (7) of the
force models."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

# Saturation limits of eq. (6), metres.
D_OT_MAX, D_HGO_MAX, D_FO_MAX, D_GO_MAX = 0.7, 0.3, 0.3, 0.7


@dataclass(frozen=True)
class Distances:
    """The distances of eq. (6), saturated at the paper's limits.

    d_go:  grasp position to the object's centre (3-D).
    d_hgo: the same, in the horizontal plane only.
    d_fo:  height of the grasp position above the floor (the table), which the collision
           region rewards: "it must move centrally and above the object".
    d_ot:  what the object (its base centre) still has to travel to its target at the end:
           horizontally to the hole's axis plus vertically to the hole's floor.
    """

    d_go: float
    d_hgo: float
    d_fo: float
    d_ot: float

    @classmethod
    def saturated(cls, d_go: float, d_hgo: float, d_fo: float, d_ot: float) -> "Distances":
        def saturate(value: float, limit: float) -> float:  # not finite (a diverged simulation): far
            return float(np.clip(np.nan_to_num(value, nan=limit, posinf=limit, neginf=0.0), 0, limit))

        return cls(saturate(d_go, D_GO_MAX), saturate(d_hgo, D_HGO_MAX), saturate(d_fo, D_FO_MAX),
                   saturate(d_ot, D_OT_MAX))

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


def eq6_reward(grasped: bool, collided: bool, d: Distances) -> float:
    """Eq. (6): [0.3, 1] grasped, [-0.3, 0.3] collision, [-1, -0.3] otherwise."""
    if grasped:
        return 1.0 - d.d_ot
    if collided:
        return 0.0 - d.d_hgo + d.d_fo
    return -0.3 - d.d_go


def grasp_reward(d: Distances) -> float:
    """What the pick stage of a part that must enter its cavity square is judged on: how far from the
    part's axis the gripper closed (d_hgo), held or not, in [0.7, 1]. A pick stage does not tune the
    place, so where the part ended would only be noise to it; an off-centre pick turns a flat-sided
    part in the hand. Squared, it is a paraboloid of known curvature (GRASP_CURVATURE): BOBYQA's pick
    stage of the assembly's parts (x and y) takes 4 executions, the start, one design point per axis
    and the step to its top (Powell's full design and one model step: 6-7; the cone, 1 - d_hgo, over
    x, y and z: 8-42)."""
    return 1.0 - d.d_hgo ** 2 / D_HGO_MAX


GRASP_CURVATURE = 1.0 / D_HGO_MAX  # grasp_reward's, per m^2 of the pick's horizontal distance

PLACE_SCALE = 0.01  # m: the squared horizontal distance over it equals eq. (6)'s distance at 1 cm


def place_reward(grasped: bool, collided: bool, d: Distances, horizontal: float, vertical: float) -> float:
    """What a model-based optimizer's place stage is judged on: eq. (6) with the part's horizontal
    distance to the seat's axis squared (h^2 / 1 cm, eq. (6)'s h at 1 cm). A part jammed on the rim
    stands at one height whatever its offset, so eq. (6) is a cone there, which a quadratic model fits
    badly; squared, it is the paraboloid that BOBYQA's model fits exactly, and its minimum, the seat's
    axis, is a model step away from the design. A part not held is judged as eq. (6) judges it."""
    if not grasped:
        return eq6_reward(grasped, collided, d)
    return 1.0 - float(np.clip(vertical, 0.0, D_OT_MAX)) - float(np.clip(horizontal, 0.0, D_OT_MAX)) ** 2 / PLACE_SCALE


PLACE_CURVATURE = 1.0 / PLACE_SCALE  # place_reward's, per m^2 of the part's horizontal distance


def eq7_reward(in_known_range: bool, d_correct: float, d_theoretical: float) -> float:
    """Eq. (7) of the force models: [0, 1] inside the recorded area, [-1, 0] outside."""
    if in_known_range:
        return 1.0 - float(np.clip(d_correct, 0, 1))
    return 0.0 - float(np.clip(d_theoretical, 0, 1))


REWARDS = {"eq6": eq6_reward}
