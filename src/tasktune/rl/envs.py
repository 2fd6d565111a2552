"""Gymnasium environments of the position models (paper, section III-D 1 and 2).

Observation: the current parameters (normalized to [-1, 1] over their bounds) and the physical
positions they produce (the TCP where it grasps and where it inserts, in the robot's frame, in
metres); the generic model adds the object type (one-hot) and its dimensions.
Action: [-1, 1]^n, scaled by each parameter's delta_max and added to the parameters.
Reward: eq. (6). An episode starts from a sampled programming error (and a vision error when
enabled), terminates on full success (grasped and inserted) and is truncated at `max_steps`.
`info["is_success"]` is set at every step.

`PositionEnv` judges with the calibrated fictitious cell (no physics); `PositionSimEnv` has the
same spaces and executes every step in the PyBullet cell.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..params import Parameter, ParameterSpace
from ..success import ActionOutcome
from ..scenario import sample_scenario
from ..spec.loader import TaskDefinition, load_task
from ..spec.schema import Hole, radial_clearance
from .cell_model import SHAPES, CellConstants, Layout, ObjectGeometry, predict

PARAMETER_NAMES = ("grasp.x", "grasp.y", "grasp.z", "insert.x", "insert.y", "insert.z")


class PositionEnv(gym.Env):
    """Fictitious environment of the Position model on a task file (default: peg-in-hole)."""

    metadata = {"render_modes": []}

    def __init__(self, task: str = "peg-in-hole", vision_error: bool = False, max_steps: int = 20,
                 constants: CellConstants | None = None):
        self.definition: TaskDefinition = load_task(task)
        self.space = self.definition.space.subspace(PARAMETER_NAMES)
        self.vision = vision_error
        self.max_steps = max_steps
        self.constants = constants or CellConstants.load()
        spec = self.definition.spec
        peg, hole = spec.objects["peg"], spec.objects["hole"]
        self.geometry = ObjectGeometry("cylinder", peg.radius, peg.height)
        self.layout = Layout(np.array([*peg.position, 0.0]), np.array([*hole.position, hole.depth]), hole.depth,
                             radial_clearance(hole, peg))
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
        truncated = self.steps >= self.max_steps and not terminated
        info = {"is_success": terminated, "grasped": outcome.grasped, "collided": outcome.collided,
                "inserted": outcome.inserted, "params": self.space.to_dict(self.params)}
        return self.observe(), float(outcome.reward), terminated, truncated, info

    # ------------------------------------------------------------------ model of the cell

    def execute(self, params: np.ndarray) -> ActionOutcome:
        return predict(params[:3], params[3:], self.vision_error, self.geometry, self.layout, self.constants)

    def observe(self) -> np.ndarray:
        """Normalized parameters, then the TCP positions they produce (as the robot believes)."""
        centre = (self.space.low + self.space.high) / 2
        half = (self.space.high - self.space.low) / 2
        grasp_tcp = self.layout.object_frame + self.params[:3]
        insert_tcp = self.layout.hole_frame + self.params[3:]
        return np.concatenate([(self.params - centre) / half, grasp_tcp, insert_tcp]).astype(np.float32)


class PositionSimEnv(PositionEnv):
    """The same spaces; every step executes the task in the PyBullet cell."""

    def __init__(self, task: str = "peg-in-hole", vision_error: bool = False, max_steps: int = 20):
        super().__init__(task, vision_error, max_steps)
        self._executor = None

    def execute(self, params: np.ndarray) -> ActionOutcome:
        from ..execution import Executor

        if self._executor is None:
            self._executor = Executor(self.definition)
        return self._executor.execute(self.space.to_dict(params), tuple(self.vision_error)).actions[0]

    def close(self):
        if self._executor is not None:
            self._executor.close()
            self._executor = None


# Object families of the generic model: dimension ranges (metres).
GENERIC_RANGES = {"radius": (0.02, 0.035), "height": (0.06, 0.12)}
GENERIC_SPACE = ParameterSpace([
    Parameter("grasp.x", 0.0, -0.04, 0.04, 0.01), Parameter("grasp.y", 0.0, -0.04, 0.04, 0.01),
    Parameter("grasp.z", 0.08, 0.02, 0.14, 0.01), Parameter("insert.x", 0.0, -0.04, 0.04, 0.01),
    Parameter("insert.y", 0.0, -0.04, 0.04, 0.01), Parameter("insert.z", 0.1, 0.03, 0.2, 0.01),
])
GRASP_BELOW_TOP = 0.015  # nominal TCP depth below an object's top (a sphere is grasped at its equator)
APPROACH_ABOVE_OPENING = 0.015  # nominal height of the object's base above the hole at the insertion pose


def nominal_parameters(obj: ObjectGeometry) -> np.ndarray:
    grasp_z = obj.radius if obj.shape == "sphere" else obj.height - GRASP_BELOW_TOP
    return np.array([0.0, 0.0, grasp_z, 0.0, 0.0, grasp_z + APPROACH_ABOVE_OPENING])


def hole_depth_for(obj: ObjectGeometry) -> float:
    return obj.radius if obj.shape == "sphere" else 0.7 * obj.height


GENERIC_CLEARANCE = 0.002  # the hole is this much wider than the object (radius, or half-width)


def generic_hole(obj: ObjectGeometry, position=(0.0, 0.0)) -> Hole:
    """The hole that fits a generic object: square for a box, round otherwise."""
    return Hole(shape="hole", radius=obj.radius + GENERIC_CLEARANCE, depth=hole_depth_for(obj), position=position,
                profile="square" if obj.shape == "box" else "round")


def generic_clearance(obj: ObjectGeometry) -> float:
    return generic_hole(obj).reach - obj.radius


class GenericPositionEnv(PositionEnv):
    """The Generic position model's environment: a box, cylinder, cone or sphere of random size per
    episode, its type and dimensions in the observation, the hole made to fit it (2 mm clearance)."""

    def __init__(self, vision_error: bool = False, max_steps: int = 20, constants: CellConstants | None = None):
        super().__init__("peg-in-hole", vision_error, max_steps, constants)
        self.space = GENERIC_SPACE
        self.action_space = spaces.Box(-1.0, 1.0, (self.space.dim,), dtype=np.float32)
        self.observation_space = spaces.Box(-2.0, 2.0, (self.observation_size(),), dtype=np.float32)
        self.params = self.space.to_vector(self.space.defaults)

    def observation_size(self) -> int:
        return self.space.dim + 6 + len(SHAPES) + 2

    def sample_object(self) -> ObjectGeometry:
        shape = SHAPES[int(self.np_random.integers(len(SHAPES)))]
        radius = float(self.np_random.uniform(*GENERIC_RANGES["radius"]))
        height = 2 * radius if shape == "sphere" else float(self.np_random.uniform(*GENERIC_RANGES["height"]))
        return ObjectGeometry(shape, radius, height)

    def nominal(self) -> np.ndarray:
        return nominal_parameters(self.geometry)

    def sample_episode(self) -> None:
        self.geometry = self.sample_object()
        depth = hole_depth_for(self.geometry)
        self.layout = Layout(self.layout.object_frame, np.array([*self.layout.hole_frame[:2], depth]), depth,
                             generic_clearance(self.geometry))
        super().sample_episode()

    def observe(self) -> np.ndarray:
        one_hot = np.eye(len(SHAPES))[SHAPES.index(self.geometry.shape)]
        dims = [self.geometry.radius / GENERIC_RANGES["radius"][1], self.geometry.height / GENERIC_RANGES["height"][1]]
        return np.concatenate([super().observe(), one_hot, dims]).astype(np.float32)
