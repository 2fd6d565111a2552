"""The Franka Panda from pybullet_data: IK, a coupled parallel gripper and a wrist F/T sensor."""

from __future__ import annotations

import numpy as np

from ...spec.geometry import OPENING
from ...spec.schema import Physics
from .bullet import BulletClient, c_output_silenced, pb
from .panda_files import panda_urdf

TOOL_DOWN = np.array(pb.getQuaternionFromEuler([np.pi, 0.0, 0.0]))  # fingers close along world y


_HOME_JOINTS: dict[tuple[float, ...], tuple[float, ...]] = {}


def home_joints(position: tuple[float, ...]) -> tuple[float, ...]:
    """The arm's joints for the TCP at `position`, tool down: solved once per process, in a client of
    its own. PyBullet's IK keeps state per robot, so a robot that had solved these 30 rounds went on to
    alternate between two results from one execution to the next (measured on the assembly)."""
    if position not in _HOME_JOINTS:
        with c_output_silenced():
            scratch = BulletClient(connection_mode=pb.DIRECT)
        solver = Panda.__new__(Panda)
        solver.bullet = scratch
        solver.body = scratch.loadURDF(panda_urdf(), [0, 0, 0], useFixedBase=True)
        _HOME_JOINTS[position] = solver._joints_for(position, TOOL_DOWN)
        scratch.disconnect()
    return _HOME_JOINTS[position]


