"""Filmed executions: an animated GIF of one, and stills of the initial state and of the scene as chosen
skills end (Figures 3 and 4). `tasktune run --video/--stills` and the report both come here, so a
picture of a task needs its task file only: by default one still at the end of every action.
"""

from __future__ import annotations

from pathlib import Path

from ..cell.pybullet.camera import GifCamera, StillCamera
from ..errors import TaskTuneError
from ..spec.loader import TaskDefinition
from .execution import Executor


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
    camera = still_camera(task, after)
    with Executor(task) as executor:
        result = executor.execute(params, vision_error, camera=camera)
    camera.save(out, outcome_title(task, result), labels)
    return {"path": out, "success": bool(result.success), "failure": None if result.failure is None else str(result.failure),
            "reward": float(result.reward), "stills": len(camera.stills)}


def rehearse(task: TaskDefinition, vision_error, cell) -> list[str]:
    """`run --dry-run`: the motions one execution would command on a real cell, nothing moved."""
    with Executor(task, cell=cell) as executor:
        return executor.rehearse(executor.parameters(None), executor.localization_errors(vision_error))


def execute_filmed(task: TaskDefinition, vision_error, video: Path | None = None, stills: Path | None = None,
                   after: list[str] = (), gui: bool = False, cell="pybullet"):
    """One execution of the task's programmed parameters, watched: a GIF of it (`video`), its stills side by
    side (`stills`, after the skills `after`), in the GUI (`gui`); returns its result."""
    if video is not None and video.suffix.lower() != ".gif":
        raise TaskTuneError(f"--video: expected a .gif file, got '{video}'")
    if stills is not None and stills.suffix.lower() != ".png":
        raise TaskTuneError(f"--stills: expected a .png file, got '{stills}'")
    if after and stills is None:
        raise TaskTuneError("--after: only with --stills")
    gif = GifCamera(task.spec.camera) if video else None
    still = still_camera(task, after) if stills else None
    with Executor(task, gui=gui, cell=cell) as executor:
        result = executor.execute(vision_error=vision_error, camera=[c for c in (gif, still) if c is not None])
    if gif is not None:
        gif.save(video)
    if still is not None:
        still.save(stills, outcome_title(task, result))
    return result
