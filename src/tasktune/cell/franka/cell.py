"""A Franka robot through franky-control, the way Franka users drive one: Ruckig-planned Cartesian
waypoint motions, guarded moves that poll the wrist wrench and stop the robot, the gripper's grasp
with a width, a speed and a force, and the robot's own clock. The task file's frames are placed in the
robot's base frame by the cell file (cellfile.py); wrenches, detected poses and resets come from
sources (sources.py).

Every execution is rehearsed first without moving (the same tree, a dry cell): a target outside the
workspace is refused before any motion. `dry_run` rehearses only, and keeps the commands it would send.
"""

from __future__ import annotations

import socket
import time
from typing import Callable

import numpy as np
from scipy.spatial.transform import Rotation

from ...errors import TaskTuneError
from ...spec.geometry import MIN_OBJECT_WIDTH, OPENING
from ...spec.schema import TaskSpec
from ..protocol import CellError, Ended, Event, Path, Probe
from .cellfile import CellFile, CellFileError, load_cell_file
from .sources import make_source

COMMAND_PORT = 1337  # libfranka's command port: a robot that does not answer there is unreachable
CONNECT_TIMEOUT = 5.0  # s
GRIPPER_SPEED = 0.05  # m/s
SETTLE_TIME = 1.5  # s a finished motion may take to come to rest near its target
SETTLE_TOLERANCE = 0.0005  # m: where it comes to rest (a simulated arm lags its trajectory by millimetres)
MOTION_WALL_LIMIT = 120.0  # s of wall time: a motion still running then means the robot is not answering
BACK_OFF = 0.001  # m a stopped probe backs off from its contact
HELD_MARGIN = 0.005  # m: fingers closer than this to fully open hold nothing


class RobotError(TaskTuneError):
    """The robot cannot be reached, or the connection was lost: the command stops (the run log is kept)."""


class WorkspaceError(TaskTuneError):
    """A target outside the cell file's workspace: refused before any motion."""


class _Motion:
    """A franky motion started asynchronously, polled once per control period (`tick`)."""

    def __init__(self, cell: "FrankaCell", finish: Callable[[], Event], guard: Callable[[np.ndarray], Event | None]):
        self.cell, self.finish, self.guard = cell, finish, guard
        self.deadline = time.monotonic() + MOTION_WALL_LIMIT

    def tick(self) -> Event | None:
        cell = self.cell
        if time.monotonic() > self.deadline:
            cell.halt()
            raise RobotError(f"the robot at {cell.host} did not finish a motion within {MOTION_WALL_LIMIT:g} s")
        time.sleep(cell.config.control_period)
        wrench = cell.sample()
        force = float(np.linalg.norm(wrench[:3]))
        if force > cell.config.force_limit:
            cell.halt()
            cell.fault = f"force limit: wrist force {force:.0f} N > {cell.config.force_limit:g} N, the robot stopped"
            raise CellError(cell.fault)
        event = self.guard(wrench)
        if event is not None:
            cell.halt()
            return event
        return self.finish() if cell.motion_done() else None


