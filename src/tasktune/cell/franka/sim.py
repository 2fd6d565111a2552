"""`--cell franka-sim`: the Franka cell rehearsed against franky-sim, a Franka simulator that speaks the
libfranka network protocol on MuJoCo. Its server runs embedded in this process on 127.0.0.1, with the
task file's objects built into its scene (scene.py), and tasktune drives it only through franky, exactly
as it drives a real robot: moving to a real cell changes the cell file, not the code.

What only a simulator adds: a wrist force/torque sensor whose reading the robot server reports as the
Franka's O_F_ext_hat_K (franky-sim leaves it zero), so the real code path that reads a Franka's wrench is
the one exercised; detected poses that are the true ones plus the scenario's vision error; parts put
back directly between executions; and the ground truth the truth judge reads (MuJoCo's poses and
contacts).
"""

from __future__ import annotations

import queue
import threading

import mujoco
import numpy as np
from franky_sim import SimulationServer
from franky_sim.mujoco_simulator import FrankaMujocoRobot, MujocoSimulator

from ...spec.schema import Hole, TaskSpec
from .cell import FrankaCell
from .scene import FINGERS, FORCE, HAND, SENSOR_SITE, TORQUE, build_scene

GRAVITY = np.array([0.0, 0.0, -9.81])


class WristSensingRobot(FrankaMujocoRobot):
    """franky-sim's FR3 whose reported state carries the wrist sensor's wrench as O_F_ext_hat_K.

    Also works around franky-sim 1.0.4 returning pinocchio's frame placement by reference from
    `kinematics`, which made the measured end-effector pose the desired one."""

    wrench = (0.0,) * 6

    def kinematics(self, q):
        return super().kinematics(q).copy()

    @property
    def state(self):
        return super().state.replace(O_F_ext_hat_K=self.wrench, K_F_ext_hat_K=self.wrench)


class MujocoTruth:
    """What the simulator knows and a real cell does not: where the objects truly are, what the fingers touch."""

    def __init__(self, cell: "FrankaSimCell"):
        self.cell, self.spec = cell, cell.spec
        model = cell.sim.model
        self.bodies = {n: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, n) for n in self.spec.objects}
        self.fingers = {mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, n) for n in FINGERS}

    def object_spec(self, name):
        return self.spec.objects[name]

    def start_frame(self, name) -> np.ndarray:
        x, y = self.cell.placements.get(name, self.spec.objects[name].position)
        return np.array([x, y, self.spec.objects[name].depth if isinstance(self.spec.objects[name], Hole) else 0.0])

    def base_pose(self, name) -> tuple[np.ndarray, np.ndarray]:
        data, body = self.cell.sim.data, self.bodies[name]
        w, x, y, z = data.xquat[body]
        return data.xpos[body].copy(), np.array([x, y, z, w])

    def current_frame(self, name) -> tuple[np.ndarray, float]:
        position, (x, y, z, w) = self.base_pose(name)
        return position, float(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))

    def tilt_deg(self, name) -> float:
        up = self.cell.sim.data.xmat[self.bodies[name]].reshape(3, 3)[2, 2]
        return float(np.degrees(np.arccos(np.clip(up, -1.0, 1.0))))

    def held_by_both_fingers(self, name) -> bool:
        model, data, body = self.cell.sim.model, self.cell.sim.data, self.bodies[name]
        touching = set()
        for contact in data.contact[:data.ncon]:
            pair = {int(model.geom_bodyid[contact.geom1]), int(model.geom_bodyid[contact.geom2])}
            if body in pair:
                touching |= pair & self.fingers
        return touching == self.fingers

    def final_poses(self) -> dict[str, dict[str, list]]:
        return {n: {"position": np.round(p, 6).tolist(), "orientation": np.round(q, 6).tolist()}
                for n in self.spec.objects if not isinstance(self.spec.objects[n], Hole)
                for p, q in [self.base_pose(n)]}


class SimPoses:
    """The simulated vision system: the true frame (as it stands now, if an earlier action moved the
    object; else where the scene put it) plus the scenario's vision error."""

    def __init__(self, cell):
        self.cell = cell

    def refresh(self) -> None:
        pass

    def detect(self, name: str, vision_error=None, moved: bool = False) -> tuple[np.ndarray, float]:
        truth = self.cell.truth
        if moved:
            frame, yaw = truth.current_frame(name)
        else:
            frame, yaw = truth.start_frame(name), self.cell.spec.objects[name].yaw
        if vision_error is not None:
            frame[:2] += vision_error
        return frame, yaw


