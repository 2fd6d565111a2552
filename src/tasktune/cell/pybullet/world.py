"""One PyBullet physics client per World: no module-level state, so many coexist in a process."""

from __future__ import annotations

import contextlib
import os
import sys
from typing import Callable

from ...errors import TaskTuneError
from ...spec.schema import Physics
from .bullet import BulletClient, c_output_silenced, pb, pybullet_data


class World:
    """A PyBullet client with the task's physics settings and a step counter, rebuilt empty for every
    execution. Step hooks (force recorders, the video camera) run after every simulation step.
    """

    def __init__(self, physics: Physics, gui: bool = False):
        if gui and sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
            # PyBullet's GUI calls exit() when it finds no X server; say so before it does.
            raise TaskTuneError("--gui needs a display, and DISPLAY is not set (run without --gui, or use --video)")
        self.physics = physics
        self.gui = gui
        with c_output_silenced(enabled=not gui):  # connecting prints argv[0]=
            self.bullet = BulletClient(connection_mode=pb.GUI if gui else pb.DIRECT)
        if gui:
            self.bullet.configureDebugVisualizer(pb.COV_ENABLE_GUI, 0)
        self.dt = physics.time_step
        self.steps = 0
        self.step_hooks: list[Callable[[], None]] = []
        self.rebuild()

    def rebuild(self) -> None:
        """An empty world with the task's physics settings: bodies, contacts, the broadphase, the solver's
        pools all new. Anything less kept state of the last execution: removing and re-creating every body
        still left results depending on what the process had executed before (PyBullet's pair cache,
        manifold and solver pools), and restoreState keeps contact caches."""
        self.bullet.resetSimulation()
        self.bullet.setAdditionalSearchPath(pybullet_data.getDataPath())
        self.bullet.setGravity(0, 0, -9.81)
        self.bullet.setPhysicsEngineParameter(
            fixedTimeStep=self.physics.time_step,
            numSolverIterations=self.physics.solver_iterations,
            deterministicOverlappingPairs=1,
        )
        self.steps = 0

    @contextlib.contextmanager
    def drawing_paused(self):
        """In the GUI, stop drawing while the scene is rebuilt (drawing every change costs seconds)."""
        if not self.gui:
            yield
            return
        self.bullet.configureDebugVisualizer(pb.COV_ENABLE_RENDERING, 0)
        try:
            yield
        finally:
            self.bullet.configureDebugVisualizer(pb.COV_ENABLE_RENDERING, 1)

    @property
    def time(self) -> float:
        return self.steps * self.dt

    def step(self) -> None:
        self.bullet.stepSimulation()
        self.steps += 1
        for hook in self.step_hooks:
            hook()

    def close(self) -> None:
        try:
            self.bullet.disconnect()
        except pb.error:
            pass
