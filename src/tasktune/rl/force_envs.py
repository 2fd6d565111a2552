"""Gymnasium environments of the force models (paper, sections III-D 3 and 4; reward eq. 7).

Observation: the model's parameters (normalized to [-1, 1] over their bounds), the TCP positions they
produce (as the robot believes them), and each recorded phase's wrist force/torque history,
resampled to `history_length` samples and divided by the recording's per-channel spread, with the
phase's duration. Action: [-1, 1]^n × δmax added to the parameters.

Reward: eq. (7) plus `reward_offset` (default -1, for the reason eq. (6) has one: see envs.py). In
the known range (the offset within the recorded grid): 1 - d(current, correct); outside: 0 -
d(current, theoretical), the theoretical position being the one that would be correct were the
object where it was detected. The correct position is the centre of the recorded successes (a part
held a little off-centre succeeds a little off the nominal parameters; for a 5 mm grid, the nominal).
Distances saturated to [0, 1] m; `info["eq7"]` keeps the paper's reward. `distance_unit` measures
them in another unit (0.01: centimetres): in metres, a millimetre-sized success region earns 0.001
more than a point 1 mm outside it, which hardly tells a policy where success is.

Episodes start from a programming error plus a localization error of the recording's objects (the
scenario's limits), kept within the recorded area. The fictitious environments take the histories
from the interpolated recording (no physics; 0.1 N / 0.005 N m of noise, so that a policy reads
the contact, not the last digits); their simulator-backed twins execute every step in PyBullet and
observe the measured history. Success is physical: in the twin, the execution's own; in the
fictitious environment, the recorded outcome at the nearest grid point of a 1 mm grid (for the 5 mm
peg-in-hole grid: the grasp's and the in-hand-corrected insertion's, from the 1 mm recordings).
`success_level` (e.g. 0.75) asks instead for the success interpolated between grid points to reach
that level: a quarter grid step inside the recorded region's edge, where the nearest-point rule
claims up to half a step the physics may not grant. A policy trained so aims inside, not at the edge
(measured on the assembly's hexagon: PyBullet disagreed at 0.25 mm outside the recorded region).

The errors are realised in the twin the way the recordings realise offsets: the true object stands
moved, the robot believes it where its spec puts it.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..errors import TaskTuneError
from ..forces.field import ForceField, Lookup
from ..forces.grid import along
from ..rewards import eq7_reward
from ..spec.schema import MoveToSpec
from .envs import REWARD_OFFSET, RENDER_MODES, CellPicture

FORCE_NOISE = (0.1, 0.005)  # std of the noise added to forces (N) and torques (N m) in the fictitious envs
HISTORY_LENGTH = 16  # samples per phase in the observation
SUCCESS_RADIUS = 0.0015  # m: the 5 mm grid's success rule (inside the 1 mm recordings' success region)
FEATURE_LIMIT = 10.0


def shipped_recording(task: str, kind: str) -> Path:
    return Path(str(resources.files("tasktune").joinpath("recordings", f"{task}-{kind}.h5")))


class ForceEnv(CellPicture, gym.Env):
    """Fictitious environment of a force model; `recording=PATH` selects another recording."""

    KIND = ""  # the recording of the task file's forces section this model learns from
    TASK = "peg-in-hole"
    # The first observation holds the history of executing the programmed parameters: one execution
    # before the first step, counted in the required steps (as the rl optimizer counts it).
    executions_at_reset = 1

    def __init__(self, recording: str | Path | None = None, vision_error: bool = True,
                 reward_offset: float = REWARD_OFFSET, render_mode: str | None = None,
                 force_noise: tuple[float, float] | None = FORCE_NOISE, history_length: int = HISTORY_LENGTH,
                 success_radius: float = SUCCESS_RADIUS, memory: int = 0, distance_unit: float = 1.0,
                 success_level: float | None = None):
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise ValueError(f"render_mode must be one of {RENDER_MODES}, got {render_mode!r}")
        self.render_mode = render_mode
        self.recording = Path(recording) if recording is not None else shipped_recording(self.TASK, self.KIND)
        self.field = ForceField(self.recording)
        if self.KIND and self.field.header.kind != self.KIND:
            raise TaskTuneError(f"{self.recording}: a '{self.field.header.kind}' recording, this environment needs "
                                f"a '{self.KIND}' one")
        self.definition = self.field.header.load_task()
        if self.definition.execution_hash != self.field.header.task_hash:
            raise TaskTuneError(f"{self.recording}: recorded on another version of the task "
                                f"{self.field.header.task} (its content hash differs): record it again")
        grid = self.field.grid
        self.space = self.definition.space.subspace(grid.parameters)
        self.nominal = self.space.to_vector(self.space.defaults)
        spec = self.definition.spec.forces.recordings[self.field.header.kind]
        frames = [self.frame_of(name) for name in grid.parameters]
        self.error_objects = tuple(spec.errors or dict.fromkeys(f for f in frames if f is not None))
        self.vision = bool(vision_error)
        self.reward_offset = float(reward_offset)
        if not distance_unit > 0:
            raise ValueError(f"distance_unit must be positive, got {distance_unit!r}")
        self.distance_unit = float(distance_unit)  # m; eq. (7)'s distances are in metres (1)
        if success_level is not None and not 0 < success_level <= 1:
            raise ValueError(f"success_level must be in (0, 1], got {success_level!r}")
        self.success_level = success_level
        self.force_noise = force_noise
        self.history_length = int(history_length)
        self.success_radius = float(success_radius)
        self._tcp_skills = self._skills_moved_by(grid.parameters)
        n = self.space.dim
        self.action_space = spaces.Box(-1.0, 1.0, (n,), dtype=np.float32)
        features = len(self.field.phases) * (6 * self.history_length + 1)
        self.memory = int(memory)  # earlier executions (parameters and features) also observed
        size = n + 3 * len(self._tcp_skills) + features + self.memory * (n + features)
        self.observation_space = spaces.Box(-FEATURE_LIMIT, FEATURE_LIMIT, (size,), dtype=np.float32)
        self.correct = self.field.success_centre()  # where, relative to nominal, the task truly succeeds
        self.params = self.nominal.copy()
        self.errors = {o: np.zeros(2) for o in self.error_objects}
        self.last_features = np.zeros(features, dtype=np.float32)
        self.remembered = [np.zeros(n + features, dtype=np.float32)] * self.memory

    # ------------------------------------------------------------------ geometry

    def _skills_moved_by(self, names) -> list[MoveToSpec]:
        """The move_to skills whose offsets the model's parameters set (their TCPs are observed)."""
        return [s for a in self.definition.spec.actions for s in a.skills
                if isinstance(s, MoveToSpec) and any(v in names for v in s.offset)]

    def _values(self) -> dict[str, float]:
        return {**self.definition.space.defaults, **self.space.to_dict(self.params)}

    def tcp_positions(self) -> np.ndarray:
        """Where the robot believes each observed move puts the TCP (object frames as specified)."""
        values, out = self._values(), []
        for skill in self._tcp_skills:
            obj = self.definition.spec.objects[skill.frame]
            height = getattr(obj, "depth", 0.0) if obj.shape == "hole" else 0.0
            c, s = np.cos(obj.yaw), np.sin(obj.yaw)
            dx, dy, dz = (values[v] if isinstance(v, str) else float(v) for v in skill.offset)
            out.append([obj.position[0] + c * dx - s * dy, obj.position[1] + s * dx + c * dy, height + dz])
        return np.asarray(out, dtype=float).reshape(-1)

    def frame_of(self, parameter: str) -> str | None:
        """The object whose frame a parameter is relative to (the move_to skill that uses it)."""
        for action in self.definition.spec.actions:
            for skill in action.skills:
                if isinstance(skill, MoveToSpec) and parameter in skill.offset and skill.frame in self.definition.spec.objects:
                    return skill.frame
        return None

    def offset(self) -> np.ndarray:
        """The current parameters' offset from the correct position (the true objects'), per axis: a
        localization error of the frame a parameter is relative to shifts where it lands."""
        grid = self.field.grid
        out = self.params - self.nominal
        for j, (name, direction) in enumerate(zip(grid.parameters, grid.directions)):
            frame = self.frame_of(name)
            if frame in self.errors:
                out[j] += float(self.errors[frame] @ along(self.definition, frame, direction))
        return out

    # ------------------------------------------------------------------ episode

    def sample_episode(self) -> None:
        """Programming error plus localization errors, redrawn until the offset is in the recorded area."""
        scenario = self.definition.spec.scenario
        limits = np.array([scenario.programming_error.get(p.name, p.delta_max) for p in self.space])
        limit = scenario.vision_error if self.vision else 0.0
        for _ in range(100):
            self.errors = {o: self.np_random.uniform(-limit, limit, 2) for o in self.error_objects}
            self.params = np.clip(self.nominal + self.np_random.uniform(-1, 1, self.space.dim) * limits,
                                  self.space.low, self.space.high)
            if self.field.in_known_range(self.offset()):
                return
        offset = self.offset()  # rare: pull the parameters back so that the offset is on the grid's edge
        inside = np.clip(offset, -self.field.grid.limit, self.field.grid.limit)
        self.params = np.clip(self.params + inside - offset, self.space.low, self.space.high)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self.sample_episode()
        if options and "params" in options:
            self.params = self.space.to_vector({**self.space.defaults, **options["params"]})
        if options and "errors" in options:
            self.errors = {o: np.asarray(options["errors"].get(o, (0.0, 0.0)), dtype=float) for o in self.error_objects}
        self.remembered = [np.zeros_like(r) for r in self.remembered]
        self.last_features = self.features(*self.measure()[:2])
        return self.observe(), {"params": self.space.to_dict(self.params), "offset": self.offset().tolist()}

    def step(self, action):
        action = np.clip(np.asarray(action, dtype=float), -1.0, 1.0)
        self._remember()
        self.params = np.clip(self.params + action * self.space.delta_max, self.space.low, self.space.high)
        histories, durations, success = self.measure()
        self.last_features = self.features(histories, durations)
        offset = self.offset()
        inside = self.field.in_known_range(offset)
        distances = (float(np.linalg.norm(offset - self.correct)),
                     float(np.linalg.norm(self.params - self.nominal - self.correct)))
        eq7 = eq7_reward(inside, *distances)
        shaped = eq7_reward(inside, *(d / self.distance_unit for d in distances))
        info = {"is_success": bool(success), "eq7": eq7, "in_known_range": inside,
                "offset": offset.tolist(), "params": self.space.to_dict(self.params)}
        return self.observe(), shaped + self.reward_offset, bool(success), False, info

    # ------------------------------------------------------------------ what the model sees

    def measure(self) -> tuple[dict, dict, bool]:
        """The histories at the current parameters and whether the task succeeds (the recording's)."""
        offset = self.offset()
        lookup = self.lookup(offset)
        histories = lookup.histories
        if self.force_noise is not None and lookup.in_known_range:  # outside, the paper's zeros
            noise = np.array([*[self.force_noise[0]] * 3, *[self.force_noise[1]] * 3])
            histories = {p: h + self.np_random.normal(0.0, 1.0, h.shape) * noise for p, h in histories.items()}
        return histories, lookup.durations, self.recorded_success(offset)

    def lookup(self, offset: np.ndarray):
        return self.field(offset)

    def recorded_success(self, offset: np.ndarray) -> bool:
        if self.field.grid.fine:  # what happened there
            if self.success_level is not None:  # only well inside the recorded region
                return self.field.outcome_level(offset, "success") >= self.success_level
            return self.field.outcome(offset, "success")
        return bool(np.all(np.abs(offset) <= self.success_radius))

    def features(self, histories: dict, durations: dict) -> np.ndarray:
        parts = []
        at = np.linspace(0.0, 1.0, self.history_length)
        for phase in self.field.phases:
            history = np.asarray(histories[phase], dtype=float)
            t = np.linspace(0.0, 1.0, len(history))
            resampled = np.stack([np.interp(at, t, history[:, k]) for k in range(6)], axis=1)
            parts.append((resampled / self.field.scales[phase]).reshape(-1))
            parts.append([durations[phase] / self.field.typical_durations[phase]])
        return np.clip(np.concatenate(parts), -FEATURE_LIMIT, FEATURE_LIMIT).astype(np.float32)

    uses_forces = True

    def observation_for(self, values: dict[str, float], forces: dict | None) -> np.ndarray:
        """What the model observes after an execution at `values` that measured `forces` (phase ->
        (history, duration)); none yet (the first proposal) reads as zeros, as outside the known range."""
        self._remember()
        self.params = self.space.to_vector(values)
        if forces is None:
            forces = {p: (np.zeros((self.field.length, 6)), 0.0) for p in self.field.phases}
        self.last_features = self.features({p: forces[p][0] for p in self.field.phases},
                                           {p: forces[p][1] for p in self.field.phases})
        return self.observe()

    def _normalized(self) -> np.ndarray:
        return 2 * (self.params - self.space.low) / (self.space.high - self.space.low) - 1

    def _remember(self) -> None:
        """The execution about to be superseded joins the remembered ones (newest first)."""
        if self.memory:
            current = np.concatenate([self._normalized(), self.last_features]).astype(np.float32)
            self.remembered = [current] + self.remembered[:-1]

    def observe(self) -> np.ndarray:
        return np.concatenate([self._normalized(), self.tcp_positions(), self.last_features,
                               *self.remembered]).astype(np.float32)

    # ------------------------------------------------------------------ pictures and costs

    def grasp_tcp(self) -> np.ndarray:
        return self.tcp_positions()[:3]

    def simulation_cost(self) -> dict:
        return {"source": f"the recording {self.recording.name} ({self.field.grid.size} PyBullet executions)",
                "simulation_time_s": round(self.field.simulation_time_s, 1)}

    def close(self):
        self.close_picture()


