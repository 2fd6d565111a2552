"""The Generic position model's objects: a box, cylinder, cone or sphere of a sampled size, its hole made
to fit it, the generic model's parameter bounds, and the same as a PyBullet task (the peg-in-hole task
with the peg replaced), so that the simulator-backed generic environment executes what it proposes."""

from __future__ import annotations

from importlib import resources

import numpy as np
import yaml

from ..spec.loader import TaskDefinition, task_from_dict
from ..spec.params import Parameter, ParameterSpace
from ..spec.schema import Hole
from .cell_model import ObjectGeometry

# Object families of the generic model: dimension ranges (metres).
GENERIC_RANGES = {"radius": (0.02, 0.035), "height": (0.06, 0.12)}
GENERIC_SPACE = ParameterSpace([
    Parameter("grasp.x", 0.0, -0.04, 0.04, 0.01), Parameter("grasp.y", 0.0, -0.04, 0.04, 0.01),
    Parameter("grasp.z", 0.08, 0.02, 0.14, 0.01), Parameter("insert.x", 0.0, -0.04, 0.04, 0.01),
    Parameter("insert.y", 0.0, -0.04, 0.04, 0.01), Parameter("insert.z", 0.1, 0.03, 0.2, 0.01),
])
GRASP_BELOW_TOP = 0.015  # nominal TCP depth below an object's top (a sphere is grasped at its equator)
APPROACH_ABOVE_OPENING = 0.015  # nominal height of the object's base above the hole at the insertion pose
GENERIC_CLEARANCE = 0.002  # the hole is this much wider than the object (radius, or half-width)


def nominal_parameters(obj: ObjectGeometry) -> np.ndarray:
    grasp_z = obj.radius if obj.shape == "sphere" else obj.height - GRASP_BELOW_TOP
    return np.array([0.0, 0.0, grasp_z, 0.0, 0.0, grasp_z + APPROACH_ABOVE_OPENING])


def hole_depth_for(obj: ObjectGeometry) -> float:
    return obj.radius if obj.shape == "sphere" else 0.7 * obj.height


def generic_hole(obj: ObjectGeometry, position=(0.0, 0.0)) -> Hole:
    """The hole that fits a generic object: square for a box, round otherwise."""
    return Hole(shape="hole", radius=obj.radius + GENERIC_CLEARANCE, depth=hole_depth_for(obj), position=position,
                profile="square" if obj.shape == "box" else "round")


def generic_clearance(obj: ObjectGeometry) -> float:
    return generic_hole(obj).reach - obj.radius


def generic_task(obj: ObjectGeometry) -> TaskDefinition:
    raw = yaml.safe_load(resources.files("tasktune.tasks").joinpath("peg-in-hole.yaml").read_text())
    peg = raw["objects"]["peg"]
    shape = {"shape": obj.shape, "position": peg["position"], "mass": peg["mass"]}
    if obj.shape == "box":
        shape["size"] = [2 * (obj.half_x or obj.radius), 2 * obj.radius, obj.height]
    elif obj.shape == "sphere":
        shape["radius"] = obj.radius
    else:
        shape.update(radius=obj.radius, height=obj.height)
        if obj.shape == "cone" and obj.top_radius is not None:
            shape["top_radius"] = obj.top_radius
    raw["objects"]["peg"] = shape
    fitted = generic_hole(obj)
    raw["objects"]["hole"].update(radius=fitted.radius, depth=fitted.depth, profile=fitted.profile)
    for parameter, value in zip(GENERIC_SPACE, nominal_parameters(obj)):
        raw["parameters"][parameter.name].update(default=float(value), low=parameter.low, high=parameter.high)
    raw["name"] = f"generic-{obj.shape}"
    return task_from_dict(raw, f"generic-{obj.shape}")
