"""TOF skills as py_trees behaviours: MoveTo, GripperOperation, TactileMovement.

Each skill is configured in `__init__` from its spec, binds its execution's blackboard key once in
`setup`, starts a motion of the cell (cell/protocol.py) in `initialise`, advances it one control
period per `update`, and records its force history in `terminate`. The skills plan (targets, paths,
limits) and decide (success, failure and its reason); the cell moves. Every execution writes its
context to the key, so the same tree serves execution after execution.
"""

from __future__ import annotations

import numpy as np
import py_trees
from py_trees.common import Access, Status
from scipy.spatial.transform import Rotation

from ..cell.protocol import Ended, Event, Path, Probe, Spiral
from ..spec.geometry import MIN_OBJECT_WIDTH, OPENING, in_frame
from ..spec.schema import GripperSpec, MoveToSpec, SearchSpec, TactileSpec

TOOL_DOWN = Rotation.from_euler("x", np.pi)  # the gripper pointing down, fingers closing along world y
CONTEXT = "context"  # the blackboard key (in the executor's namespace) holding the execution's context


class Skill(py_trees.behaviour.Behaviour):
    def __init__(self, name: str, spec, namespace: str):
        super().__init__(name)
        self.spec = spec
        self.board = self.attach_blackboard_client(name=name, namespace=namespace)
        self.board.register_key(CONTEXT, access=Access.READ)
        self.motion = None

    @property
    def ctx(self):
        return self.board.get(CONTEXT)

    @property
    def cell(self):
        return self.ctx.cell

    def initialise(self) -> None:
        self.ctx.recorder.begin(self.name)
        self.motion = self.start()

    def update(self) -> Status:
        event = self.motion.tick()
        if event is None:
            return Status.RUNNING
        for description in event.collisions:
            self.ctx.note_collision(description)
        if event.kind == "no_ik":
            return self.failed(f"no inverse-kinematics solution for the TCP at {np.round(event.position, 3).tolist()}")
        return self.finish(event)

    def terminate(self, new_status: Status) -> None:
        if self.board.exists(CONTEXT) and new_status in (Status.SUCCESS, Status.FAILURE):
            self.ctx.recorder.end()
            self.ctx.skill_ended(self.name)

    def failed(self, reason: str) -> Status:
        self.ctx.fail(self.name, reason)
        return Status.FAILURE

    def start(self):  # pragma: no cover - every skill overrides it
        raise NotImplementedError

    def finish(self, event: Event) -> Status:  # pragma: no cover - every skill overrides it
        raise NotImplementedError


class MoveTo(Skill):
    """Move the TCP to a frame + offset along a collision-free path (up, across at safe height, down)."""

    spec: MoveToSpec

    def __init__(self, name: str, spec: MoveToSpec, namespace: str, grasp_approach: bool = False):
        super().__init__(name, spec, namespace)
        self.grasp_approach = grasp_approach  # the gripper closes after it: its target is the grasp

    def start(self):
        ctx, spec = self.ctx, self.spec
        frame, yaw = ctx.detected_frame(spec.frame)
        target = in_frame(frame, yaw, [ctx.value(v) for v in spec.offset])
        rotation = [ctx.value(v) for v in spec.rotation]
        goal = Rotation.from_euler("z", yaw) * Rotation.from_euler("xyz", rotation) * TOOL_DOWN
        waypoints, speeds = self._path(self.cell.commanded_tcp()[0], target)
        if ctx.action is not None and ctx.holding is None and self.grasp_approach:
            ctx.action.grasp_target = target
            across = goal.apply([0.0, 1.0, 0.0])[:2]  # the fingers close along the tool's y
            ctx.action.grasp_across = across / np.linalg.norm(across)
            if ctx.action_object is not None:
                ctx.action.grasp_height = float(target[2] - ctx.detected_frame(ctx.action_object)[0][2])
        path = Path(tuple(waypoints), tuple(speeds), spec.max_acceleration, tuple(goal.as_quat()),
                    guard_force=spec.max_force, tolerance=spec.tolerance, reaim=spec.reaim)
        return self.cell.move(path, ctx.holding)

    def _path(self, start: np.ndarray, target: np.ndarray) -> tuple[list[np.ndarray], list[float]]:
        spec = self.spec
        above = target + [0.0, 0.0, spec.approach]
        points, speeds = [start], []
        if np.linalg.norm(start[:2] - target[:2]) > 0.02:
            via = max(spec.via_height or self.cell.spec.safe_height, above[2])
            for p in (np.array([start[0], start[1], via]), np.array([above[0], above[1], via])):
                if np.linalg.norm(p - points[-1]) > 1e-4:
                    points.append(p)
                    speeds.append(spec.speed)
        if spec.approach > 0 and np.linalg.norm(above - points[-1]) > 1e-4 and points[-1][2] > above[2]:
            points.append(above)
            speeds.append(spec.speed)
        points.append(target)
        speeds.append(spec.approach_speed if spec.approach > 0 else spec.speed)
        return points, speeds

    def finish(self, event: Event) -> Status:
        if event.kind == "guard":
            self.ctx.note_collision(f"wrist force {event.value:.0f} N")
            return self.failed(f"collision: wrist force {event.value:.1f} N > {self.spec.max_force:g} N")
        if event.kind == "unreachable":
            return self.failed(f"target unreachable: TCP {1000 * event.value:.1f} mm from it")
        return Status.SUCCESS


