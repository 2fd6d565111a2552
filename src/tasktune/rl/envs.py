"""Gymnasium environments of the position models (paper, section III-D 1 and 2).

Observation: the current parameters (normalized to [-1, 1] over their bounds) and the physical
positions they produce (the TCP where it grasps and where it inserts, in the robot's frame, in
metres); the generic model adds the object type (one-hot) and its dimensions.
Action: [-1, 1]^n, scaled by each parameter's delta_max and added to the parameters.
Reward: eq. (6) plus `reward_offset`. Eq. (6) is positive whenever the object is held, so an agent
that holds it and never finishes would out-earn one that succeeds; with the default offset of -1
every step before success costs, and the reward trains with any standard client. `info["eq6"]`
keeps the paper's reward. An episode starts from a sampled programming error (and a vision error
when enabled) and terminates on full success (grasped and inserted); the time limit is the
registration's `max_episode_steps`. `info["is_success"]` is set at every step.

`PositionEnv` judges with the calibrated fictitious cell (no physics); `PositionSimEnv` has the
same spaces and executes every step in the PyBullet cell. `render_mode="rgb_array"` returns the
PyBullet camera's picture of the scene; "human" shows it in the PyBullet GUI.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..params import Parameter, ParameterSpace
from ..scenario import sample_scenario
from ..spec.loader import TaskDefinition, load_task
from ..spec.schema import Hole, radial_clearance
from ..success import ActionOutcome
from .cell_model import SHAPES, CellConstants, Layout, ObjectGeometry, predict

PARAMETER_NAMES = ("grasp.x", "grasp.y", "grasp.z", "insert.x", "insert.y", "insert.z")
REWARD_OFFSET = -1.0  # added to eq. (6): see the module docstring
RENDER_MODES = ["rgb_array", "human"]


class CellPicture:
    """Rendering for the environments: a PyBullet cell of the task, posed to show the episode."""

    metadata = {"render_modes": RENDER_MODES, "render_fps": 4}
    render_mode: str | None = None

    def _picture_task(self) -> TaskDefinition:
        return self.definition

    def pose_picture(self, cell) -> None:
        """Arrange `cell` to show the current state (by default: the gripper at the grasp position)."""
        cell.reset()
        cell.robot.place(self.grasp_tcp())

    def picture_cell(self):
        from ..sim.cell import Cell

        task = self._picture_task()
        cached = getattr(self, "_picture", None)
        if cached is None or cached[0] is not task:
            self.close_picture()
            self._picture = (task, Cell(task.spec, gui=self.render_mode == "human", visual=True))
        return self._picture[1]

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() was called without a render_mode; pass render_mode='rgb_array' to gym.make")
            return None
        from ..sim.camera import snapshot

        cell = self.executed_cell()
        if cell is None:
            cell = self.picture_cell()
            with cell.world.drawing_paused():
                self.pose_picture(cell)
        if self.render_mode == "rgb_array":
            return snapshot(cell, self._picture_task().spec.camera)
        return None

    def executed_cell(self):
        """A PyBullet twin's own cell, as its last step left it (pictured as is), or None."""
        executor = getattr(self, "_executor", None)
        return executor.cell if executor is not None and self.render_mode == "rgb_array" else None

    def close_picture(self) -> None:
        cached = getattr(self, "_picture", None)
        if cached is not None:
            cached[1].close()
            self._picture = None


