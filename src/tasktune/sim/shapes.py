"""Collision and visual shapes built in code for every object type (nothing is downloaded).

Each builder returns (collision shape, visual shape, origin height): the height of the body's
origin (its centre of mass) above the table point under the object.
"""

from __future__ import annotations

import numpy as np

from ..spec.schema import ROUND_HOLE_WALLS, Box, Cone, Cylinder, Hole, ObjectSpec, Sphere
from .bullet import pb

# PyBullet drops the 17th piece of a compound shape silently (measured: a hole of 16 walls and a
# floor loses its floor).
MAX_COMPOUND_PIECES = 16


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
        vertices, indices = frustum_mesh(obj.radius, top, obj.height, z_offset=-z_c)
        col = bullet.createCollisionShape(pb.GEOM_MESH, vertices=vertices)
        vis = bullet.createVisualShape(pb.GEOM_MESH, vertices=vertices, indices=indices, rgbaColor=obj.color)
        return col, vis, z_c
    if isinstance(obj, Hole):
        return hole_shapes(bullet, obj)
    raise TypeError(f"no shape builder for {type(obj).__name__}")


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
    t, depth, r = obj.wall, obj.depth, obj.radius
    walls = ROUND_HOLE_WALLS if obj.profile == "round" else 4
    if obj.profile == "round":
        half_len = (r + t) * np.tan(np.pi / walls)
    else:
        half_len = r + t
    boxes = []
    for k in range(walls):
        a = 2 * np.pi * k / walls
        pos = [(r + t / 2) * np.cos(a), (r + t / 2) * np.sin(a), -depth / 2]
        boxes.append(([t / 2, half_len, depth / 2], pos, list(pb.getQuaternionFromEuler([0, 0, a]))))
    if len(boxes) > MAX_COMPOUND_PIECES:
        raise ValueError(f"{len(boxes)} walls exceed PyBullet's {MAX_COMPOUND_PIECES} pieces per compound shape")
    return boxes


def hole_shapes(bullet, obj: Hole):
    boxes = hole_wall_boxes(obj)
    halves, positions, orientations = (list(x) for x in zip(*boxes))
    n = len(boxes)
    col = bullet.createCollisionShapeArray(
        [pb.GEOM_BOX] * n, halfExtents=halves, collisionFramePositions=positions,
        collisionFrameOrientations=orientations,
    )
    vis = bullet.createVisualShapeArray(
        [pb.GEOM_BOX] * n, halfExtents=halves, visualFramePositions=positions,
        visualFrameOrientations=orientations, rgbaColors=[obj.color] * n,
    )
    # The body origin is the centre of the opening, depth above the table.
    return col, vis, obj.depth
