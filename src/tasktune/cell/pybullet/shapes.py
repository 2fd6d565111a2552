"""Collision and visual shapes built in code for every object type (nothing is downloaded).

Each builder returns (collision shape, visual shape, origin height): the height of the body's
origin (its centre of mass) above the table point under the object.
"""

from __future__ import annotations

import numpy as np

from ...spec.geometry import ROUND_HOLE_WALLS, SIDES, flat_normals, polygon_corners
from ...spec.schema import Box, Cone, Container, Cylinder, Hole, ObjectSpec, Prism, Sphere
from .bullet import pb

# PyBullet drops the 17th piece of a compound shape silently (measured: a hole of 16 walls and a
# floor loses its floor).
MAX_COMPOUND_PIECES = 16
# PyBullet collides a mesh's convex hull with a margin around it (measured: 1 mm; primitives have
# none), so a hull built to size acts 1 mm larger on every side and 2 mm taller.
MESH_MARGIN = 0.001


def build_shapes(bullet, obj: ObjectSpec) -> tuple[int, int, float]:
    if isinstance(obj, Cylinder):
        col = bullet.createCollisionShape(pb.GEOM_CYLINDER, radius=obj.radius, height=obj.height)
        vis = bullet.createVisualShape(pb.GEOM_CYLINDER, radius=obj.radius, length=obj.height, rgbaColor=obj.color)
        return col, vis, obj.height / 2
    if isinstance(obj, Box):
        half = [s / 2 for s in obj.size]
        col = bullet.createCollisionShape(pb.GEOM_BOX, halfExtents=half)
        vis = bullet.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=obj.color)
        return col, vis, obj.size[2] / 2
    if isinstance(obj, Sphere):
        col = bullet.createCollisionShape(pb.GEOM_SPHERE, radius=obj.radius)
        vis = bullet.createVisualShape(pb.GEOM_SPHERE, radius=obj.radius, rgbaColor=obj.color)
        return col, vis, obj.radius
    if isinstance(obj, Cone):
        top = obj.top_radius or obj.radius / 2
        z_c = frustum_centroid_height(obj.radius, top, obj.height)
        vertices, indices = frustum_mesh(obj.radius - MESH_MARGIN, top - MESH_MARGIN, obj.height - 2 * MESH_MARGIN,
                                         z_offset=-z_c + MESH_MARGIN)
        col = bullet.createCollisionShape(pb.GEOM_MESH, vertices=vertices)
        vis = bullet.createVisualShape(pb.GEOM_MESH, vertices=vertices, indices=indices, rgbaColor=obj.color)
        return col, vis, z_c
    if isinstance(obj, Prism):  # the hull is built one collision margin smaller: it collides at its true size
        vertices, indices = prism_mesh(obj.profile, obj.width / 2 - MESH_MARGIN, obj.height - 2 * MESH_MARGIN,
                                       z_offset=-obj.height / 2 + MESH_MARGIN)
        col = bullet.createCollisionShape(pb.GEOM_MESH, vertices=vertices)
        vis = bullet.createVisualShape(pb.GEOM_MESH, vertices=vertices, indices=indices, rgbaColor=obj.color)
        return col, vis, obj.height / 2
    if isinstance(obj, Container):
        return box_compound(bullet, container_boxes(obj), obj.color)
    if isinstance(obj, Hole):
        boxes = hole_wall_boxes(obj)
        col, vis, _ = box_compound(bullet, boxes, obj.color, centre=False)
        return col, vis, obj.depth  # the body origin is the centre of the opening, depth above the table
    raise TypeError(f"no shape builder for {type(obj).__name__}")


def prism_mesh(profile: str, inscribed: float, height: float, z_offset: float = 0.0):
    """Vertices and triangle indices of a straight prism (its collision shape is their hull)."""
    corners = polygon_corners(profile, inscribed)
    n = len(corners)
    vertices = [[x, y, z_offset] for x, y in corners] + [[x, y, z_offset + height] for x, y in corners]
    indices: list[int] = []
    for i in range(n):
        j = (i + 1) % n
        indices += [i, j, n + j, i, n + j, n + i]  # side
    for i in range(1, n - 1):
        indices += [0, i + 1, i, n, n + i, n + i + 1]  # bottom and top fans
    return vertices, indices


def ring_boxes(profile: str, inscribed: float, thickness: float, z0: float, z1: float):
    """(half extents, position, orientation) of the walls of a square or hexagonal ring whose inside
    is `inscribed` from the axis: one box per side, long enough to close the corners."""
    half_len = (inscribed + thickness) * np.tan(np.pi / SIDES[profile])
    boxes = []
    for a in flat_normals(profile):  # one wall per flat, facing it
        centre = inscribed + thickness / 2
        boxes.append(([thickness / 2, half_len, (z1 - z0) / 2], [centre * np.cos(a), centre * np.sin(a), (z0 + z1) / 2],
                      list(pb.getQuaternionFromEuler([0, 0, a]))))
    return boxes