class PositionEnv(CellPicture, gym.Env):
    """Fictitious environment of the Position model on a task file (default: peg-in-hole)."""

    def __init__(self, task: str = "peg-in-hole", vision_error: bool = False, reward_offset: float = REWARD_OFFSET,
                 render_mode: str | None = None, constants: CellConstants | None = None):
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise ValueError(f"render_mode must be one of {RENDER_MODES}, got {render_mode!r}")
        self.render_mode = render_mode
        self.definition: TaskDefinition = load_task(task)
        self.space = self.definition.space.subspace(PARAMETER_NAMES)
        self.vision = bool(vision_error)
        self.reward_offset = float(reward_offset)
        self.constants = constants or CellConstants.load()
        spec = self.definition.spec
        peg, hole = spec.objects["peg"], spec.objects["hole"]
        self.geometry = ObjectGeometry("cylinder", peg.radius, peg.height)
        self.layout = Layout(np.array([*peg.position, 0.0]), np.array([*hole.position, hole.depth]), hole.depth,
                             radial_clearance(hole, peg), hole.profile)
        self.action_space = spaces.Box(-1.0, 1.0, (self.space.dim,), dtype=np.float32)
        self.observation_space = spaces.Box(-2.0, 2.0, (self.observation_size(),), dtype=np.float32)
        self.params = self.space.to_vector(self.space.defaults)
        self.vision_error = np.zeros(2)
        self.steps = 0

    # ------------------------------------------------------------------ episode

    def observation_size(self) -> int:
        return self.space.dim + 6

    def nominal(self) -> np.ndarray:
        """The parameters that succeed without errors (the programming error is added to them)."""
        return self.space.to_vector(self.space.defaults)

    def sample_episode(self) -> None:
        """Draw the vision error (when enabled) and the programming error of a new episode."""
        scenario = sample_scenario(self.space, self.definition.spec.scenario, self.np_random, self.vision)
        self.params = scenario.programmed_vector(self.space, self.nominal())
        self.vision_error = np.asarray(scenario.vision_error)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self.sample_episode()
        if options and "params" in options:
            self.params = self.space.to_vector(options["params"])
        if options and "vision_error" in options:
            self.vision_error = np.asarray(options["vision_error"], dtype=float)
        self.steps = 0
        return self.observe(), {"params": self.space.to_dict(self.params)}

    def step(self, action):
        action = np.clip(np.asarray(action, dtype=float), -1.0, 1.0)
        self.params = np.clip(self.params + action * self.space.delta_max, self.space.low, self.space.high)
        outcome = self.execute(self.params)
        self.steps += 1
        terminated = bool(outcome.grasped and outcome.inserted)
        info = {"is_success": terminated, "eq6": float(outcome.reward), "grasped": outcome.grasped,
                "collided": outcome.collided, "inserted": outcome.inserted, "params": self.space.to_dict(self.params)}
        return self.observe(), float(outcome.reward) + self.reward_offset, terminated, False, info

    # ------------------------------------------------------------------ model of the cell

    def execute(self, params: np.ndarray) -> ActionOutcome:
        return predict(params[:3], params[3:], self.vision_error, self.geometry, self.layout, self.constants)

    def grasp_tcp(self) -> np.ndarray:
        """Where the gripper closes: the detected object frame plus the grasp offset."""
        return self.layout.object_frame + np.array([*self.vision_error, 0.0]) + self.params[:3]

    def observation_for(self, values: dict[str, float], forces=None) -> np.ndarray:
        """What the model would observe at these parameters (an optimizer's view; forces unused)."""
        self.params = self.space.to_vector(values)
        return self.observe()

    def observe(self) -> np.ndarray:
        """Normalized parameters, then the TCP positions they produce (as the robot believes)."""
        centre = (self.space.low + self.space.high) / 2
        half = (self.space.high - self.space.low) / 2
        grasp_tcp = self.layout.object_frame + self.params[:3]
        insert_tcp = self.layout.hole_frame + self.params[3:]
        return np.concatenate([(self.params - centre) / half, grasp_tcp, insert_tcp]).astype(np.float32)

    def close(self):
        self.close_picture()

    def simulation_cost(self) -> dict:
        """The PyBullet time behind this environment's data (Table 2's simulation time)."""
        from .calibrate import saved_simulation_time

        return {"source": "the fictitious cell's calibration against PyBullet (tasktune calibrate)",
                "simulation_time_s": saved_simulation_time()}


class SimulatedSteps:
    """Every step executes the task in its PyBullet cell (one client per environment instance);
    the picture is the cell as that execution left it."""

    _executor = None
    _executor_task = None

    def execute(self, params: np.ndarray) -> ActionOutcome:
        from ..execution import Executor

        task = self._picture_task()
        if self._executor is None or self._executor_task is not task:
            self.close_executor()
            self._executor, self._executor_task = Executor(task, visual=self.render_mode == "rgb_array"), task
        values = {**task.space.defaults, **self.space.to_dict(params)}
        return self._executor.execute(values, tuple(self.vision_error)).actions[0]

    def close_executor(self) -> None:
        if self._executor is not None:
            self._executor.close()
            self._executor = None

    def close(self):
        self.close_executor()
        super().close()


class PositionSimEnv(SimulatedSteps, PositionEnv):
    """The Position model's spaces; every step executes the task in the PyBullet cell."""


