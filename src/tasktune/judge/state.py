"""What a judge is handed: the end state of an action's object, what was observed while the action ran,
and how an execution failed."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

JUDGES = ("truth", "observable")  # a simulator's ground truth, or what a cell senses (observable.py)


@dataclass(frozen=True)
class EndState:
    """What happened to one action's object (positions in metres, one frame for all)."""

    grasped: bool  # both fingers held it clear of its support
    collided: bool
    grasp_target: np.ndarray | None  # commanded TCP where the gripper closed; None: never got there
    object_centre: np.ndarray  # the true object's centre before the action
    object_base: np.ndarray  # its base centre at the end
    tilt_deg: float = 0.0
    seat: np.ndarray | None = None  # where the base belongs (the target's floor centre); None: no target
    collisions: tuple[str, ...] = field(default_factory=tuple)
    grasp_yaw: float | None = None  # its yaw (radians) when first held clear of its support; None: not measured
    grasp_across: np.ndarray | None = None  # the horizontal unit vector the fingers closed along; None: unknown

    def shifted(self, origin: np.ndarray) -> "EndState":
        """The same state with positions measured from `origin`."""
        move = lambda p: None if p is None else np.asarray(p, dtype=float) - origin  # noqa: E731
        return replace(self, grasp_target=move(self.grasp_target), object_centre=move(self.object_centre),
                       object_base=move(self.object_base), seat=move(self.seat))



@dataclass
class ActionRecord:
    """What was observed during one action."""

    name: str
    grasp_target: np.ndarray | None = None  # the commanded TCP position where the gripper closed
    grasp_height: float | None = None  # that TCP's height above the object's detected frame
    grasped: bool = False
    grasp_yaw: float | None = None  # the object's yaw when first held clear of its support
    grasp_across: np.ndarray | None = None  # the horizontal direction the fingers close along at the grasp
    stopped_at: np.ndarray | None = None  # the TCP where a depth-checked insertion stopped
    collided: bool = False
    collisions: list[str] = field(default_factory=list)

    def note_collision(self, description: str) -> None:
        self.collided = True
        if description not in self.collisions:
            self.collisions.append(description)


class Failure(str):
    """Why an execution failed: "skill: reason", the failed skill and its reason as `.skill` and `.reason`
    (a string, so that reports, logs and recordings store it as they always did)."""

    def __new__(cls, skill: str, reason: str):
        failure = super().__new__(cls, f"{skill}: {reason}")
        failure.skill, failure.reason = skill, reason
        return failure

    def __getnewargs__(self):
        return self.skill, self.reason

    @property
    def kind(self) -> str:
        """The reason without its numbers: 'jammed', 'collision', 'target unreachable'."""
        return self.reason.split(":")[0].split(" after ")[0].split(" for ")[0].strip()[:40]

    @classmethod
    def parse(cls, text: str | None) -> "Failure | None":
        """A failure as run logs and recordings store it ("skill: reason")."""
        if not text:
            return None
        skill, _, reason = text.partition(": ")
        return cls(skill, reason)
