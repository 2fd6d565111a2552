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
    origin_height: float = 0.0  # of the body origin (centre of mass) above the table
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
    """World + robot + objects. Every execution starts from `reset()`: a world built anew, table, robot
    and objects in the same order, so that an execution is a function of its task, parameters and
    scenario only, whatever the process executed before (tested bit for bit against fresh processes).

    `visual` loads the robot's visual meshes, which only pictures need (the GUI has them always); the
    physics is the same without them (tested)."""

    def __init__(self, spec: TaskSpec, gui: bool = False, visual: bool = False):
        self.spec = spec
        self.visual = gui or visual
        self.world = World(spec.physics, gui=gui)
        self.wrench = np.zeros(6)  # wrist F/T reading of the last step, read once per step
        self.world.step_hooks.append(self._sense)
        self.objects: dict[str, SimObject] = {name: SimObject(name, obj) for name, obj in spec.objects.items()}
        self.reset()

    @property
    def bullet(self):
        return self.world.bullet

    def reset(self, displacement: dict[str, tuple[float, float]] | None = None, watched: bool = False) -> None:
        """The initial state, with the objects named in `displacement` moved by (dx, dy) from where their
        spec puts them (how a recording moves the true object while the robot's belief stays put);
        `watched`: a camera films this execution, so the robot gets its visual meshes."""
        with self.world.drawing_paused():
            self.world.rebuild()
            self._build(displacement or {}, self.visual or watched)

    def _build(self, displacement: dict[str, tuple[float, float]], visual: bool) -> None:
        b, physics = self.bullet, self.spec.physics
        col = b.createCollisionShape(pb.GEOM_BOX, halfExtents=TABLE_HALF_EXTENTS)
        vis = b.createVisualShape(pb.GEOM_BOX, halfExtents=TABLE_HALF_EXTENTS, rgbaColor=[0.85, 0.8, 0.7, 1])
        self.table = b.createMultiBody(0, col, vis, TABLE_CENTER)
        b.changeDynamics(self.table, -1, lateralFriction=physics.table_friction)
        self.robot = Panda(b, physics, self.spec.home, visual=visual)
        for name, obj in self.objects.items():
            shift = displacement.get(name)
            obj.placement = None if shift is None else (obj.spec.position[0] + float(shift[0]),
                                                        obj.spec.position[1] + float(shift[1]))
            self._spawn(obj)
        for _ in range(max(1, round(physics.reset_settle_time / self.world.dt))):  # arm at rest
            self.world.step()

    def _spawn(self, obj: SimObject) -> None:
        collision, visual, obj.origin_height = build_shapes(self.bullet, obj.spec)
        x, y = obj.position
        orn = pb.getQuaternionFromEuler([0, 0, obj.spec.yaw])
        mass = 0.0 if obj.fixed else obj.spec.mass
        obj.body = self.bullet.createMultiBody(mass, collision, visual, [x, y, obj.origin_height], orn)
        self.bullet.changeDynamics(obj.body, -1, lateralFriction=obj.spec.friction)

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
