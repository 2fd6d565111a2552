"""How the PyBullet cell executes the protocol's motions: one control period per tick, the IK solved
for the setpoint at the end of the tick, the joint targets interpolated over its simulation steps.

Stepping joint targets only once per tick makes them jump, and the wrist sensor then reads
accelerations of 20 m/s^2 in free motion; interpolation keeps the motion smooth while the (costly)
IK runs at the tick rate. Paths follow a minimum-jerk time law per segment (zero speed and
acceleration at both ends, so guarded moves start softly); contacts that appear during a move are
reported as collisions.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ..protocol import Event, Path, Probe


def min_jerk(s: float) -> float:
    """Quintic time law: zero velocity and acceleration at both ends."""
    s = min(max(s, 0.0), 1.0)
    return s**3 * (10 - 15 * s + 6 * s**2)


def min_jerk_duration(length: float, speed: float, acceleration: float) -> float:
    """Shortest duration of a min-jerk segment whose peak speed and acceleration stay within limits
    (peaks are 1.875 L/T and 5.77 L/T^2)."""
    return max(1.875 * length / speed, np.sqrt(5.7735 * length / acceleration), 0.02)


class Stepper:
    """A motion's clock and its advance by one control period."""

    def __init__(self, cell):
        self.cell, self.t = cell, 0.0

    def advance(self, setpoint=None, check=None):
        """One tick: IK for the pose at the end of the tick, joint targets interpolated step by step,
        `check` run after every step (a result ends the tick)."""
        world, robot = self.cell.world, self.cell.robot
        n = self.cell.spec.physics.steps_per_tick
        if setpoint is not None:
            q_from = robot.q_cmd
            target = setpoint(self.t + n * world.dt)
            q_goal = np.asarray(robot.track(*target))
            if not np.all(np.isfinite(q_goal)):
                return Event("no_ik", position=np.asarray(target[0]))
        for k in range(n):
            if setpoint is not None:
                robot.command_joints(q_from + (q_goal - q_from) * ((k + 1) / n))
            world.step()
            self.t += world.dt
            if check is not None and (event := check()) is not None:
                return event
        return None


class ContactMonitor:
    """Flags contacts that appear during a move (a contact present at the start is allowed until it ends)."""

    def __init__(self, cell, holding: str | None):
        self.cell, self.holding = cell, holding
        self.allowed = self._pairs()

    def _pairs(self) -> set[tuple[str, str]]:
        cell, held = self.cell, self.holding
        pairs = {("robot", other) for other in cell.robot_touches() if other != held}
        if held is not None:
            pairs |= {(held, other) for other in cell.object_touches(held) if other != "robot"}
        return pairs

    def check(self, into: list[str]) -> None:
        now = self._pairs()
        for a, b in now - self.allowed:
            if f"{a} touched {b}" not in into:
                into.append(f"{a} touched {b}")
        self.allowed &= now


