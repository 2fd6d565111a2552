"""Gymnasium environments of the position models (paper, section III-D 1 and 2).

An environment is a task and a backend. The task: one task file's peg-in-hole (`Position`), or a box,
cylinder, cone or sphere of random size per episode with its hole made to fit it (`GenericPosition`,
its type and dimensions in the observation). The backend: the calibrated fictitious cell (no physics),
or a cell that executes every step (`cell="pybullet"`, the `...Sim` ids; any registered cell).

Observation: the current parameters (normalized to [-1, 1] over their bounds) and the physical
positions they produce (the TCP where it grasps and where it inserts, in the robot's frame, in
metres). Action: [-1, 1]^n, scaled by each parameter's delta_max and added to the parameters.
Reward: eq. (6) plus `reward_offset`. Eq. (6) is positive whenever the object is held, so an agent
that holds it and never finishes would out-earn one that succeeds; with the default offset of -1
every step before success costs, and the reward trains with any standard client. `info["eq6"]`
keeps the paper's reward. An episode starts from a sampled programming error (and a vision error
when enabled) and terminates on the judge's success; the time limit is the registration's
`max_episode_steps`. `info["is_success"]` is set at every step.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..judge.criteria import ActionOutcome
from ..spec.loader import TaskDefinition, load_task
from ..spec.scenario import sample_scenario
from ..spec.schema import radial_clearance
from ..task.execution import Executor
from .cell_model import SHAPES, CellConstants, Layout, ObjectGeometry, predict, saved_simulation_time
from .generic_tasks import GENERIC_RANGES, GENERIC_SPACE, generic_clearance, generic_hole, generic_task, hole_depth_for, \
    nominal_parameters
from .picture import RENDER_MODES, Picture

PARAMETER_NAMES = ("grasp.x", "grasp.y", "grasp.z", "insert.x", "insert.y", "insert.z")
REWARD_OFFSET = -1.0  # added to eq. (6): see the module docstring


class OneTask:
    """The task file's peg and hole, the same every episode."""

    def __init__(self, task: str):
        self.definition = load_task(task)
        self.space = self.definition.space.subspace(PARAMETER_NAMES)
        spec = self.definition.spec
        peg, hole = spec.objects["peg"], spec.objects["hole"]
        self.geometry = ObjectGeometry("cylinder", peg.radius, peg.height)
        self.layout = Layout(np.array([*peg.position, 0.0]), np.array([*hole.position, hole.depth]), hole.depth,
                             radial_clearance(hole, peg), hole.profile)

    def sample(self, rng) -> None:
        """Nothing to draw: the task stays."""

    def nominal(self) -> np.ndarray:
        """The parameters that succeed without errors (the programming error is added to them)."""
        return self.space.to_vector(self.space.defaults)

    def task(self) -> TaskDefinition:
        return self.definition

    def features(self) -> list[float]:
        return []


class GenericObjects(OneTask):
    """A box, cylinder, cone or sphere of random size per episode, its hole made to fit it (2 mm clearance);
    its type (one-hot) and dimensions are observed."""

    def __init__(self):
        super().__init__("peg-in-hole")
        self.space = GENERIC_SPACE
        self._tasks: dict[ObjectGeometry, TaskDefinition] = {}

    def sample(self, rng) -> None:
        shape = SHAPES[int(rng.integers(len(SHAPES)))]
        radius = float(rng.uniform(*GENERIC_RANGES["radius"]))
        height = 2 * radius if shape == "sphere" else float(rng.uniform(*GENERIC_RANGES["height"]))
        self.geometry = ObjectGeometry(shape, radius, height)
        depth = hole_depth_for(self.geometry)
        self.layout = Layout(self.layout.object_frame, np.array([*self.layout.hole_frame[:2], depth]), depth,
                             generic_clearance(self.geometry), generic_hole(self.geometry).profile)

    def nominal(self) -> np.ndarray:
        return nominal_parameters(self.geometry)

    def task(self) -> TaskDefinition:
        """The peg-in-hole task with this episode's object and its fitted hole."""
        if self.geometry not in self._tasks:
            self._tasks = {self.geometry: generic_task(self.geometry)}
        return self._tasks[self.geometry]

    def features(self) -> list[float]:
        one_hot = np.eye(len(SHAPES))[SHAPES.index(self.geometry.shape)]
        return [*one_hot, self.geometry.radius / GENERIC_RANGES["radius"][1],
                self.geometry.height / GENERIC_RANGES["height"][1]]


class CellBackend:
    """An env's cell that executes every step (one per environment instance), opened for the task the
    env executes and again when that task changes. The position envs and the force envs share it."""

    def __init__(self, cell, visual: bool):
        self.name, self.visual, self.executor, self.task = cell, visual, None, None

    def executor_for(self, task) -> Executor:
        if self.executor is None or self.task is not task:
            self.close()
            self.executor, self.task = Executor(task, visual=self.visual, cell=self.name), task
        return self.executor

    def cell(self):
        return None if self.executor is None else self.executor.cell

    def close(self) -> None:
        if self.executor is not None:
            self.executor.close()
            self.executor = None