class ForceSimEnv(ForceEnv):
    """The same spaces and reward; every step executes the task in PyBullet and observes its history."""

    _executor = None

    def __init__(self, recording: str | Path | None = None, vision_error: bool = True,
                 reward_offset: float = REWARD_OFFSET, render_mode: str | None = None,
                 history_length: int = HISTORY_LENGTH, success_radius: float = SUCCESS_RADIUS, memory: int = 0,
                 distance_unit: float = 1.0, success_level: float | None = None):
        super().__init__(recording, vision_error, reward_offset, render_mode, None, history_length, success_radius,
                         memory, distance_unit, success_level)

    def measure(self) -> tuple[dict, dict, bool]:
        from ..execution import Executor

        if self._executor is None:
            self._executor = Executor(self.definition, visual=self.render_mode == "rgb_array")
        vision = {o: tuple(e) for o, e in self.errors.items()}
        # An object the recording moved is moved here too (the belief stays put); any other error
        # is a shifted belief, as the recording's offset parameters are.
        recorded = set(self.field.grid.objects)
        moved = {o: (-float(e[0]), -float(e[1])) for o, e in self.errors.items() if o in recorded}
        action = self.field.header.action
        result = self._executor.execute(self._earlier_actions_corrected(self._values()), vision, displacement=moved,
                                        until_action=action)
        self.last_result = result
        histories = {p: result.phases[p][0] for p in self.field.phases}
        durations = {p: result.phases[p][1] for p in self.field.phases}
        return histories, durations, result.actions[action].success

    def _earlier_actions_corrected(self, values: dict[str, float]) -> dict[str, float]:
        """The model's action comes after others: those are executed as if perfectly tuned, their
        parameters corrected for the localization errors of the frames they are relative to."""
        values = dict(values)
        for action in self.definition.spec.actions[: self.field.header.action]:
            for skill in action.skills:
                if not isinstance(skill, MoveToSpec) or skill.frame not in self.errors:
                    continue
                error = self.errors[skill.frame]
                for name, direction in zip(skill.offset[:2], ("x", "y")):
                    if isinstance(name, str):
                        values[name] -= float(error @ along(self.definition, skill.frame, direction))
        return values

    def close(self):
        if self._executor is not None:
            self._executor.close()
            self._executor = None
        super().close()