class Move(Stepper):
    """The TCP along a path of min-jerk segments, the orientation slerped over the whole; then until it
    settles within the tolerance (re-aimed once if allowed) or the arrival timeout ends it."""

    def __init__(self, cell, path: Path, holding: str | None):
        super().__init__(cell)
        robot = cell.robot
        self.path = path
        self.waypoints = list(path.waypoints)
        self.target = self.waypoints[-1]
        self.durations = [
            min_jerk_duration(float(np.linalg.norm(b - a)), v, path.acceleration)
            for a, b, v in zip(self.waypoints[:-1], self.waypoints[1:], path.speeds)
        ]
        self.total = float(sum(self.durations))
        self.start_orn, self.goal_orn = tuple(robot.tcp_target[1]), tuple(path.orientation)
        self.guard_from = self.total - self.durations[-1]  # the guard watches the final segment only
        self.tare = None
        self.monitor = ContactMonitor(cell, holding)
        self.aim = np.zeros(3)  # added to the last waypoint by a re-aim
        self.timeout = cell.spec.physics.arrival_timeout
        self.deadline = self.total + self.timeout
        self.collisions: list[str] = []

    def _setpoint(self, t: float):
        elapsed = 0.0
        for a, b, d in zip(self.waypoints[:-1], self.waypoints[1:], self.durations):
            if t <= elapsed + d:
                pos = a + (b - a) * min_jerk((t - elapsed) / d)
                break
            elapsed += d
        else:
            pos = self.waypoints[-1] + self.aim
        return pos, self.cell.robot.orientation_between(self.start_orn, self.goal_orn, min(t / self.total, 1.0))

    def _guard(self):
        """Earlier segments lift a held object off its support, which changes the wrist load by design (and
        by up to 25 N at fine solver settings); contacts there are still recorded."""
        if self.t < self.guard_from or self.path.guard_force is None:
            return None
        if self.tare is None:
            self.tare = self.cell.wrench().copy()
        force = np.linalg.norm(self.cell.wrench()[:3] - self.tare[:3])
        if force <= self.path.guard_force:
            return None
        self.monitor.check(self.collisions)
        return Event("guard", float(force))

    def _ended(self, event: Event) -> Event:
        event.collisions = self.collisions
        return event

    def tick(self) -> Event | None:
        robot = self.cell.robot
        if (event := self.advance(self._setpoint, self._guard)) is not None:
            return self._ended(event)
        self.monitor.check(self.collisions)
        if self.t < self.total:
            return None
        position = robot.tcp_pose()[0]
        error = np.linalg.norm(position - self.target)
        if error <= self.path.tolerance:
            if self.aim.any():  # the next move starts from the target, not from where it aimed
                robot.tcp_target = (self.target.copy(), robot.tcp_target[1])
            return self._ended(Event("arrived"))
        if self.t > self.deadline:
            if self.path.reaim and not self.aim.any():
                self.aim = self.target - position
                self.deadline = self.t + self.timeout
                return None
            return self._ended(Event("unreachable", float(error)))
        return None


class ProbeMove(Stepper):
    """Constant speed (ramped up over RAMP_TIME so the start does not spike the sensor) until the wrench,
    tared at the start, reaches a limit: then the arm holds where it is."""

    RAMP_TIME = 0.05

    def __init__(self, cell, probe: Probe):
        super().__init__(cell)
        self.probe = probe
        self.origin, self.orientation0 = cell.robot.tcp_target
        self.tare = cell.wrench().copy()
        self.timeout = probe.max_distance / probe.speed + 1.0

    def _limit_reached(self, wrench: np.ndarray) -> bool:
        probe = self.probe
        if probe.force_limit is not None and np.linalg.norm(wrench[:3]) > probe.force_limit:
            return True
        return probe.axis_limits is not None and bool(np.any(np.abs(wrench) > np.asarray(probe.axis_limits)))

    def _pose_at(self, t: float):
        ramp = self.RAMP_TIME
        travelled_time = t * t / (2 * ramp) if t < ramp else t - ramp / 2
        pos = self.origin + self.probe.direction * self.probe.speed * travelled_time
        if not self.probe.rotation_speed.any():
            return pos, self.orientation0
        rotation = Rotation.from_rotvec(self.probe.rotation_speed * travelled_time)
        return pos, (rotation * Rotation.from_quat(self.orientation0)).as_quat()

    def _stop_at_limit(self):
        if not self._limit_reached(self.cell.wrench() - self.tare):
            return None
        robot = self.cell.robot
        position, orientation = robot.tcp_pose()
        robot.command_joints(robot.track(position, orientation))  # stop pushing: hold where it is
        return Event("stopped", position=position)

    def tick(self) -> Event | None:
        if (event := self.advance(self._pose_at, self._stop_at_limit)) is not None:
            return event
        travel = float(np.dot(self.cell.robot.tcp_pose()[0] - self.origin, self.probe.direction))
        if travel >= self.probe.max_distance or self.t > self.timeout:
            return Event("no_contact")
        return None


