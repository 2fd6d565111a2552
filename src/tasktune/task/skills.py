"""TOF skills as py_trees behaviours: MoveTo, GripperOperation, TactileMovement.

Each skill is configured in `__init__` from its spec, binds the execution context in
`setup(**kwargs)`, plans in `initialise`, advances one control period (a few simulation
steps) per `update`, and records its force history in `terminate`.
"""

from __future__ import annotations

import numpy as np
import py_trees
from py_trees.common import Status
from scipy.spatial.transform import Rotation

from ..hand import MIN_OBJECT_WIDTH
from ..sim.robot import TOOL_DOWN
from ..spec.schema import GripperSpec, MoveToSpec, TactileSpec
from .context import ExecutionContext


def min_jerk(s: float) -> float:
    """Quintic time law: zero velocity and acceleration at both ends, so guarded moves start softly."""
    s = min(max(s, 0.0), 1.0)
    return s**3 * (10 - 15 * s + 6 * s**2)


def min_jerk_duration(length: float, speed: float, acceleration: float) -> float:
    """Shortest duration of a min-jerk segment whose peak speed and acceleration stay within limits
    (peaks are 1.875 L/T and 5.77 L/T^2)."""
    return max(1.875 * length / speed, np.sqrt(5.7735 * length / acceleration), 0.02)


class Skill(py_trees.behaviour.Behaviour):
    def __init__(self, name: str, spec):
        super().__init__(name)
        self.spec = spec
        self.ctx: ExecutionContext | None = None

    def setup(self, **kwargs) -> None:
        self.ctx = kwargs["context"]

    @property
    def cell(self):
        return self.ctx.cell

    def initialise(self) -> None:
        self.ctx.recorder.begin(self.name)
        self.start()

    def terminate(self, new_status: Status) -> None:
        if self.ctx is not None and new_status in (Status.SUCCESS, Status.FAILURE):
            self.ctx.recorder.end()
            self.ctx.update_grasp()
            self.ctx.skill_ended(self.name)

    def failed(self, reason: str) -> Status:
        self.ctx.fail(self.name, reason)
        return Status.FAILURE

    def start(self) -> None:  # pragma: no cover - every skill overrides it
        raise NotImplementedError

    def advance(self, setpoint=None, check=None) -> Status | None:
        """One tick: solve IK for the TCP pose at the end of the tick, then step the simulation,
        interpolating the joint targets linearly and running `check` after every step.

        Stepping joint targets only once per tick makes them jump, and the wrist sensor then reads
        accelerations of 20 m/s^2 in free motion; interpolation keeps the motion smooth while the
        (costly) IK runs at the tick rate.
        """
        world, robot = self.cell.world, self.cell.robot
        n = self.cell.spec.physics.steps_per_tick
        if setpoint is not None:
            q_from = robot.q_cmd
            target = setpoint(self.t + n * world.dt)
            q_goal = np.asarray(robot.track(*target))
            if not np.all(np.isfinite(q_goal)):
                return self.failed(f"no inverse-kinematics solution for the TCP at {np.round(target[0], 3).tolist()}")
        for k in range(n):
            if setpoint is not None:
                robot.command_joints(q_from + (q_goal - q_from) * ((k + 1) / n))
            world.step()
            self.t += world.dt
            if check is not None and (status := check()) is not None:
                return status
        return None


class ContactMonitor:
    """Flags contacts that appear during a move (a contact present at the start is allowed until it ends)."""

    def __init__(self, ctx: ExecutionContext):
        self.ctx = ctx
        self.allowed = self._pairs()

    def _pairs(self) -> set[tuple[str, str]]:
        cell, held = self.ctx.cell, self.ctx.holding
        pairs = {("robot", other) for other in cell.robot_touches() if other != held}
        if held is not None:
            pairs |= {(held, other) for other in cell.object_touches(held) if other != "robot"}
        return pairs

    def check(self) -> None:
        now = self._pairs()
        for a, b in now - self.allowed:
            self.ctx.note_collision(f"{a} touched {b}")
        self.allowed &= now


