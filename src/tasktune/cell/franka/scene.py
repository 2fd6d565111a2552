"""The task file's objects as MJCF bodies in franky-sim's MuJoCo scene, built in code (nothing downloaded),
and the wrist force/torque sensor the simulated Franka reports as its wrench.

Every body's frame is the object's frame of the task file: a part's base centre on the table (z = 0, the
scene's floor), a hole's opening centre. The pieces are the PyBullet cell's own (a hole's ring of walls,
a container's floor and walls), so both physics engines collide the same geometry.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np

from ...spec.schema import Box, Cone, Container, Cylinder, Hole, ObjectSpec, Prism, Sphere, TaskSpec
from ..pybullet.shapes import container_boxes, frustum_mesh, hole_wall_boxes, prism_mesh

HAND = "robot0_hand"
FINGERS = ("robot0_left_finger", "robot0_right_finger")
SENSOR_SITE = "tasktune_wrist"
# m: torsional friction, so a part held by two finger pads does not pivot about the line between them
TORSION = 0.03
FORCE, TORQUE = "tasktune_wrist_force", "tasktune_wrist_torque"


def _v(values) -> str:
    return " ".join(f"{float(v):.6g}" for v in values)


def _quat_wxyz(xyzw) -> str:
    x, y, z, w = xyzw
    return _v((w, x, y, z))


def _geoms(obj: ObjectSpec, name: str, asset: ET.Element) -> list[dict[str, str]]:
    """The collision geoms of an object in its own frame (MJCF attributes, one dict each)."""
    if isinstance(obj, Cylinder):
        return [dict(type="cylinder", size=_v((obj.radius, obj.height / 2)), pos=_v((0, 0, obj.height / 2)))]
    if isinstance(obj, Box):
        return [dict(type="box", size=_v(np.array(obj.size) / 2), pos=_v((0, 0, obj.size[2] / 2)))]
    if isinstance(obj, Sphere):
        return [dict(type="sphere", size=_v((obj.radius,)), pos=_v((0, 0, obj.radius)))]
    if isinstance(obj, (Prism, Cone)):
        if isinstance(obj, Prism):
            vertices, _ = prism_mesh(obj.profile, obj.width / 2, obj.height)
        else:
            vertices, _ = frustum_mesh(obj.radius, obj.top_radius or obj.radius / 2, obj.height)
        ET.SubElement(asset, "mesh", name=f"{name}_mesh", vertex=_v(np.ravel(vertices)))
        return [dict(type="mesh", mesh=f"{name}_mesh")]
    boxes = container_boxes(obj) if isinstance(obj, Container) else hole_wall_boxes(obj)
    return [dict(type="box", size=_v(half), pos=_v(pos), quat=_quat_wxyz(quat)) for half, pos, quat in boxes]


def add_object(scene: ET.Element, worldbody: ET.Element, name: str, obj: ObjectSpec, xy) -> None:
    """One object as a body: a hole fixed to the world, every other part free, its mass spread over its
    pieces by volume."""
    asset = scene.find("asset")
    fixed = isinstance(obj, Hole)
    z = obj.depth if fixed else 0.0
    body = ET.SubElement(worldbody, "body", name=name, pos=_v((xy[0], xy[1], z)), euler=_v((0, 0, obj.yaw)))
    if not fixed:
        ET.SubElement(body, "freejoint", name=f"{name}_joint")
    geoms = _geoms(obj, name, asset)
    volumes = [_volume(g) for g in geoms]
    for k, (geom, volume) in enumerate(zip(geoms, volumes)):
        attributes = dict(geom, name=f"{name}_{k}", friction=_v((obj.friction, TORSION, 0.0001)),
                          rgba=_v(obj.color), condim="4", solref="0.002 1", solimp="0.95 0.99 0.001")
        if not fixed:
            attributes["mass"] = f"{obj.mass * volume / sum(volumes):.6g}"
        ET.SubElement(body, "geom", attributes)


def _volume(geom: dict[str, str]) -> float:
    size = [float(v) for v in geom.get("size", "1").split()]
    if geom["type"] == "box":
        return 8 * math.prod(size)
    if geom["type"] == "cylinder":
        return math.pi * size[0] ** 2 * 2 * size[1]
    return 1.0


def build_scene(sim, spec: TaskSpec, placements: dict[str, tuple[float, float]]) -> None:
    """The task's objects where they truly stand, stiffer friction cones for grasps, and the wrist
    force/torque sensor (a site in the hand: what O_F_ext_hat_K will report)."""
    option = sim.scene.find("option")
    if option is None:
        option = ET.SubElement(sim.scene, "option")
    # A held peg creeps along the pads while the arm moves (MuJoCo's soft friction): 1.75 mm in
    # transport with elliptic cones, under 1 mm with pyramidal ones at impratio 10 (other impratios,
    # friction, condim and timestep did not help; noslip kept the tilt a pick gave the peg and jammed
    # more insertions: diagnostics/in_hand_offset.py)
    option.set("cone", "pyramidal")
    option.set("impratio", "10")
    for name, obj in spec.objects.items():
        add_object(sim.scene, sim.worldbody, name, obj, placements.get(name, obj.position))
    hand = next(b for b in sim.worldbody.iter("body") if b.get("name") == HAND)
    ET.SubElement(hand, "site", name=SENSOR_SITE, pos="0 0 0", size="0.005")
    sensors = sim.scene.find("sensor")
    if sensors is None:
        sensors = ET.SubElement(sim.scene, "sensor")
    ET.SubElement(sensors, "force", name=FORCE, site=SENSOR_SITE)
    ET.SubElement(sensors, "torque", name=TORQUE, site=SENSOR_SITE)