class SimReset:
    """Parts put back where the task file (or a displacement) has them, at rest."""

    def __init__(self, cell):
        self.cell = cell

    def reset(self, cell) -> None:
        cell.place_objects()


class FrankaSimCell(FrankaCell):
    """franky-sim's MuJoCo Franka, embedded and driven through franky over the libfranka protocol."""

    name = "franka-sim"
    senses_truth = True  # MuJoCo's poses and contacts
    defaults = {"sources": {"wrench": "franka", "poses": "sim", "reset": "sim"}}
    built_in_sources = {"poses": {"sim": SimPoses}, "reset": {"sim": SimReset}}

    def __init__(self, spec: TaskSpec, gui: bool = False, visual: bool = False, cell_file=None,
                 robot: str | None = None, dry_run: bool = False, realtime: float | bool = True):
        self.spec, self.placements = spec, {}
        self.realtime = realtime  # 1 kHz of simulation per wall second at most: the server sleeps, not spins
        self._jobs: queue.Queue = queue.Queue()
        super().__init__(spec, gui, visual, cell_file, robot, dry_run)

    def _serve(self) -> str:
        self.sim = MujocoSimulator()
        self.sim.__enter__()
        arm = self.sim.add_robot()
        arm.__class__ = WristSensingRobot
        self.arm = arm
        build_scene(self.sim, self.spec, {})
        self.server = SimulationServer(self.sim)
        self.server.__enter__()
        model = self.sim.model
        self._sensor = (int(model.sensor_adr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, FORCE)]),
                        int(model.sensor_adr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, TORQUE)]),
                        mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, SENSOR_SITE),
                        mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, HAND))
        self._hand_mass = float(model.body_subtreemass[self._sensor[3]])
        self.sim.register_pre_step_callback(self._run_jobs)
        self.sim.register_post_step_callback(self._sense)
        self.truth = MujocoTruth(self)
        self.server.run_async(self.realtime)
        return arm.hostname

    def _sense(self, sim) -> None:
        """After every physics step: the external wrench on the hand, its own weight removed, in world axes."""
        data = sim.data
        force_adr, torque_adr, site, hand = self._sensor
        rotation = data.site_xmat[site].reshape(3, 3)
        weight = self._hand_mass * GRAVITY
        lever = data.subtree_com[hand] - data.site_xpos[site]
        force = -(rotation @ data.sensordata[force_adr:force_adr + 3]) - weight
        torque = -(rotation @ data.sensordata[torque_adr:torque_adr + 3]) - np.cross(lever, weight)
        self.arm.wrench = tuple(float(v) for v in np.concatenate([force, torque]))

    def _run_jobs(self, sim) -> None:
        while True:
            try:
                job, done = self._jobs.get_nowait()
            except queue.Empty:
                return
            job(sim.model, sim.data)
            done.set()

    def in_sim_thread(self, job, timeout: float = 5.0) -> None:
        done = threading.Event()
        self._jobs.put((job, done))
        if not done.wait(timeout):
            raise RuntimeError("franky-sim's loop did not run a scene change")

    def place_objects(self) -> None:
        """Every free part at its placement, upright and at rest."""
        model = self.sim.model
        spec = self.spec

        def job(model_, data):
            for name, obj in spec.objects.items():
                if isinstance(obj, Hole):
                    continue
                joint = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"{name}_joint")
                q, v = int(model.jnt_qposadr[joint]), int(model.jnt_dofadr[joint])
                x, y = self.placements.get(name, obj.position)
                data.qpos[q:q + 7] = [x, y, 0.0, np.cos(obj.yaw / 2), 0.0, 0.0, np.sin(obj.yaw / 2)]
                data.qvel[v:v + 6] = 0.0
            mujoco.mj_forward(model_, data)

        self.in_sim_thread(job)

    def reset(self, displacement=None, watched: bool = False) -> None:
        """As a real cell's, the parts put back where they stand in this execution (a recording displaces them)."""
        self.placements = {name: tuple(np.add(self.spec.objects[name].position, offset))
                           for name, offset in (displacement or {}).items()}
        super().reset(None, watched)

    def close(self) -> None:
        self.server.__exit__(None, None, None)
        self.sim.__exit__(None, None, None)