class FrankaCell:
    """A Franka robot driven through franky-control (--cell franka --cell-file FILE [--robot HOST])."""

    name = "franka"
    error_label = "robot"  # how a refused command reads in a failure
    senses_truth = False  # a real cell: judged by what it senses
    defaults: dict = {}  # the backend's cell-file defaults
    built_in_sources: dict = {}  # the backend's own sources, by kind

    def __init__(self, spec: TaskSpec, gui: bool = False, visual: bool = False, cell_file=None,
                 robot: str | None = None, dry_run: bool = False):
        self.spec = spec
        self.config: CellFile = load_cell_file(cell_file, self.defaults)
        self.truth = None
        self.errors = (CellError,)
        self.on_sample: list[Callable[[float, np.ndarray], None]] = []
        self.dry, self.dry_run, self.commands = dry_run, dry_run, []
        self.fault: str | None = None
        self.tare = np.zeros(6)
        self._target = (np.asarray(spec.home, dtype=float), Rotation.from_euler("x", np.pi).as_quat())
        self._width, self._t0 = OPENING, 0.0
        self.host = self._serve() or robot or self.config.robot
        if self.host is None:
            raise CellFileError(f"--robot: the {self.name} cell needs the robot's address (--robot HOST, or "
                                "robot: in the cell file)")
        self.robot = self.gripper_ = None
        if not dry_run:
            self._connect()
        sources = self.config.sources
        self.wrench_source = make_source("wrench", sources.wrench, self, self.built_in_sources.get("wrench"))
        self.poses = make_source("poses", sources.poses, self, self.built_in_sources.get("poses"))
        self.resetter = make_source("reset", sources.reset, self, self.built_in_sources.get("reset"))

    # -- connection ---------------------------------------------------------------------------------
    def _serve(self) -> str | None:
        """A simulated robot's address (franka-sim serves one); a real robot has none of its own."""
        return None

    def _connect(self) -> None:
        import franky

        try:
            socket.create_connection((self.host, COMMAND_PORT), timeout=CONNECT_TIMEOUT).close()
        except OSError as exc:
            raise RobotError(f"--robot: cannot reach the robot at {self.host}:{COMMAND_PORT} ({exc})") from None
        try:
            self.robot = franky.Robot(self.host, realtime_config=franky.RealtimeConfig.Ignore)
            self.gripper_ = franky.Gripper(self.host)
        except franky.Exception as exc:
            raise RobotError(f"--robot: cannot connect to the robot at {self.host} ({exc})") from None
        self.robot.relative_dynamics_factor = self.config.dynamics
        self.v_max = float(self.robot.translation_velocity_limit.max) * self.config.dynamics

    def _call(self, action: Callable):
        """A franky call: a lost connection stops the command, a refused motion fails the execution."""
        import franky

        try:
            return action()
        except franky.NetworkException as exc:
            raise RobotError(f"lost the connection to the robot at {self.host} ({exc})") from None
        except (franky.ControlException, franky.CommandException, franky.GripperException) as exc:
            raise CellError((str(exc).splitlines() or [type(exc).__name__])[0]) from None

    # -- frames -------------------------------------------------------------------------------------
    def _base_pose(self, position, orientation) -> tuple[np.ndarray, np.ndarray]:
        frame = self.config.task_frame
        turn = Rotation.from_euler("z", frame.yaw)
        return frame.to_base(position), (turn * Rotation.from_quat(orientation)).as_quat()

    def _affine(self, position, orientation):
        import franky

        base, quat = self._base_pose(position, orientation)
        return franky.Affine(base.tolist(), quat.tolist())

    def _check(self, points, what: str) -> None:
        for point in points:
            if self.config.workspace.outside(point):
                raise WorkspaceError(f"{what}: target {np.round(point, 4).tolist()} is outside the cell's workspace "
                                     f"{list(self.config.workspace.low)}..{list(self.config.workspace.high)} "
                                     "(refused before any motion)")

    # -- protocol -----------------------------------------------------------------------------------
    @property
    def time(self) -> float:
        return 0.0 if self.dry else self._robot_time() - self._t0

    @property
    def steps(self) -> int:
        return int(round(1000 * self.time))

    def _robot_time(self) -> float:
        return float(self._call(lambda: self.robot.state.time.to_sec()))

    def commanded_tcp(self) -> tuple[np.ndarray, np.ndarray]:
        return self._target[0].copy(), self._target[1].copy()

    def tcp(self) -> tuple[np.ndarray, np.ndarray]:
        if self.dry:
            return self.commanded_tcp()
        pose = self._call(lambda: self.robot.current_cartesian_state.pose.end_effector_pose)
        frame = self.config.task_frame
        turn = Rotation.from_euler("z", -frame.yaw)
        return frame.from_base(pose.translation), (turn * Rotation.from_quat(pose.quaternion)).as_quat()

    def sample(self) -> np.ndarray:
        """The tared wrench, handed to every listener with the execution's time."""
        wrench = self.wrench()
        now = self.time
        for listener in self.on_sample:
            listener(now, wrench)
        return wrench

    def wrench(self) -> np.ndarray:
        return np.zeros(6) if self.dry else self.wrench_source.read() - self.tare

    def halt(self) -> None:
        """Stop the robot where it is; the motion it preempted ends here, not in the next command."""
        import franky

        self._call(self.robot.stop)
        try:
            self.robot.join_motion(5.0)
        except franky.ControlException:
            pass

    def motion_done(self) -> bool:
        return bool(self._call(self.robot.poll_motion))

    def move(self, path: Path, holding: str | None):
        targets = list(path.waypoints[1:]) or [path.waypoints[-1]]
        self._check(targets, "move")
        self._target = (np.asarray(targets[-1], dtype=float), np.asarray(path.orientation, dtype=float))
        self.commands.append(f"move through {[np.round(p, 4).tolist() for p in targets]}")
        if self.dry:
            return Ended(Event("arrived"))
        import franky

        fastest = max(path.speeds) if path.speeds else 1.0
        waypoints = [franky.CartesianWaypoint(self._affine(p, path.orientation),
                                              relative_dynamics_factor=franky.RelativeDynamicsFactor(
                                                  max(0.05, speed / fastest), 1.0, 1.0))
                     for p, speed in zip(targets, path.speeds or [fastest] * len(targets))]
        self.tare = self.wrench_source.read()
        self._call(lambda: self.robot.move(franky.CartesianWaypointMotion(waypoints), asynchronous=True))
        target = self._target[0]
        last = float(np.linalg.norm(target - path.waypoints[-2])) if len(path.waypoints) > 1 else 0.0

        def guard(wrench):
            near = np.linalg.norm(self.tcp()[0] - target) <= last + path.tolerance
            force = float(np.linalg.norm(wrench[:3]))
            return Event("guard", force) if path.guard_force is not None and near and force > path.guard_force else None

        def finish():
            left = self._settle_at(target, path.tolerance)
            return Event("arrived") if left <= path.tolerance else Event("unreachable", left)

        return _Motion(self, finish, guard)

    def probe(self, probe: Probe):
        start = self.commanded_tcp()[0]
        distance = self._travel(start, probe.direction, probe.max_distance)
        end = start + probe.direction * distance
        self.commands.append(f"probe from {np.round(start, 4).tolist()} to {np.round(end, 4).tolist()} "
                             f"until {probe.force_limit} N")
        if self.dry:
            return Ended(Event("stopped", position=end))
        import franky

        orientation = self._target[1]
        factor = min(1.0, probe.speed / self.v_max)
        self.tare = self.wrench_source.read()
        self._call(lambda: self.robot.move(franky.CartesianMotion(
            self._affine(end, orientation), relative_dynamics_factor=franky.RelativeDynamicsFactor(factor, 1.0, 1.0)),
            asynchronous=True))

        def guard(wrench):
            over = probe.force_limit is not None and np.linalg.norm(wrench[:3]) >= probe.force_limit
            if probe.axis_limits is not None:
                over = over or bool(np.any(np.abs(wrench) >= np.asarray(probe.axis_limits)))
            if not over:
                return None
            position = self.tcp()[0]
            self.halt()  # then back to where the contact was felt, pressing no more than it did
            self._target = (position - probe.direction * BACK_OFF, orientation)
            self._call(lambda: self.robot.move(franky.CartesianMotion(self._affine(*self._target))))
            return Event("stopped", position=position)

        def finish():
            self._target = (end, orientation)
            return Event("no_contact")

        return _Motion(self, finish, guard)

    def _settle_at(self, target: np.ndarray, tolerance: float) -> float:
        """The arm's controller catching up with a finished trajectory: the distance left once within the
        tolerance, or after SETTLE_TIME."""
        deadline, close = time.monotonic() + SETTLE_TIME, min(tolerance, SETTLE_TOLERANCE)
        while (left := float(np.linalg.norm(self.tcp()[0] - target))) > close and time.monotonic() < deadline:
            time.sleep(self.config.control_period)
            self.sample()
        return left

    def search(self, spiral):
        raise CellError("the spiral search is not available on the Franka cell yet (PyBullet only)")

    def _travel(self, start: np.ndarray, direction: np.ndarray, distance: float) -> float:
        """How far a probe may go: its distance, or up to the workspace's boundary (where it meets no contact)."""
        space, limit = self.config.workspace, distance
        for axis in range(3):
            if direction[axis] < 0:
                limit = min(limit, (start[axis] - space.low[axis]) / -direction[axis])
            elif direction[axis] > 0:
                limit = min(limit, (space.high[axis] - start[axis]) / direction[axis])
        return max(0.0, limit)

    def gripper(self, width: float, force: float, timeout: float):
        self.commands.append(f"gripper to {width:.3f} m with {force:g} N")
        if self.dry:
            self._width = OPENING if width >= OPENING / 2 else OPENING / 2  # something is assumed held
            return Ended(Event("done", self._width))
        hand = self.gripper_
        if width >= self.gripper_width():
            future = self._call(lambda: hand.move_async(min(width, hand.max_width), GRIPPER_SPEED))
        else:
            future = self._call(lambda: hand.grasp_async(width, GRIPPER_SPEED, force, epsilon_inner=0.005,
                                                         epsilon_outer=OPENING))
        deadline = time.monotonic() + timeout

        class Gripping:
            def tick(_):
                time.sleep(self.config.control_period)
                self.sample()
                if self._call(lambda: future.wait(0)) or time.monotonic() > deadline:
                    return Event("done", self.gripper_width())
                return None

        return Gripping()

    def gripper_width(self) -> float:
        return self._width if self.dry else float(self._call(lambda: self.gripper_.width))

    def detected_frame(self, name: str, vision_error, moved: bool) -> tuple[np.ndarray, float]:
        """Where the pose source sees the object (sources.py: a real detection carries its own error)."""
        if name == "world":
            return np.zeros(3), 0.0
        position, yaw = self.poses.detect(name, vision_error, moved)
        return np.asarray(position, dtype=float).copy(), yaw

    def holds(self, name: str) -> bool:
        return MIN_OBJECT_WIDTH <= self.gripper_width() <= OPENING - HELD_MARGIN

    def problem(self) -> str | None:
        """A stopped robot, or an execution past the task's time (a motion that never ends)."""
        limit = self.spec.physics.max_sim_time
        if self.fault is None and not self.dry and self.time > limit:
            self.halt()
            self.fault = f"timeout after {limit:g} s of robot time"
        return self.fault

    def rehearse(self, dry: bool) -> None:
        """Enter (or leave) the dry cell that plans every motion and moves nothing."""
        self.dry = dry or self.dry_run
        if dry:
            self.commands = []
            self._target = (np.asarray(self.spec.home, dtype=float), self._target[1])
            self._width = OPENING

    def reset(self, displacement=None, watched: bool = False) -> None:
        """The robot recovered, the gripper open, the TCP at home, the parts put back, the detections read."""
        if displacement:
            raise CellError(f"the {self.name} cell cannot displace objects (a recording needs a simulator)")
        self.fault = None
        self.poses.refresh()
        self._target = (np.asarray(self.spec.home, dtype=float), Rotation.from_euler("x", np.pi).as_quat())
        if self.dry:
            return
        import franky

        self._call(lambda: self.gripper_.move(OPENING, GRIPPER_SPEED))
        home = franky.CartesianMotion(self._affine(*self._target))
        try:
            self._call(lambda: self.robot.move(home))
        except CellError:  # a stop (the force limit's, a guard's) left its motion aborted: recover, go again
            self._call(self.robot.recover_from_errors)
            self._call(lambda: self.robot.move(home))
        # the arm lags its finished trajectory by centimetres: a motion started before it is at rest at home
        # begins with its lag's jerk, which the wrist reads as a force (it tripped a 9.5 N force limit)
        self._settle_at(self._target[0], SETTLE_TOLERANCE)
        self.resetter.reset(self)
        self.poses.refresh()
        self._width = self.gripper_width()
        self._t0 = self._robot_time()

    def settle(self) -> None:
        if not self.dry:
            time.sleep(0.3)

    def close(self) -> None:
        pass
