"""The simulated work cell of one task: world, table, robot and objects, reset to one initial state."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..spec.schema import Hole, ObjectSpec, TaskSpec
from .bullet import pb
from .robot import Panda
from .shapes import build_shapes
from .world import World

TABLE_HALF_EXTENTS = (0.75, 0.75, 0.02)
TABLE_CENTER = (0.35, 0.0, -0.02)
MAX_REACH = 5.0  # m from the robot's base: an object further away was thrown by an exploding contact


@dataclass
class SimObject:
    name: str
    spec: ObjectSpec
    collision: int
    visual: int
    origin_height: float  # of the body origin (centre of mass) above the table
    body: int = -1
    placement: tuple[float, float] | None = None  # where it truly stands (x, y); None: its spec position

    @property
    def fixed(self) -> bool:
        return isinstance(self.spec, Hole)

    @property
    def position(self) -> tuple[float, float]:
        return self.placement if self.placement is not None else tuple(self.spec.position)

    @property
    def frame(self) -> np.ndarray:
        """The true frame at the start: base centre on the table, or a hole's opening centre."""
        x, y = self.position
        return np.array([x, y, self.origin_height if self.fixed else 0.0])


class Cell:
    """World + robot + objects. Every execution starts from `reset()`, the same initial state.

    `reset` re-creates the movable objects instead of restoring a saved state: PyBullet's
    restoreState keeps contact-solver caches of the previous execution, which made results
    depend on what ran before.
    """

    def __init__(self, spec: TaskSpec, gui: bool = False):
        self.spec = spec
        self.world = World(spec.physics, gui=gui)
        with self.world.drawing_paused():
            self._build(spec)

    def _build(self, spec: TaskSpec) -> None:
        b = self.bullet = self.world.bullet
        col = b.createCollisionShape(pb.GEOM_BOX, halfExtents=TABLE_HALF_EXTENTS)
        vis = b.createVisualShape(pb.GEOM_BOX, halfExtents=TABLE_HALF_EXTENTS, rgbaColor=[0.85, 0.8, 0.7, 1])
        self.table = b.createMultiBody(0, col, vis, TABLE_CENTER)
        b.changeDynamics(self.table, -1, lateralFriction=spec.physics.table_friction)
        self.robot = Panda(b, spec.physics, spec.home)
        self.wrench = np.zeros(6)  # wrist F/T reading of the last step, read once per step
        self.world.step_hooks.append(self._sense)
        self.objects: dict[str, SimObject] = {}
        for name, obj in spec.objects.items():
            collision, visual, height = build_shapes(b, obj)
            self.objects[name] = SimObject(name, obj, collision, visual, height)
            self._spawn(self.objects[name])
        self.reset()

    def _spawn(self, obj: SimObject) -> None:
        x, y = obj.position
        orn = pb.getQuaternionFromEuler([0, 0, obj.spec.yaw])
        mass = 0.0 if obj.fixed else obj.spec.mass
        obj.body = self.bullet.createMultiBody(mass, obj.collision, obj.visual, [x, y, obj.origin_height], orn)
        self.bullet.changeDynamics(obj.body, -1, lateralFriction=obj.spec.friction)

    def reset(self, displacement: dict[str, tuple[float, float]] | None = None) -> None:
        """The initial state, with the objects named in `displacement` moved by (dx, dy) from where their
        spec puts them (how a recording moves the true object while the robot's belief stays put)."""
        with self.world.drawing_paused():
            self._reset(displacement or {})

    def _reset(self, displacement: dict[str, tuple[float, float]]) -> None:
        self.robot.reset()
        # All movable bodies go, newest first, then come back in spec order: the same ids in the same
        # internal order every time. Removing and re-creating them one by one left PyBullet's body
        # order (which the solver and its sorted pairs follow) alternating between executions, and a
        # result depended on the execution before (measured on the assembly).
        for body in sorted((o.body for o in self.objects.values() if not o.fixed), reverse=True):
            self.bullet.removeBody(body)
        for name, obj in self.objects.items():
            before = obj.position
            shift = displacement.get(name)
            obj.placement = None if shift is None else (obj.spec.position[0] + float(shift[0]),
                                                        obj.spec.position[1] + float(shift[1]))
            if not obj.fixed:
                self._spawn(obj)
            elif obj.position != before:  # a fixed body is moved, not re-created (its id stays)
                x, y = obj.position
                self.bullet.resetBasePositionAndOrientation(obj.body, [x, y, obj.origin_height],
                                                            pb.getQuaternionFromEuler([0, 0, obj.spec.yaw]))
        self.world.steps = 0
        for _ in range(max(1, round(self.spec.physics.reset_settle_time / self.world.dt))):  # arm at rest
            self.world.step()

    def _sense(self) -> None:
        self.wrench = self.robot.wrench()

    def body_names(self) -> dict[int, str]:
        names = {o.body: n for n, o in self.objects.items()}
        names[self.table] = "table"
        names[self.robot.body] = "robot"
        return names

    def _named(self, bodies: set[int]) -> set[str]:
        names = self.body_names()
        return {names.get(b, str(b)) for b in bodies}

    def robot_touches(self) -> set[str]:
        """Names of what the robot is in contact with."""
        return self._named(self.robot.touched_bodies())

    def object_touches(self, name: str) -> set[str]:
        """Names of what an object is in contact with."""
        return self._named({c[2] for c in self.bullet.getContactPoints(bodyA=self.objects[name].body)})

    def held_by_both_fingers(self, name: str) -> bool:
        return self.robot.touches_with_both_fingers(self.objects[name].body)

    def base_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """Current position of an object's base centre and its orientation quaternion."""
        obj = self.objects[name]
        pos, orn = self.bullet.getBasePositionAndOrientation(obj.body)
        rot = np.array(pb.getMatrixFromQuaternion(orn)).reshape(3, 3)
        return np.array(pos) - rot[:, 2] * obj.origin_height, np.array(orn)

    def divergence(self) -> str | None:
        """Why the simulation can no longer be trusted (a non-finite or exploding pose), or None."""
        for name, obj in self.objects.items():
            if obj.fixed:
                continue
            position, _ = self.bullet.getBasePositionAndOrientation(obj.body)
            if not np.all(np.isfinite(position)):
                return f"simulation diverged: {name}'s pose is not finite"
            if np.linalg.norm(position) > MAX_REACH:
                return f"simulation diverged: {name} flew {np.linalg.norm(position):.1f} m away"
            if position[2] < -2 * TABLE_HALF_EXTENTS[2] - 0.01:
                return f"simulation diverged: {name} fell through the table"
        tcp, _ = self.robot.tcp_pose()
        if not np.all(np.isfinite(tcp)):
            return "simulation diverged: the robot's pose is not finite"
        return None

    def current_frame(self, name: str) -> tuple[np.ndarray, float]:
        """An object's frame as it stands now (base centre, or a hole's opening) and its yaw."""
        obj = self.objects[name]
        if obj.fixed:
            return obj.frame.copy(), obj.spec.yaw
        base, orn = self.base_pose(name)
        return base, float(pb.getEulerFromQuaternion(orn)[2])

    def tilt_deg(self, name: str) -> float:
        _, orn = self.bullet.getBasePositionAndOrientation(self.objects[name].body)
        up = np.array(pb.getMatrixFromQuaternion(orn))[8]
        return float(np.degrees(np.arccos(np.clip(up, -1.0, 1.0))))

    def close(self) -> None:
        self.world.close()