class SpiralMove(Stepper):
    """A spiral search (protocol.Spiral) by taps: from where the last motion ended, the part goes round an
    Archimedean spiral of the given pitch, one pitch apart, backed off LIFT between taps (dragged along
    the rim, a part pivots in the fingers), and at every point presses down until the tared wrench along
    the axis reaches the force. It is found once it sinks `found_depth` below where the last tap met
    the surface (a part that slips in the fingers under the taps only creeps down)."""

    LIFT = 0.0015  # m above the contact while moving to the next point
    TAP_SPEED = 0.02  # m/s down and up

    def __init__(self, cell, spiral):
        super().__init__(cell)
        self.spiral = spiral
        self.contact, self.orientation = (np.asarray(v, dtype=float) for v in cell.robot.tcp_target)
        axis = spiral.axis
        side = np.cross(axis, [1.0, 0.0, 0.0] if abs(axis[0]) < 0.9 else [0.0, 1.0, 0.0])
        self.u = side / np.linalg.norm(side)
        self.v = np.cross(axis, self.u)
        self.depth, self.theta, self.radius, self.goal = 0.0, 0.0, 0.0, 0.0
        self.phase, self.tare = "rise", None
        self.surface = 0.0  # how deep the last tap met the surface (a part pressed up in the fingers sinks slowly)

    def _pose_at(self, t: float):
        offset = self.radius * (np.cos(self.theta) * self.u + np.sin(self.theta) * self.v)
        return self.contact + offset + self.spiral.axis * self.depth, self.orientation

    def _hold(self, event: Event) -> Event:
        robot = self.cell.robot
        position, orientation = robot.tcp_pose()
        robot.command_joints(robot.track(position, orientation))
        event.position = position
        return event

    def _next_point(self) -> None:
        """One pitch further along the spiral r = b θ (b = pitch / 2π)."""
        b = self.spiral.pitch / (2 * np.pi)
        self.goal += self.spiral.pitch / max(np.hypot(b * self.goal, b), 1e-9)

    def _plan(self, dt: float) -> None:
        """This tick's setpoint: up, across to the next point, or down until the force."""
        spiral = self.spiral
        if self.phase == "rise":
            self.depth -= self.TAP_SPEED * dt
            if self.depth <= -self.LIFT:
                self.tare, self.phase = self.cell.wrench().copy(), "across"
                self._next_point()
        elif self.phase == "across":
            b = spiral.pitch / (2 * np.pi)
            self.theta = min(self.goal, self.theta + spiral.speed * dt / max(np.hypot(self.radius, b), 1e-9))
            self.radius = b * self.theta
            if self.theta >= self.goal:
                self.phase = "down"
        else:
            self.depth += self.TAP_SPEED * dt
        return None

    def _tapped(self) -> Event | None:
        """After every physics step of a descent: the force reached (a tap), or the limit."""
        if self.phase != "down":
            return None
        force = self.cell.wrench() - self.tare
        if np.linalg.norm(force[:3]) > self.spiral.force_limit:
            return self._hold(Event("guard", float(np.linalg.norm(force[:3]))))
        if abs(float(np.dot(force[:3], self.spiral.axis))) >= self.spiral.force:
            return Event("tap")
        return None

    def tick(self) -> Event | None:
        spiral, dt = self.spiral, self.cell.spec.physics.steps_per_tick * self.cell.world.dt
        self._plan(dt)
        event = self.advance(self._pose_at, self._tapped)
        sunk = float(np.dot(self.cell.robot.tcp_pose()[0] - self.contact, spiral.axis))
        if event is not None and event.kind == "tap":  # the surface here; hold the depth, then back off
            self.depth = self.surface = sunk
            self.phase, event = "rise", None
        if event is not None:
            return event
        if sunk >= self.surface + spiral.found_depth:  # sank below the last tap's surface: in the hole
            return self._hold(Event("found", self.radius))
        if self.radius > spiral.max_radius or self.t > spiral.time_limit:
            return self._hold(Event("gave_up", self.radius))
        return None


class GripperMove(Stepper):
    """The fingers to a width with a force, until they arrive, stall or the timeout ends it."""

    STALL_SPEED = 2e-3  # m/s of finger travel below which the fingers have stopped

    def __init__(self, cell, width: float, force: float, timeout: float):
        super().__init__(cell)
        self.goal, self.timeout = width, timeout
        cell.robot.command_gripper(width, force)
        self.still = 0

    def tick(self) -> Event | None:
        robot = self.cell.robot
        self.advance()
        self.still = self.still + 1 if robot.finger_speed() < self.STALL_SPEED else 0
        arrived = abs(robot.opening() - self.goal) < 1e-3
        if not (arrived or (self.still >= 3 and self.t > 0.05) or self.t >= self.timeout):
            return None
        return Event("done", robot.opening())