# Object families of the generic model: dimension ranges (metres).
GENERIC_RANGES = {"radius": (0.02, 0.035), "height": (0.06, 0.12)}
GENERIC_SPACE = ParameterSpace([
    Parameter("grasp.x", 0.0, -0.04, 0.04, 0.01), Parameter("grasp.y", 0.0, -0.04, 0.04, 0.01),
    Parameter("grasp.z", 0.08, 0.02, 0.14, 0.01), Parameter("insert.x", 0.0, -0.04, 0.04, 0.01),
    Parameter("insert.y", 0.0, -0.04, 0.04, 0.01), Parameter("insert.z", 0.1, 0.03, 0.2, 0.01),
])
GRASP_BELOW_TOP = 0.015  # nominal TCP depth below an object's top (a sphere is grasped at its equator)
APPROACH_ABOVE_OPENING = 0.015  # nominal height of the object's base above the hole at the insertion pose
GENERIC_CLEARANCE = 0.002  # the hole is this much wider than the object (radius, or half-width)


def nominal_parameters(obj: ObjectGeometry) -> np.ndarray:
    grasp_z = obj.radius if obj.shape == "sphere" else obj.height - GRASP_BELOW_TOP
    return np.array([0.0, 0.0, grasp_z, 0.0, 0.0, grasp_z + APPROACH_ABOVE_OPENING])


def hole_depth_for(obj: ObjectGeometry) -> float:
    return obj.radius if obj.shape == "sphere" else 0.7 * obj.height


def generic_hole(obj: ObjectGeometry, position=(0.0, 0.0)) -> Hole:
    """The hole that fits a generic object: square for a box, round otherwise."""
    return Hole(shape="hole", radius=obj.radius + GENERIC_CLEARANCE, depth=hole_depth_for(obj), position=position,
                profile="square" if obj.shape == "box" else "round")


def generic_clearance(obj: ObjectGeometry) -> float:
    return generic_hole(obj).reach - obj.radius


class GenericPositionEnv(PositionEnv):
    """The Generic position model's environment: a box, cylinder, cone or sphere of random size per
    episode, its type and dimensions in the observation, the hole made to fit it (2 mm clearance)."""

    def __init__(self, vision_error: bool = False, reward_offset: float = REWARD_OFFSET,
                 render_mode: str | None = None, constants: CellConstants | None = None):
        super().__init__("peg-in-hole", vision_error, reward_offset, render_mode, constants)
        self.space = GENERIC_SPACE
        self.action_space = spaces.Box(-1.0, 1.0, (self.space.dim,), dtype=np.float32)
        self.observation_space = spaces.Box(-2.0, 2.0, (self.observation_size(),), dtype=np.float32)
        self.params = self.space.to_vector(self.space.defaults)
        self._tasks: dict[ObjectGeometry, TaskDefinition] = {}

    def observation_size(self) -> int:
        return self.space.dim + 6 + len(SHAPES) + 2

    def nominal(self) -> np.ndarray:
        return nominal_parameters(self.geometry)

    def sample_object(self) -> ObjectGeometry:
        shape = SHAPES[int(self.np_random.integers(len(SHAPES)))]
        radius = float(self.np_random.uniform(*GENERIC_RANGES["radius"]))
        height = 2 * radius if shape == "sphere" else float(self.np_random.uniform(*GENERIC_RANGES["height"]))
        return ObjectGeometry(shape, radius, height)

    def sample_episode(self) -> None:
        self.geometry = self.sample_object()
        depth = hole_depth_for(self.geometry)
        self.layout = Layout(self.layout.object_frame, np.array([*self.layout.hole_frame[:2], depth]), depth,
                             generic_clearance(self.geometry), generic_hole(self.geometry).profile)
        super().sample_episode()

    def _picture_task(self) -> TaskDefinition:
        """The peg-in-hole task with this episode's object and its fitted hole."""
        from .generic_tasks import generic_task

        if self.geometry not in self._tasks:
            self._tasks = {self.geometry: generic_task(self.geometry)}
        return self._tasks[self.geometry]

    def observe(self) -> np.ndarray:
        one_hot = np.eye(len(SHAPES))[SHAPES.index(self.geometry.shape)]
        dims = [self.geometry.radius / GENERIC_RANGES["radius"][1], self.geometry.height / GENERIC_RANGES["height"][1]]
        return np.concatenate([super().observe(), one_hot, dims]).astype(np.float32)


class GenericPositionSimEnv(SimulatedSteps, GenericPositionEnv):
    """The Generic position model's spaces; every step executes the episode's object in PyBullet."""