class Simulated(CellBackend):
    """Every step executed in a cell."""

    def outcome(self, env: "PositionEnv", params: np.ndarray) -> ActionOutcome:
        task = env.variant.task()
        values = {**task.space.defaults, **env.space.to_dict(params)}
        return self.executor_for(task).execute(values, tuple(env.vision_error)).actions[0]


class Fictitious:
    """The calibrated fictitious cell: the outcome predicted from geometry, no physics."""

    def __init__(self, constants: CellConstants | None):
        self.constants = constants or CellConstants.load()

    def outcome(self, env: "PositionEnv", params: np.ndarray) -> ActionOutcome:
        v = env.variant
        return predict(params[:3], params[3:], env.vision_error, v.geometry, v.layout, self.constants)

    def cell(self):
        return None

    def close(self) -> None:
        pass


class PositionEnv(gym.Env):
    """The Position model's environment: a task (one task file's, or generic objects) and a backend."""

    metadata = {"render_modes": RENDER_MODES, "render_fps": 4}

    def __init__(self, task: str = "peg-in-hole", vision_error: bool = False, reward_offset: float = REWARD_OFFSET,
                 render_mode: str | None = None, constants: CellConstants | None = None,
                 cell: str | None = None, generic: bool = False):
        self.picture = Picture(render_mode)
        self.render_mode = render_mode
        self.variant = GenericObjects() if generic else OneTask(task)
        self.definition, self.space = self.variant.definition, self.variant.space
        self.cell = Fictitious(constants) if cell is None else Simulated(cell, render_mode == "rgb_array")
        self.vision = bool(vision_error)
        self.reward_offset = float(reward_offset)
        self.action_space = spaces.Box(-1.0, 1.0, (self.space.dim,), dtype=np.float32)
        size = self.space.dim + 6 + len(self.variant.features())
        self.observation_space = spaces.Box(-2.0, 2.0, (size,), dtype=np.float32)
        self.params = self.space.to_vector(self.space.defaults)
        self.vision_error = np.zeros(2)
        self.steps = 0

    # ------------------------------------------------------------------ episode

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self.variant.sample(self.np_random)
        scenario = sample_scenario(self.space, self.definition.spec.scenario, self.np_random, self.vision)
        self.params = scenario.programmed_vector(self.space, self.variant.nominal())
        self.vision_error = np.asarray(scenario.vision_error)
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
        info = {"is_success": outcome.success, "eq6": float(outcome.reward), "grasped": outcome.grasped,
                "collided": outcome.collided, "inserted": outcome.inserted, "params": self.space.to_dict(self.params)}
        return self.observe(), float(outcome.reward) + self.reward_offset, outcome.success, False, info

    def execute(self, params: np.ndarray) -> ActionOutcome:
        """The backend's outcome for these parameters (the episode's task and vision error)."""
        return self.cell.outcome(self, params)

    def nominal(self) -> np.ndarray:
        return self.variant.nominal()

    @property
    def geometry(self) -> ObjectGeometry:
        return self.variant.geometry

    @property
    def layout(self) -> Layout:
        return self.variant.layout

    @property
    def constants(self) -> CellConstants | None:
        return getattr(self.cell, "constants", None)

    # ------------------------------------------------------------------ what the model sees

    def observation_for(self, values: dict[str, float], forces=None) -> np.ndarray:
        """What the model would observe at these parameters (an optimizer's view; forces unused)."""
        self.params = self.space.to_vector(values)
        return self.observe()

    def observe(self) -> np.ndarray:
        """Normalized parameters, then the TCP positions they produce (as the robot believes), then the
        object's type and size for generic objects."""
        centre = (self.space.low + self.space.high) / 2
        half = (self.space.high - self.space.low) / 2
        grasp_tcp = self.variant.layout.object_frame + self.params[:3]
        insert_tcp = self.variant.layout.hole_frame + self.params[3:]
        return np.concatenate([(self.params - centre) / half, grasp_tcp, insert_tcp,
                               self.variant.features()]).astype(np.float32)

    def grasp_tcp(self) -> np.ndarray:
        """Where the gripper closes: the detected object frame plus the grasp offset."""
        return self.variant.layout.object_frame + np.array([*self.vision_error, 0.0]) + self.params[:3]

    def render(self):
        return self.picture.render(self.variant.task(), self.grasp_tcp, self.cell.cell())

    def close(self):
        self.cell.close()
        self.picture.close()

    def simulation_cost(self) -> dict:
        """The PyBullet time behind this environment's data (Table 2's simulation time)."""
        return {"source": "the fictitious cell's calibration against PyBullet (tasktune calibrate)",
                "simulation_time_s": saved_simulation_time()}
