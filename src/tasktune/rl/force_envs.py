"""Gymnasium environments of the force models (paper, sections III-D 3 and 4; reward eq. 7).

An environment is a recording of a task's forces section (grasp, insertion, peg-in-hole, or an
assembly part's insertion) and a backend: the recording itself (fictitious: the histories interpolated
between its grid points, 0.1 N / 0.005 N m of noise so that a policy reads the contact, not the last
digits) or a cell (every step executed and its measured history observed; `cell="pybullet"`, the
`...Sim` ids).

Observation: the model's parameters (normalized to [-1, 1] over their bounds), the TCP positions they
produce (as the robot believes them), and each recorded phase's wrist force/torque history,
resampled to `history_length` samples and divided by the recording's per-channel spread, with the
phase's duration; with `memory`, the previous executions' parameters and features too. Action:
[-1, 1]^n × δmax added to the parameters.

Reward: eq. (7) plus `reward_offset` (default -1, for the reason eq. (6) has one: see envs.py). In the
known range (the offset within the recorded grid): 1 - d(current, correct); outside: 0 -
d(current, theoretical), the theoretical position being the one that would be correct were the
object where it was detected. The correct position is the centre of the recorded successes.
Distances saturated to [0, 1] m; `info["eq7"]` keeps the paper's reward. `distance_unit` measures
them in another unit (0.01: centimetres): in metres, a millimetre-sized success region earns 0.001
more than a point 1 mm outside it, which hardly tells a policy where success is.

Episodes start from a programming error plus a localization error of the recording's objects (the
scenario's limits), kept within the recorded area. Success is physical: in PyBullet, the execution's
own; from the recording, the recorded outcome at the nearest point of a 1 mm grid (for the 5 mm
peg-in-hole grid: the grasp's and the in-hand-corrected insertion's, from the 1 mm recordings; with
`source="in-hand"`, the insertion's from the recordings made with the peg held off-centre: in_hand.py).
`success_level` (e.g. 0.75) asks instead for the success interpolated between grid points to reach
that level: inside the recorded region's edge, where the nearest-point rule claims up to half a step
the physics may not grant. The errors are realised in PyBullet the way the recordings realise offsets:
the true object stands moved, the robot believes it where its spec puts it.
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..errors import TaskTuneError
from ..forces.field import ForceField, Lookup
from ..judge.rewards import eq7_reward
from ..spec.geometry import axis_of, in_frame
from ..spec.scenario import Scenario, draw_errors, draw_programming
from ..spec.schema import MoveToSpec
from .envs import REWARD_OFFSET, CellBackend
from .in_hand import IN_HAND, InHand, shipped_recording
from .picture import RENDER_MODES, Picture

FORCE_NOISE = (0.1, 0.005)  # std of the noise added to forces (N) and torques (N m) from a recording
HISTORY_LENGTH = 16  # samples per phase in the observation
SUCCESS_RADIUS = 0.0015  # m: the 5 mm grid's success rule (inside the 1 mm recordings' success region)
FEATURE_LIMIT = 10.0
COMPOSED = ("composed", IN_HAND)
TASKS = {"grasp": "peg-in-hole", "insertion": "peg-in-hole", "peg-in-hole": "peg-in-hole"}  # else: the assembly


def resampled(history: np.ndarray, samples: int) -> np.ndarray:
    """(..., length, channels) histories resampled to `samples` evenly spaced times along their length:
    np.interp's arithmetic, operation for operation (so bit for bit on finite histories), for a whole
    batch at once."""
    length = history.shape[-2]
    if length == 1:
        return np.repeat(history, samples, axis=-2)
    t, at = np.linspace(0.0, 1.0, length), np.linspace(0.0, 1.0, samples)
    j = np.searchsorted(t, at, side="right") - 1  # t[j] <= at < t[j + 1]
    left = np.minimum(j, length - 2)
    y0, y1 = history[..., left, :], history[..., left + 1, :]
    slope = (y1 - y0) / (t[left + 1] - t[left])[:, None]
    between = slope * (at - t[left])[:, None] + y0
    on_a_sample = ((j == length - 1) | (t[left] == at))[:, None]
    return np.where(on_a_sample, history[..., j, :], between)


def wrench_features(field: ForceField, histories: dict, durations: dict, history_length: int) -> np.ndarray:
    """Each phase's wrench history resampled to `history_length` samples and divided by the recording's
    per-channel spread, with the phase's duration over its typical one: what a force model observes of an
    execution (before the clip to FEATURE_LIMIT). A batch of executions (histories (n, length, 6),
    durations (n,)) gives (n, features), each row what that execution alone gives."""
    parts = []
    for phase in field.phases:
        history = np.asarray(histories[phase], dtype=float)
        rows = history.shape[:-2]
        parts.append((resampled(history, history_length) / field.scales[phase]).reshape(*rows, -1))
        duration = np.asarray(durations[phase], dtype=float) / field.typical_durations[phase]
        parts.append(duration.reshape(*rows, 1))
    return np.concatenate(parts, axis=-1)


class Recorded:
    """The recording as the cell: interpolated histories with sensor noise, the recorded outcome."""

    def __init__(self, env: "ForceEnv", force_noise, source: str, success_level: float | None,
                 success_radius: float):
        self.noise = None if force_noise is None else np.array([*[force_noise[0]] * 3, *[force_noise[1]] * 3])
        peg_in_hole = env.field.header.kind == "peg-in-hole"
        self.in_hand = InHand(env.task_name, held=source == IN_HAND) if peg_in_hole else None
        self.source, self.level, self.radius = source, success_level, success_radius

    def measure(self, env: "ForceEnv") -> tuple[dict, dict, bool]:
        offset = env.offset()
        composed = self.in_hand is not None and self.source in COMPOSED
        lookup = self.in_hand.lookup(offset, env.field) if composed else env.field(offset)
        histories = lookup.histories
        if self.noise is not None and lookup.in_known_range:  # outside, the paper's zeros
            histories = {p: h + env.np_random.normal(0.0, 1.0, h.shape) * self.noise for p, h in histories.items()}
        return histories, lookup.durations, self.success(env, offset)

    def success(self, env: "ForceEnv", offset: np.ndarray) -> bool:
        if self.in_hand is not None:
            return self.in_hand.success(offset)
        if env.field.grid.fine:  # what happened there
            if self.level is not None:  # only well inside the recorded region
                return env.field.outcome_level(offset, "success") >= self.level
            return env.field.outcome(offset, "success")
        return bool(np.all(np.abs(offset) <= self.radius))

    def cell(self):
        return None

    def close(self) -> None:
        pass


class Simulated(CellBackend):
    """Every step executed in PyBullet: the recording's objects moved by the errors, the robot's belief
    where the spec puts them, the earlier actions executed as if perfectly tuned."""

    def measure(self, env: "ForceEnv") -> tuple[dict, dict, bool]:
        executor = self.executor_for(env.definition)
        vision = {o: tuple(e) for o, e in env.errors.items()}
        # An object the recording moved is moved here too (the belief stays put); any other error
        # is a shifted belief, as the recording's offset parameters are.
        recorded = set(env.field.grid.objects)
        moved = {o: (-float(e[0]), -float(e[1])) for o, e in env.errors.items() if o in recorded}
        action = env.field.header.action
        result = executor.execute(self.corrected(env, env.values()), vision, displacement=moved,
                                  until_action=action)
        self.last_result = result
        histories = {p: result.phases[p][0] for p in env.field.phases}
        durations = {p: result.phases[p][1] for p in env.field.phases}
        return histories, durations, result.actions[action].success

    @staticmethod
    def corrected(env: "ForceEnv", values: dict[str, float]) -> dict[str, float]:
        """The earlier actions' parameters corrected for the localization errors of their frames."""
        values = dict(values)
        for action in env.definition.spec.actions[: env.field.header.action]:
            for skill in action.skills:
                if not isinstance(skill, MoveToSpec) or skill.frame not in env.errors:
                    continue
                error = env.errors[skill.frame]
                for name, direction in zip(skill.offset[:2], ("x", "y")):
                    if isinstance(name, str):
                        yaw = env.definition.spec.objects[skill.frame].yaw
                        values[name] -= float(error @ axis_of(yaw, direction))
        return values