SHELL = 0.003  # m, thickness of a container's walls on either side


def container_boxes(obj: Container):
    """A container of boxes (convex pieces): its closed end, a ring of walls around the cavity and,
    where the outside's profile differs, a thin outer shell; hollow between them, which no contact
    can reach. Positions in the part's frame (base, or a lid's rim, at z = 0)."""
    h, floor = obj.height, obj.floor
    outer, inner = obj.width / 2, obj.cavity_width / 2
    z_closed = (0.0, floor) if obj.opening == "up" else (h - floor, h)
    z_open = (floor, h) if obj.opening == "up" else (0.0, h - floor)
    boxes = [([outer, outer, floor / 2], [0.0, 0.0, sum(z_closed) / 2], [0, 0, 0, 1])]
    if obj.profile == obj.cavity_profile:
        boxes += ring_boxes(obj.profile, inner, outer - inner, *z_open)
    else:
        boxes += ring_boxes(obj.cavity_profile, inner, SHELL, *z_open)
        boxes += ring_boxes(obj.profile, outer - SHELL, SHELL, *z_open)
    if len(boxes) > MAX_COMPOUND_PIECES:
        raise ValueError(f"{len(boxes)} pieces exceed PyBullet's {MAX_COMPOUND_PIECES} per compound shape")
    return boxes


def box_compound(bullet, boxes, color, centre: bool = True):
    """One collision and one visual shape of boxes; with `centre`, the body origin is their centre of
    mass (the pieces' volumes, uniform density), returned as the origin's height above the base."""
    halves, positions, orientations = (list(x) for x in zip(*boxes))
    height = 0.0
    if centre:
        volumes = np.array([np.prod(h) for h in halves])
        height = float(np.sum(volumes * np.array([p[2] for p in positions])) / volumes.sum())
        positions = [[p[0], p[1], p[2] - height] for p in positions]
    n = len(boxes)
    col = bullet.createCollisionShapeArray([pb.GEOM_BOX] * n, halfExtents=halves, collisionFramePositions=positions,
                                           collisionFrameOrientations=orientations)
    vis = bullet.createVisualShapeArray([pb.GEOM_BOX] * n, halfExtents=halves, visualFramePositions=positions,
                                        visualFrameOrientations=orientations, rgbaColors=[color] * n)
    return col, vis, height


def frustum_centroid_height(radius: float, top_radius: float, height: float) -> float:
    r2, rr, t2 = radius**2, radius * top_radius, top_radius**2
    return height * (r2 + 2 * rr + 3 * t2) / (4 * (r2 + rr + t2))


def frustum_mesh(radius: float, top_radius: float, height: float, segments: int = 24, z_offset: float = 0.0):
    """Vertices and triangle indices of a truncated cone; the collision shape is their hull."""
    angles = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    z0, z1 = z_offset, height + z_offset
    bottom = [[radius * np.cos(a), radius * np.sin(a), z0] for a in angles]
    top = [[top_radius * np.cos(a), top_radius * np.sin(a), z1] for a in angles]
    vertices = bottom + top + [[0.0, 0.0, z0], [0.0, 0.0, z1]]
    cb, ct = 2 * segments, 2 * segments + 1
    indices: list[int] = []
    for i in range(segments):
        j = (i + 1) % segments
        indices += [i, j, segments + j, i, segments + j, segments + i]  # side
        indices += [cb, j, i, ct, segments + i, segments + j]  # caps
    return vertices, indices


def hole_wall_boxes(obj: Hole) -> list[tuple[list[float], list[float], list[float]]]:
    """(half extents, position, orientation) of the walls around the hole, floor excluded.

    A round hole is a 16-gon of walls whose inscribed radius is the hole radius; the table is
    the floor, so the compound stays within PyBullet's 16-piece limit.
    """
    if obj.profile != "round":
        return ring_boxes(obj.profile, obj.radius, obj.wall, -obj.depth, 0.0)
    t, depth, r = obj.wall, obj.depth, obj.radius
    walls = ROUND_HOLE_WALLS
    half_len = (r + t) * np.tan(np.pi / walls)
    boxes = []
    for k in range(walls):
        a = 2 * np.pi * k / walls
        pos = [(r + t / 2) * np.cos(a), (r + t / 2) * np.sin(a), -depth / 2]
        boxes.append(([t / 2, half_len, depth / 2], pos, list(pb.getQuaternionFromEuler([0, 0, a]))))
    return boxes