class MoveTo(Skill):
    """Move the TCP to a frame + offset along a collision-free path (up, across at safe height, down)."""

    spec: MoveToSpec

    def start(self) -> None:
        ctx, spec, robot = self.ctx, self.spec, self.cell.robot
        frame, yaw = ctx.detected_frame(spec.frame)
        c, s = np.cos(yaw), np.sin(yaw)
        offset = np.array([ctx.value(v) for v in spec.offset])
        target = frame + np.array([c * offset[0] - s * offset[1], s * offset[0] + c * offset[1], offset[2]])
        rotation = [ctx.value(v) for v in spec.rotation]
        goal_rot = Rotation.from_euler("z", yaw) * Rotation.from_euler("xyz", rotation) * Rotation.from_quat(TOOL_DOWN)
        start_pos, start_orn = robot.tcp_target
        self.target = target
        self.waypoints, self.speeds = self._path(start_pos, target)
        self.durations = [
            min_jerk_duration(float(np.linalg.norm(b - a)), v, spec.max_acceleration)
            for a, b, v in zip(self.waypoints[:-1], self.waypoints[1:], self.speeds)
        ]
        self.total = float(sum(self.durations))
        self.start_orn, self.goal_orn = tuple(start_orn), tuple(goal_rot.as_quat())
        self.t = 0.0
        self.guard_from = self.total - self.durations[-1]  # the guard watches the final segment only
        self.tare = None
        self.monitor = ContactMonitor(ctx)
        self.aim = np.zeros(3)  # added to the last waypoint by a re-aim (spec.reaim)
        self.deadline = self.total + self.cell.spec.physics.arrival_timeout
        if ctx.action is not None and ctx.holding is None and self._next_is_close():
            ctx.action.grasp_target = target
            if ctx.action_object is not None:
                ctx.action.grasp_height = float(target[2] - ctx.detected_frame(ctx.action_object)[0][2])

    def _next_is_close(self) -> bool:
        parent = self.parent
        if parent is None:
            return False
        siblings = parent.children
        i = siblings.index(self)
        return i + 1 < len(siblings) and isinstance(siblings[i + 1], GripperOperation) and \
            siblings[i + 1].spec.command == "close"

    def _path(self, start: np.ndarray, target: np.ndarray) -> tuple[list[np.ndarray], list[float]]:
        spec = self.spec
        above = target + [0.0, 0.0, spec.approach]
        points, speeds = [start], []
        if np.linalg.norm(start[:2] - target[:2]) > 0.02:
            via = max(spec.via_height or self.cell.spec.safe_height, above[2])
            for p in (np.array([start[0], start[1], via]), np.array([above[0], above[1], via])):
                if np.linalg.norm(p - points[-1]) > 1e-4:
                    points.append(p)
                    speeds.append(spec.speed)
        if spec.approach > 0 and np.linalg.norm(above - points[-1]) > 1e-4 and points[-1][2] > above[2]:
            points.append(above)
            speeds.append(spec.speed)
        points.append(target)
        speeds.append(spec.approach_speed if spec.approach > 0 else spec.speed)
        return points, speeds

    def _setpoint(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        elapsed = 0.0
        for a, b, d in zip(self.waypoints[:-1], self.waypoints[1:], self.durations):
            if t <= elapsed + d:
                pos = a + (b - a) * min_jerk((t - elapsed) / d)
                break
            elapsed += d
        else:
            pos = self.waypoints[-1] + self.aim
        return pos, self.cell.robot.orientation_between(self.start_orn, self.goal_orn, min(t / self.total, 1.0))

    def _guard(self) -> Status | None:
        """Force guard on the final segment, tared as it starts.

        Earlier segments lift a held object off its support, which changes the wrist load by
        design (and by up to 25 N at fine solver settings); contacts there are still recorded.
        """
        if self.t < self.guard_from:
            return None
        if self.tare is None:
            self.tare = self.cell.wrench.copy()
        force = np.linalg.norm(self.cell.wrench[:3] - self.tare[:3])
        if force <= self.spec.max_force:
            return None
        self.monitor.check()
        self.ctx.note_collision(f"wrist force {force:.0f} N")
        return self.failed(f"collision: wrist force {force:.1f} N > {self.spec.max_force:g} N")

    def update(self) -> Status:
        robot = self.cell.robot
        if (status := self.advance(self._setpoint, self._guard)) is not None:
            return status
        self.monitor.check()
        if self.t < self.total:
            return Status.RUNNING
        position = robot.tcp_pose()[0]
        error = np.linalg.norm(position - self.target)
        if error <= self.spec.tolerance:
            if self.aim.any():  # the next move starts from the target, not from where it aimed
                robot.tcp_target = (self.target.copy(), robot.tcp_target[1])
            return Status.SUCCESS
        if self.t > self.deadline:
            if self.spec.reaim and not self.aim.any():
                self.aim = self.target - position
                self.deadline = self.t + self.cell.spec.physics.arrival_timeout
                return Status.RUNNING
            return self.failed(f"target unreachable: TCP {1000 * error:.1f} mm from it")
        return Status.RUNNING


class GripperOperation(Skill):
    """Open or close the fingers with a force; closing on nothing fails when an object is expected."""

    spec: GripperSpec
    STALL_SPEED = 2e-3  # m/s of finger travel below which the fingers have stopped

    def start(self) -> None:
        spec, robot = self.spec, self.cell.robot
        width = spec.width if spec.width is not None else (0.0 if spec.command == "close" else robot.MAX_OPENING)
        self.goal = width
        robot.command_gripper(width, spec.force)
        self.t = 0.0
        self.still = 0
        if spec.command == "open":
            self.ctx.holding = None

    def update(self) -> Status:
        robot, spec = self.cell.robot, self.spec
        self.advance()
        self.still = self.still + 1 if robot.finger_speed() < self.STALL_SPEED else 0
        arrived = abs(robot.opening() - self.goal) < 1e-3
        if not (arrived or (self.still >= 3 and self.t > 0.05) or self.t >= spec.timeout):
            return Status.RUNNING
        if spec.command == "open":
            return Status.SUCCESS
        held = self.ctx.action_object
        if held is not None and self.cell.held_by_both_fingers(held):
            self.ctx.holding = held
        if spec.expect_object and robot.opening() < MIN_OBJECT_WIDTH:
            return self.failed("gripper closed on nothing")
        return Status.SUCCESS


class TactileMovement(Skill):
    """Move at constant speed until the wrist force reaches a limit (the expected way to end)."""

    spec: TactileSpec
    RAMP_TIME = 0.05  # s over which the speed ramps up, so the start does not spike the sensor

    def start(self) -> None:
        spec = self.spec
        self.direction = np.asarray(spec.direction, dtype=float)
        norm = np.linalg.norm(self.direction)
        self.direction = self.direction / norm if norm > 0 else self.direction
        self.omega = np.asarray(spec.rotation_speed, dtype=float)
        self.origin, orn = self.cell.robot.tcp_target
        self.orientation0 = orn
        self.tare = self.cell.wrench.copy()
        self.t = 0.0
        self.travel = 0.0
        self.timeout = spec.max_distance / spec.speed + 1.0

    def _limit_reached(self, wrench: np.ndarray) -> bool:
        spec = self.spec
        if spec.force_limit is not None and np.linalg.norm(wrench[:3]) > spec.force_limit:
            return True
        return spec.axis_limits is not None and bool(np.any(np.abs(wrench) > np.asarray(spec.axis_limits)))

    def _pose_at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        ramp = self.RAMP_TIME
        travelled_time = t * t / (2 * ramp) if t < ramp else t - ramp / 2
        pos = self.origin + self.direction * self.spec.speed * travelled_time
        if not self.omega.any():
            return pos, self.orientation0
        return pos, (Rotation.from_rotvec(self.omega * travelled_time) * Rotation.from_quat(self.orientation0)).as_quat()

    def _stop_at_limit(self) -> Status | None:
        if not self._limit_reached(self.cell.wrench - self.tare):
            return None
        robot = self.cell.robot
        position, orientation = robot.tcp_pose()
        robot.command_joints(robot.track(position, orientation))  # stop pushing: hold where it is
        check = self.spec.depth_check
        if check is not None:
            frame, _ = self.ctx.detected_frame(check.frame)
            height = position[2] - frame[2]
            what = ""
            grasp_height = self.ctx.action.grasp_height if self.ctx.action is not None else None
            if check.of == "part" and grasp_height is not None:
                height, what = height - grasp_height, "part "
            if height > check.max_height:
                return self.failed(
                    f"jammed: {what}stopped {100 * height:.1f} cm above {check.frame}, "
                    f"expected at most {100 * check.max_height:.1f} cm"
                )
        return Status.SUCCESS

    def update(self) -> Status:
        robot = self.cell.robot
        if (status := self.advance(self._pose_at, self._stop_at_limit)) is not None:
            return status
        self.travel = float(np.dot(robot.tcp_pose()[0] - self.origin, self.direction))
        if self.travel >= self.spec.max_distance or self.t > self.timeout:
            return self.failed(f"no contact within {self.spec.max_distance:g} m")
        return Status.RUNNING


SKILLS = {"move_to": MoveTo, "gripper": GripperOperation, "tactile": TactileMovement}
