"""Stills of one execution: the initial state and the scene as chosen skills end (Figures 3 and 4).

`tasktune run --stills` and the report both come here, so a picture of a task needs its task file
only: by default one still at the end of every action.
"""

from __future__ import annotations

from .errors import TaskTuneError
from .sim.camera import StillCamera
from .spec.loader import TaskDefinition


def still_moments(task: TaskDefinition, after: list[str]) -> list[str]:
    """The skills after which a still is taken: `after` checked against the task, else each action's last."""
    names = [name for action in task.spec.actions for name in action.skill_names()]
    for skill in after:
        if skill not in names:
            raise TaskTuneError(f"--after: unknown skill '{skill}' in task '{task.name}' (skills: {', '.join(names)})")
    return list(after) or [action.skill_names()[-1] for action in task.spec.actions]


def still_camera(task: TaskDefinition, after: list[str] = ()) -> StillCamera:
    return StillCamera(task.spec.camera, after=still_moments(task, list(after)))


def outcome_title(task: TaskDefinition, result) -> str:
    return f"{task.name}: " + ("success" if result.success else f"failed ({result.failure or 'not a success'})")


def film_stills(task: TaskDefinition, out, after: list[str] = (), labels: list[str] | None = None,
                vision_error=(0.0, 0.0), params=None) -> dict:
    """Execute once, filmed by the task's camera, and save the stills side by side in one PNG."""
    from .execution import Executor

    camera = still_camera(task, after)
    with Executor(task) as executor:
        result = executor.execute(params, vision_error, camera=camera)
    camera.save(out, outcome_title(task, result), labels)
    return {"path": out, "success": bool(result.success), "failure": result.failure,
            "reward": float(result.reward), "stills": len(camera.stills)}