class GraspForcesEnv(ForceEnv):
    KIND = "grasp"


class InsertionForcesEnv(ForceEnv):
    KIND = "insertion"


class InHandComposition:
    """The whole peg-in-hole from the two 1 mm recordings: the grasp as the grasp recording has it,
    and the insertion as the insertion recording has it once the peg's offset in the hand (the grasp's
    offset along the pads) is accounted for. Success is judged so (a 5 mm grid has too few points
    near success to judge it); with `source="composed"`, the histories come so too, at 1 mm."""

    def _judges(self) -> tuple[ForceField, ForceField]:
        if not hasattr(self, "_fine"):
            self._fine = (ForceField(shipped_recording(self.TASK, "grasp")),
                          ForceField(shipped_recording(self.TASK, "insertion")))
        return self._fine

    @staticmethod
    def _in_hand(offset: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        g, i = offset[:2], offset[2:]
        return g, np.array([i[0] - g[0], i[1]])

    def recorded_success(self, offset: np.ndarray) -> bool:
        grasp, insertion = self._judges()
        g, relative = self._in_hand(offset)
        return grasp.outcome(g, "grasped") and insertion.outcome(relative, "success")

    def lookup(self, offset: np.ndarray):
        if self.source == "joint":
            return super().lookup(offset)
        grasp, insertion = self._judges()
        g, relative = self._in_hand(offset)
        a, b = grasp(g), insertion(relative)
        return Lookup({**a.histories, **b.histories}, {**a.durations, **b.durations},
                      a.in_known_range and b.in_known_range and self.field.in_known_range(offset))


class HistorySource:
    """`source="joint"` (the paper's): histories from the 4,096-point recording of the whole task;
    "composed": from the 1 mm grasp and insertion recordings, composed through the in-hand offset.
    The twin accepts it too (it measures its own), so that a model's settings make its twin."""

    def __init__(self, *args, source: str = "joint", **kwargs):
        if source not in ("joint", "composed"):
            raise ValueError(f"source must be 'joint' or 'composed', got {source!r}")
        self.source = source
        super().__init__(*args, **kwargs)


class PegInHoleForcesEnv(HistorySource, InHandComposition, ForceEnv):
    KIND = "peg-in-hole"


class GraspForcesSimEnv(ForceSimEnv):
    KIND = "grasp"


class InsertionForcesSimEnv(ForceSimEnv):
    KIND = "insertion"


class PegInHoleForcesSimEnv(HistorySource, ForceSimEnv):  # judged by the execution itself
    KIND = "peg-in-hole"


class AssemblyForcesEnv(ForceEnv):
    """An assembly part's insertion (paper, Figures 10-12): the insertion of the container into the
    holder, of the hexagon into the container, or of the lid over it, the earlier actions perfect."""

    TASK = "assembly"


class AssemblyForcesSimEnv(ForceSimEnv):
    TASK = "assembly"


def _part(kind: str, base: type) -> type:
    return type(f"{base.__name__}[{kind}]", (base,), {"KIND": kind, "__module__": __name__})


ContainerInsertionForcesEnv = _part("container-insertion", AssemblyForcesEnv)
HexagonInsertionForcesEnv = _part("hexagon-insertion", AssemblyForcesEnv)
LidInsertionForcesEnv = _part("lid-insertion", AssemblyForcesEnv)
ContainerInsertionForcesSimEnv = _part("container-insertion", AssemblyForcesSimEnv)
HexagonInsertionForcesSimEnv = _part("hexagon-insertion", AssemblyForcesSimEnv)
LidInsertionForcesSimEnv = _part("lid-insertion", AssemblyForcesSimEnv)