class Panda:
    ARM_JOINTS = (0, 1, 2, 3, 4, 5, 6)
    FINGER_JOINTS = (9, 10)
    WRIST_JOINT = 8  # the fixed joint before the hand carries the force/torque sensor
    TCP_LINK = 11  # panda_grasptarget, between the finger pads
    HOME = (0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785)  # seed of the IK that finds the start pose
    ARM_FORCES = (87.0,) * 4 + (12.0,) * 3
    MAX_OPENING = OPENING
    # Null-space IK needs limits for every movable joint, fingers included.
    _LOWER = (-2.9, -1.76, -2.9, -3.07, -2.9, -0.02, -2.9, 0.0, 0.0)
    _UPPER = (2.9, 1.76, 2.9, -0.07, 2.9, 3.75, 2.9, 0.04, 0.04)
    _RANGES = tuple(u - l for l, u in zip(_LOWER, _UPPER))
    _REST = HOME + (0.04, 0.04)

    def __init__(self, bullet, physics: Physics, home_position=(0.5, 0.0, 0.25), visual: bool = False):
        self.bullet = bullet
        self.gain = physics.arm_position_gain
        self.body = bullet.loadURDF(panda_urdf(visual), [0, 0, 0], useFixedBase=True)
        bullet.enableJointForceTorqueSensor(self.body, self.WRIST_JOINT, True)
        for finger in self.FINGER_JOINTS:
            bullet.changeDynamics(self.body, finger, lateralFriction=1.0)
        self.home = home_joints(tuple(float(v) for v in home_position))
        self.reset()

    def _joints_for(self, position, orientation, rounds: int = 30) -> tuple[float, ...]:
        """An accurate IK solution, refined by placing the arm at each estimate (only before use)."""
        q = self.HOME
        for _ in range(rounds):
            for joint, value in zip(self.ARM_JOINTS, q):
                self.bullet.resetJointState(self.body, joint, value, 0.0)
            q = self.solve_ik(position, orientation)
        return q

    def place(self, position) -> None:
        """Put the arm, at rest, with the TCP at `position` and the tool down (for pictures)."""
        for joint, q in zip(self.ARM_JOINTS, self._joints_for(position, TOOL_DOWN, rounds=4)):
            self.bullet.resetJointState(self.body, joint, q, 0.0)

    def _couple_fingers(self) -> None:
        """PyBullet ignores the URDF mimic joint: couple the fingers with a gear constraint, or the peg
        slides in the hand by up to a centimetre during transport (measured)."""
        self.gear = self.bullet.createConstraint(
            self.body, 9, self.body, 10, pb.JOINT_GEAR, [1, 0, 0], [0, 0, 0], [0, 0, 0])
        self.bullet.changeConstraint(self.gear, gearRatio=-1, erp=0.1, maxForce=50)

    def reset(self) -> None:
        self._couple_fingers()
        for joint, q in zip(self.ARM_JOINTS, self.home):
            self.bullet.resetJointState(self.body, joint, q, 0.0)
        for joint in self.FINGER_JOINTS:
            self.bullet.resetJointState(self.body, joint, self.MAX_OPENING / 2, 0.0)
        self.command_joints(self.home)
        self.tcp_target = self.tcp_pose()  # the last commanded TCP pose, where the next move starts
        self.command_gripper(self.MAX_OPENING, force=40.0)

    # ------------------------------------------------------------------ state

    def tcp_pose(self) -> tuple[np.ndarray, np.ndarray]:
        state = self.bullet.getLinkState(self.body, self.TCP_LINK, computeForwardKinematics=1)
        return np.array(state[4]), np.array(state[5])

    def orientation_between(self, start, goal, fraction: float):
        """Spherical interpolation of two TCP orientations (quaternions)."""
        return self.bullet.getQuaternionSlerp(start, goal, fraction)

    def opening(self) -> float:
        states = self.bullet.getJointStates(self.body, self.FINGER_JOINTS)
        return states[0][0] + states[1][0]

    def finger_speed(self) -> float:
        states = self.bullet.getJointStates(self.body, self.FINGER_JOINTS)
        return abs(states[0][1]) + abs(states[1][1])

    def wrench(self) -> np.ndarray:
        """Wrist force/torque (Fx, Fy, Fz, Tx, Ty, Tz) expressed in the world frame."""
        reaction = self.bullet.getJointState(self.body, self.WRIST_JOINT)[2]
        orn = self.bullet.getLinkState(self.body, self.WRIST_JOINT)[5]
        rot = np.array(self.bullet.getMatrixFromQuaternion(orn)).reshape(3, 3)
        return np.concatenate([rot @ reaction[:3], rot @ reaction[3:]])

    def touched_bodies(self) -> set[int]:
        """The bodies the robot is in contact with."""
        return {c[2] for c in self.bullet.getContactPoints(bodyA=self.body)}

    def touches_with_both_fingers(self, body: int) -> bool:
        links = {c[3] for c in self.bullet.getContactPoints(bodyA=self.body, bodyB=body)}
        return set(self.FINGER_JOINTS) <= links

    # ------------------------------------------------------------------ commands

    def solve_ik(self, position, orientation) -> tuple[float, ...]:
        q = self.bullet.calculateInverseKinematics(
            self.body, self.TCP_LINK, list(position), list(orientation),
            lowerLimits=self._LOWER, upperLimits=self._UPPER, jointRanges=self._RANGES,
            restPoses=self._REST, maxNumIterations=20, residualThreshold=1e-4,
        )
        return tuple(q[:7])

    def command_joints(self, q) -> None:
        self.q_cmd = np.asarray(q, dtype=float)
        self.bullet.setJointMotorControlArray(
            self.body, self.ARM_JOINTS, pb.POSITION_CONTROL, targetPositions=list(q),
            forces=self.ARM_FORCES, positionGains=[self.gain] * 7,
        )

    def track(self, position, orientation) -> tuple[float, ...]:
        """Joint targets for a TCP pose, remembered as the commanded TCP pose."""
        self.tcp_target = (np.asarray(position, dtype=float), np.asarray(orientation, dtype=float))
        return self.solve_ik(position, orientation)

    def command_gripper(self, width: float, force: float) -> None:
        half = float(np.clip(width, 0.0, self.MAX_OPENING)) / 2
        self.bullet.setJointMotorControlArray(
            self.body, self.FINGER_JOINTS, pb.POSITION_CONTROL, targetPositions=[half, half],
            forces=[force, force],
        )
