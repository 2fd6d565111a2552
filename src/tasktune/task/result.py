"""The typed record of one task execution."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..judge.criteria import ActionOutcome
from ..judge.rewards import Distances
from ..judge.state import Failure


@dataclass
class ExecutionResult:
    """What happened in one execution. Top-level flags aggregate the actions (all / any)."""

    params: dict[str, float]
    vision_error: tuple[float, float]  # the task's vision object's
    vision_errors: dict[str, list[float]]  # every object's localization error
    actions: list[ActionOutcome]
    failure: Failure | None
    object_poses: dict[str, dict[str, list[float]]]
    forces: dict[str, np.ndarray]  # skill name -> (n, 6) wrist wrench samples
    force_sample_rate: float
    phases: dict[str, tuple[np.ndarray, float]]  # force phase -> (resampled wrench history, duration s)
    sim_steps: int
    sim_time_s: float
    wall_time_s: float
    robot_time_s: float = 0.0  # seconds of motion on the cell's clock, from the first move to the last
    judge: str = "truth"  # which judge decided: the simulator's truth, or what the cell senses
    truth_actions: list[ActionOutcome] | None = None  # beside an observable judge on a simulator: the truth's

    @property
    def grasped(self) -> bool:
        return all(a.grasped for a in self.actions)

    @property
    def aligned(self) -> bool:
        return all(a.aligned for a in self.actions)

    @property
    def collided(self) -> bool:
        return any(a.collided for a in self.actions)

    @property
    def centered(self) -> bool:
        return all(a.centered for a in self.actions)

    @property
    def inserted(self) -> bool:
        return all(a.inserted for a in self.actions)

    @property
    def success(self) -> bool:
        return all(a.success for a in self.actions)

    @property
    def reward(self) -> float:
        """Mean of the action rewards (for one action, eq. 6 itself)."""
        return float(np.mean([a.reward for a in self.actions]))

    @property
    def distances(self) -> Distances:
        """Those of the first action that did not succeed, else of the last one."""
        return next((a.distances for a in self.actions if not a.success), self.actions[-1].distances)

    def summary(self) -> dict:
        """JSON-ready summary without the force histories."""
        return {
            "grasped": self.grasped,
            "collided": self.collided,
            "centered": self.centered,
            "inserted": self.inserted,
            "success": self.success,
            "reward": round(self.reward, 6),
            "failure": None if self.failure is None else str(self.failure),
            "distances": {k: round(v, 6) for k, v in self.distances.as_dict().items()},
            "params": self.params,
            "vision_error": list(self.vision_error),
            "vision_errors": self.vision_errors,
            "object_poses": self.object_poses,
            "actions": [
                {
                    "name": a.name, "grasped": a.grasped, "aligned": a.aligned, "collided": a.collided,
                    "centered": a.centered, "inserted": a.inserted, "reward": round(a.reward, 6), "collisions": a.collisions,
                }
                for a in self.actions
            ],
            "sim_steps": self.sim_steps,
            "sim_time_s": round(self.sim_time_s, 4),
            "robot_time_s": round(self.robot_time_s, 4),
            "wall_time_s": round(self.wall_time_s, 4),
            **({} if self.truth_actions is None else {"judge": self.judge, "truth": self.truth_record()}),
        }

    def truth_record(self) -> dict:
        """The truth judge's record beside an observable one: its flags, success and reward."""
        actions = self.truth_actions or []
        return {"success": all(a.success for a in actions), "grasped": all(a.grasped for a in actions),
                "inserted": all(a.inserted for a in actions), "collided": any(a.collided for a in actions),
                "reward": round(float(np.mean([a.reward for a in actions])), 6),
                "actions": [{"name": a.name, "success": a.success, "reward": round(a.reward, 6)} for a in actions]}

    def to_dict(self, include_forces: bool = False) -> dict:
        data = self.summary()
        if include_forces:
            data["force_sample_rate_hz"] = self.force_sample_rate
            data["forces"] = {k: np.round(v, 4).tolist() for k, v in self.forces.items()}
        return data
