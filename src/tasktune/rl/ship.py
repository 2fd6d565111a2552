"""Ship a trained model: the run's best model made small for inference, with what the report and
`tasktune bench rl` read (config, evaluations, training summary, the logs' CSVs, learning.png).

A TD3 checkpoint is mostly what only further training needs: two critics, two target networks and
Adam's moments. The shipped zip keeps SB3's format (`TD3.load` reads it, RL Zoo too), with the actor
as trained, its target equal to it, the critics zeroed and the optimizers' moments dropped, then
deflated: the zeros cost nothing. Predictions are checked to be identical before anything is kept.
Training resumes from the run's own checkpoints, never from a shipped model.
"""

from __future__ import annotations

import io
import shutil
import zipfile
from pathlib import Path

import numpy as np

from ..errors import TaskTuneError
from .plot import plot_training
from .evaluate import load_config, model_path

KEPT = ("config.yaml", "evaluations.npz", "evaluation_times.json", "training_summary.json", "sessions.json",
        "data.json")
CHECK_OBSERVATIONS = 256


def _torch_bytes(value) -> bytes:
    import torch

    buffer = io.BytesIO()
    torch.save(value, buffer)
    return buffer.getvalue()


def slim_policy(state: dict) -> dict:
    """The actor kept, its target set equal to it, every critic weight zero."""
    import torch

    out = {}
    for key, tensor in state.items():
        if key.startswith("actor_target."):
            out[key] = state["actor." + key[len("actor_target."):]].clone()
        elif key.startswith(("critic.", "critic_target.")):
            out[key] = torch.zeros_like(tensor)
        else:
            out[key] = tensor
    return out


def slim_zip(source: Path, dest: Path) -> None:
    import torch

    entries = {}
    with zipfile.ZipFile(source) as archive:
        for name in archive.namelist():
            payload = archive.read(name)
            if name == "policy.pth":
                payload = _torch_bytes(slim_policy(torch.load(io.BytesIO(payload), map_location="cpu")))
            elif name.endswith(".optimizer.pth"):
                optimizer = torch.load(io.BytesIO(payload), map_location="cpu")
                payload = _torch_bytes({**optimizer, "state": {}})
            entries[name] = payload
    dest.parent.mkdir(parents=True, exist_ok=True)
    partial = dest.with_suffix(".partial")
    with zipfile.ZipFile(partial, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=9) as archive:
        for name, payload in entries.items():
            archive.writestr(name, payload)
    partial.replace(dest)


def _same_predictions(a: Path, b: Path, space, seed: int = 0) -> bool:
    from stable_baselines3 import TD3

    space.seed(seed)
    observations = np.stack([space.sample() for _ in range(CHECK_OBSERVATIONS)])
    first, second = TD3.load(a, device="cpu"), TD3.load(b, device="cpu")
    return np.array_equal(first.predict(observations, deterministic=True)[0],
                          second.predict(observations, deterministic=True)[0])


def ship(run_dir: Path, dest: Path) -> dict:
    """Copy a training run into `dest` (models/NAME), its model slimmed; returns the sizes."""
    import gymnasium as gym

    run_dir, dest = Path(run_dir), Path(dest)
    config = load_config(run_dir)
    source = model_path(run_dir)
    dest.mkdir(parents=True, exist_ok=True)
    scratch = dest / "best_model.slim.zip"
    slim_zip(source, scratch)
    env = gym.make(config.env_id, **config.env_kwargs)
    try:
        identical = _same_predictions(source, scratch, env.observation_space)
    finally:
        env.close()
    if not identical:
        scratch.unlink()
        raise TaskTuneError(f"{source}: the slimmed model predicts differently; nothing shipped")
    before = source.stat().st_size
    if run_dir.resolve() != dest.resolve():
        for name in KEPT:
            if (run_dir / name).is_file():
                shutil.copyfile(run_dir / name, dest / name)
        for csv in sorted((run_dir / "logs").glob("*/progress.csv")):
            (dest / "logs" / csv.parent.name).mkdir(parents=True, exist_ok=True)
            shutil.copyfile(csv, dest / "logs" / csv.parent.name / "progress.csv")
    scratch.replace(dest / "best_model.zip")
    plot_training(dest, dest / "learning.png")
    return {"model": str(dest / "best_model.zip"), "from": str(source), "bytes_before": before,
            "bytes": (dest / "best_model.zip").stat().st_size}
