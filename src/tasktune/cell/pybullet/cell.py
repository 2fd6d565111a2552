"""The PyBullet cell of one task: world, table, robot and objects, built anew for every execution; the
cell protocol's implementation on a simulator, with its ground truth for the truth judge."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...spec.schema import Hole, ObjectSpec, TaskSpec
from ..protocol import CellError, Path, Probe
from .bullet import pb
from .motions import GripperMove, Move, ProbeMove, SpiralMove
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


class PyBulletCell:
    """PyBullet: a Franka Panda with a wrist force/torque sensor, the task's objects built in code (default).

    World + robot + objects. Every execution starts from `reset()`: a world built anew, table, robot
    and objects in the same order, so that an execution is a function of its task, parameters and
    scenario only, whatever the process executed before (tested bit for bit against fresh processes).

    `visual` loads the robot's visual meshes, which only pictures need (the GUI has them always); the
    physics is the same without them (tested)."""

    name = "pybullet"
    senses_truth = True  # the simulator's poses and contacts
    errors = (pb.error, CellError)  # what a refused command raises: the execution fails, the process goes on

    def __init__(self, spec: TaskSpec, gui: bool = False, visual: bool = False):
        self.spec = spec
        self.visual = gui or visual
        self.world = World(spec.physics, gui=gui)
        self._wrench = np.zeros(6)  # wrist F/T reading of the last step, read once per step
        self.on_sample: list = []  # (time, wrench) after every simulation step: force recorders
        self.world.step_hooks.append(self._sense)
        self.objects: dict[str, SimObject] = {name: SimObject(name, obj) for name, obj in spec.objects.items()}
        self.truth = self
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
        self._wrench = self.robot.wrench()
        for listener in self.on_sample:
            listener(self.world.time, self._wrench)

    # ------------------------------------------------------------------ the protocol

    @property
    def time(self) -> float:
        return self.world.time

    @property
    def steps(self) -> int:
        return self.world.steps

    def wrench(self) -> np.ndarray:
        return self._wrench

    def commanded_tcp(self) -> tuple[np.ndarray, np.ndarray]:
        return self.robot.tcp_target

    def tcp(self) -> tuple[np.ndarray, np.ndarray]:
        return self.robot.tcp_pose()

    def move(self, path: Path, holding: str | None) -> Move:
        return Move(self, path, holding)

    def probe(self, probe: Probe) -> ProbeMove:
        return ProbeMove(self, probe)

    def search(self, spiral) -> SpiralMove:
        return SpiralMove(self, spiral)

    def gripper(self, width: float, force: float, timeout: float) -> GripperMove:
        return GripperMove(self, width, force, timeout)

    def gripper_width(self) -> float:
        return self.robot.opening()

    def detected_frame(self, name: str, vision_error: np.ndarray | None, moved: bool) -> tuple[np.ndarray, float]:
        """The simulated vision system: the true frame (as it stands now, if an earlier action moved the
        object; else where it stood at the start) plus the scenario's localization error."""
        if moved:
            frame, yaw = self.current_frame(name)
        else:
            frame, yaw = self.objects[name].frame.copy(), self.objects[name].spec.yaw
        if vision_error is not None:
            frame[:2] += vision_error
        return frame, yaw

    def holds(self, name: str) -> bool:
        return self.held_by_both_fingers(name)

    def problem(self) -> str | None:
        """A simulation that diverged, or ran out of simulated time."""
        physics = self.spec.physics
        late = self.world.steps > int(physics.max_sim_time / physics.time_step)
        return self.divergence() or (f"timeout after {physics.max_sim_time:g} s of simulated time" if late else None)

    def settle(self) -> None:
        """Released objects come to rest (not after a divergence)."""
        if self.divergence() is None:
            for _ in range(round(self.spec.physics.settle_time / self.spec.physics.time_step)):
                self.world.step()

    def watch(self, camera) -> None:
        camera.attach(self)

    def unwatch(self, camera) -> None:
        camera.detach(self)

    # ------------------------------------------------------------------ ground truth

    def object_spec(self, name: str) -> ObjectSpec:
        return self.objects[name].spec

    def start_frame(self, name: str) -> np.ndarray:
        return self.objects[name].frame

    def final_poses(self) -> dict[str, dict[str, list]]:
        poses = {}
        for name, obj in self.objects.items():
            if not obj.fixed:
                pos, orn = self.base_pose(name)
                poses[name] = {"position": _rounded(pos), "orientation": _rounded(orn)}
        return poses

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


def _rounded(values) -> list[float | None]:
    """JSON-ready coordinates; a diverged simulation's non-finite ones become None."""
    return [round(float(v), 6) if np.isfinite(v) else None for v in values]