class GripperOperation(Skill):
    """Open or close the fingers with a force; closing on nothing fails when an object is expected."""

    spec: GripperSpec

    def start(self):
        spec = self.spec
        width = spec.width if spec.width is not None else (0.0 if spec.command == "close" else OPENING)
        motion = self.cell.gripper(width, spec.force, spec.timeout)
        if spec.command == "open":
            self.ctx.holding = None
        return motion

    def finish(self, event: Event) -> Status:
        spec, ctx = self.spec, self.ctx
        if spec.command == "open":
            return Status.SUCCESS
        held = ctx.action_object
        if held is not None and self.cell.holds(held):
            ctx.holding = held
        if spec.expect_object and event.value < MIN_OBJECT_WIDTH:
            return self.failed("gripper closed on nothing")
        return Status.SUCCESS


class TactileMovement(Skill):
    """Move at constant speed until the wrist force reaches a limit (the expected way to end)."""

    spec: TactileSpec

    def start(self):
        spec = self.spec
        direction = np.asarray(spec.direction, dtype=float)
        norm = np.linalg.norm(direction)
        direction = direction / norm if norm > 0 else direction
        return self.cell.probe(Probe(direction, spec.speed, np.asarray(spec.rotation_speed, dtype=float),
                                     spec.max_distance, spec.force_limit, spec.axis_limits))

    def finish(self, event: Event) -> Status:
        if event.kind == "no_contact":
            return self.failed(f"no contact within {self.spec.max_distance:g} m")
        check = self.spec.depth_check
        if check is not None and self.ctx.action is not None:
            self.ctx.action.stopped_at = np.asarray(event.position, dtype=float).copy()
        if check is not None:
            height, what = height_above(self.ctx, check.frame, check.of, event.position)
            if height > check.max_height:
                return self.failed(
                    f"jammed: {what}stopped {100 * height:.1f} cm above {check.frame}, "
                    f"expected at most {100 * check.max_height:.1f} cm"
                )
        return Status.SUCCESS


def height_above(ctx, frame_name: str, of: str, position: np.ndarray) -> tuple[float, str]:
    """How high the TCP (or, `of` "part", the held part's base, reckoned from the grasp height) is above a
    detected frame, and what was measured ("" or "part ")."""
    frame, _ = ctx.detected_frame(frame_name)
    height = float(position[2] - frame[2])
    grasp_height = ctx.action.grasp_height if ctx.action is not None else None
    if of == "part" and grasp_height is not None:
        return height - grasp_height, "part "
    return height, ""


class Search(Skill):
    """A force-guided spiral after a jammed insertion (schema.SearchSpec); nothing to do when the part is
    already as low as `max_height` above `frame`."""

    spec: SearchSpec

    def start(self):
        ctx, spec = self.ctx, self.spec
        here = self.cell.commanded_tcp()[0]
        if spec.frame is not None and height_above(ctx, spec.frame, spec.of, here)[0] <= spec.max_height:
            return Ended(Event("found", 0.0, position=here))
        axis = np.asarray(spec.axis, dtype=float)
        values = [ctx.value(v) for v in (spec.pitch, spec.max_radius, spec.speed, spec.force, spec.found_depth)]
        return self.cell.search(Spiral(axis / np.linalg.norm(axis), *values, spec.time_limit, spec.force_limit))

    def finish(self, event: Event) -> Status:
        spec = self.spec
        if event.kind == "guard":
            return self.failed(f"wrist force {event.value:.1f} N > {spec.force_limit:g} N while searching")
        if event.kind == "gave_up":
            return self.failed(f"not found: gave up at a radius of {1000 * event.value:.1f} mm")
        if self.ctx.action is not None and event.position is not None:
            self.ctx.action.stopped_at = np.asarray(event.position, dtype=float).copy()
        return Status.SUCCESS


SKILLS = {"move_to": MoveTo, "gripper": GripperOperation, "tactile": TactileMovement, "search": Search}
