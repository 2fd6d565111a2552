"""PyBullet versions of the generic model's objects: the peg-in-hole task with the peg replaced by
a box, cylinder, cone or sphere, the hole made to fit it, and the generic model's parameter bounds
(so that the simulator-backed generic environment can execute whatever the model proposes)."""

from __future__ import annotations

from importlib import resources

import yaml

from ..spec.loader import TaskDefinition, task_from_dict
from .cell_model import ObjectGeometry
from .envs import GENERIC_SPACE, generic_hole, nominal_parameters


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