def checked_task(field: ForceField, kind: str):
    """The task a recording was made of, refused if the recording is of another kind or the task changed."""
    if field.header.kind != kind:
        raise TaskTuneError(f"{field.path}: a '{field.header.kind}' recording, this environment needs a '{kind}' one")
    task = field.header.load_task()
    if task.execution_hash != field.header.task_hash:
        raise TaskTuneError(f"{field.path}: recorded on another version of the task {field.header.task} "
                            "(its content hash differs): record it again")
    return task


class ForceEnv(gym.Env):
    """A force model's environment: a recording of the task's forces section and a backend."""

    metadata = {"render_modes": RENDER_MODES, "render_fps": 4}
    # The first observation holds the history of executing the programmed parameters: one execution
    # before the first step, counted in the required steps (as the rl optimizer counts it).
    executions_at_reset = 1
    uses_forces = True

    def __init__(self, kind: str, recording: str | Path | None = None, vision_error: bool = True,
                 reward_offset: float = REWARD_OFFSET, render_mode: str | None = None,
                 force_noise: tuple[float, float] | None = FORCE_NOISE, history_length: int = HISTORY_LENGTH,
                 success_radius: float = SUCCESS_RADIUS, memory: int = 0, distance_unit: float = 1.0,
                 success_level: float | None = None, source: str = "joint", cell: str | None = None):
        self.picture, self.render_mode = Picture(render_mode), render_mode
        self.kind, self.source = kind, source
        self.task_name = TASKS.get(kind, "assembly")
        self.recording = Path(recording) if recording is not None else shipped_recording(self.task_name, kind)
        self.field = ForceField(self.recording)
        self._check(kind, source, distance_unit, success_level)
        self.use(self.field, checked_task(self.field, kind))
        self.vision = bool(vision_error)
        self.reward_offset, self.distance_unit = float(reward_offset), float(distance_unit)
        self.history_length = int(history_length)
        n = self.space.dim
        self.action_space = spaces.Box(-1.0, 1.0, (n,), dtype=np.float32)
        features = len(self.field.phases) * (6 * self.history_length + 1)
        self.memory = int(memory)  # earlier executions (parameters and features) also observed
        size = n + 3 * len(self._tcp_skills) + features + self.memory * (n + features)
        self.observation_space = spaces.Box(-FEATURE_LIMIT, FEATURE_LIMIT, (size,), dtype=np.float32)
        self.params = self.nominal.copy()
        self.errors = {o: np.zeros(2) for o in self.error_objects}
        self.last_features = np.zeros(features, dtype=np.float32)
        self.remembered = [np.zeros(n + features, dtype=np.float32)] * self.memory
        self.cell = Recorded(self, force_noise, source, success_level, success_radius) if cell is None else \
            Simulated(cell, render_mode == "rgb_array")

    def use(self, field, definition) -> None:
        """Execute `definition`, its force section framed as `field` records it (the parameters it tunes,
        the objects its errors move, where it succeeds)."""
        self.field, self.definition = field, definition
        grid = field.grid
        self.space = definition.space.subspace(grid.parameters)
        self.nominal = self.space.to_vector(self.space.defaults)
        spec = definition.spec.forces.recordings[field.header.kind]
        frames = [self.frame_of(name) for name in grid.parameters]
        self.error_objects = tuple(spec.errors or dict.fromkeys(f for f in frames if f is not None))
        self._tcp_skills = self._skills_moved_by(grid.parameters)
        self.correct = field.success_centre()  # where, relative to nominal, the task truly succeeds

    def _check(self, kind: str, source: str, distance_unit: float, success_level: float | None) -> None:
        if source not in ("joint", *COMPOSED) or (source in COMPOSED and kind != "peg-in-hole"):
            raise ValueError(f"source must be 'joint' (or 'composed' or '{IN_HAND}' for peg-in-hole), got {source!r}")
        if not distance_unit > 0:
            raise ValueError(f"distance_unit must be positive, got {distance_unit!r}")
        if success_level is not None and not 0 < success_level <= 1:
            raise ValueError(f"success_level must be in (0, 1], got {success_level!r}")

    # ------------------------------------------------------------------ geometry

    def _skills_moved_by(self, names) -> list[MoveToSpec]:
        """The move_to skills whose offsets the model's parameters set (their TCPs are observed)."""
        return [s for a in self.definition.spec.actions for s in a.skills
                if isinstance(s, MoveToSpec) and any(v in names for v in s.offset)]

    def values(self) -> dict[str, float]:
        return {**self.definition.space.defaults, **self.space.to_dict(self.params)}

    def tcp_positions(self) -> np.ndarray:
        """Where the robot believes each observed move puts the TCP (object frames as specified)."""
        values, out = self.values(), []
        for skill in self._tcp_skills:
            obj = self.definition.spec.objects[skill.frame]
            frame = np.array([*obj.position, getattr(obj, "depth", 0.0) if obj.shape == "hole" else 0.0])
            out.append(in_frame(frame, obj.yaw, [values[v] if isinstance(v, str) else float(v) for v in skill.offset]))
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
                out[j] += float(self.errors[frame] @ axis_of(self.definition.spec.objects[frame].yaw, direction))
        return out

    # ------------------------------------------------------------------ episode

    def sample_episode(self) -> None:
        """Programming error plus localization errors, redrawn until the offset is in the recorded area."""
        scenario = self.definition.spec.scenario
        limit = scenario.vision_error if self.vision else 0.0
        for _ in range(100):
            self.errors = draw_errors(self.error_objects, limit, self.np_random)
            programmed = Scenario(programming_error=draw_programming(self.space, scenario, self.np_random))
            self.params = programmed.programmed_vector(self.space, self.nominal)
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
        self.last_features = self.features(*self.cell.measure(self)[:2])
        return self.observe(), {"params": self.space.to_dict(self.params), "offset": self.offset().tolist()}

    def step(self, action):
        action = np.clip(np.asarray(action, dtype=float), -1.0, 1.0)
        self._remember()
        self.params = np.clip(self.params + action * self.space.delta_max, self.space.low, self.space.high)
        histories, durations, success = self.cell.measure(self)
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

    def correction(self) -> np.ndarray:
        """The action that moves the parameters to where the task truly succeeds: what the environment
        knows (it drew the errors) and a policy has to read from the forces."""
        return np.clip((self.correct - self.offset()) / self.space.delta_max, -1.0, 1.0).astype(np.float32)

    def recorded_success(self, offset: np.ndarray) -> bool:
        """Whether the recording says the task succeeds at `offset` (from the correct position)."""
        return self.cell.success(self, np.asarray(offset, dtype=float))

    # ------------------------------------------------------------------ what the model sees

    def features(self, histories: dict, durations: dict) -> np.ndarray:
        return np.clip(wrench_features(self.field, histories, durations, self.history_length),
                       -FEATURE_LIMIT, FEATURE_LIMIT).astype(np.float32)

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

    def observed_features(self, obs: np.ndarray) -> np.ndarray:
        """The last execution's features within an observation."""
        start = self.space.dim + 3 * len(self._tcp_skills)
        return np.asarray(obs)[start:start + len(self.last_features)]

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

    def render(self):
        return self.picture.render(self.definition, lambda: self.tcp_positions()[:3], self.cell.cell())

    def _learned_from(self) -> list:
        """The recordings whose executions the model learns from: a whole peg-in-hole is judged by (and
        with `source: composed` also felt through) the grasp and insertion recordings, the joint recording
        then giving only its range."""
        in_hand = getattr(self.cell, "in_hand", None)
        used = [] if in_hand is not None and self.cell.source in COMPOSED else [self.field]
        return used + ([] if in_hand is None else in_hand.fields())

    def recordings(self) -> list[Path]:
        """Every recording file this environment reads (the one giving only its range too): what its
        recorded answers, and so a lookup's proposals, depend on."""
        return list(dict.fromkeys([self.field.path, *(field.path for field in self._learned_from())]))

    def simulation_cost(self) -> dict:
        """The recordings the model learned from, and their simulation time."""
        used = self._learned_from()
        names = " + ".join(f"{field.path.name} ({field.grid.size} PyBullet executions)" for field in used)
        return {"source": f"the recording{'s' if len(used) > 1 else ''} {names}",
                "simulation_time_s": round(sum(field.simulation_time_s for field in used), 1)}

    def close(self):
        self.cell.close()
        self.picture.close()
