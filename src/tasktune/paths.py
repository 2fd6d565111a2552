"""Where artefacts live, relative to the directory commands run in (the repository's root): one place for
every default path the commands, benchmarks and the report read and write."""

from __future__ import annotations

from pathlib import Path

RESULTS = Path("benchmarks/results")
MODELS = Path("models")
RUNS = Path("runs")
RECORDINGS = Path("recordings")  # recordings a user makes (the shipped ones are package data)
SHIPPED_RECORDINGS = Path("src/tasktune/recordings")
REPORT = Path("report")

RL_JSON = RESULTS / "rl.json"
OPTIMIZERS = RESULTS / "optimizers"
SIM_JSON = RESULTS / "sim.json"
SOAK_JSON = RESULTS / "soak.json"
ZOO = RESULTS / "rl_zoo"
ZOO_SAC = RESULTS / "rl_zoo-sac"  # RL Zoo's SAC from its generated file
ZOO_RAW_EQ6 = RESULTS / "rl_zoo-raw-eq6"  # the ablation of the reward offset
ABLATIONS = RESULTS / "ablations"  # the models' other ablations (bench ablations)
DIFFICULTY_JSON = RESULTS / "difficulty.json"  # what makes each assembly insertion hard (bench difficulty)
SEEDS = RESULTS / "seeds"  # the models' trainings over seeds (bench seeds)
RECORDINGS_JSON = RESULTS / "recordings.json"
SCALING_JSON = RESULTS / "scaling.json"


def run_dir(task: str, label: str, seed: int) -> Path:
    """An optimization's default directory: runs/<task>-<optimizer>-s<seed>."""
    return RUNS / f"{task}-{label}-s{seed}"


def training_dir(model: str, seed: int) -> Path:
    """A training's default directory: runs/train/<model>-s<seed>."""
    return RUNS / "train" / f"{model}-s{seed}"


def recording_file(task: str, kind: str) -> Path:
    """A recording's default file: recordings/<task>-<kind>.h5."""
    return RECORDINGS / f"{task}-{kind}.h5"
