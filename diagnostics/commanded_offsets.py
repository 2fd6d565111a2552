"""Diagnostic for the in-hand recordings (issue 20): does an offset commanded through the parameters feel,
at the wrist, like the same offset realised by moving the object, as the shipped recordings realise it?

A tuning run meets a programming error as a commanded parameter: the arm goes elsewhere, and its own
motion shows in the history. For random offsets of the recording `--kind` (grasp or insertion), each
executed three ways in PyBullet (the object moved, the parameter commanded, the parameter commanded 1 mm
further), the squared distance between the model's features (rl.force_envs.wrench_features, the
recording's own scales) is printed: commanded against moved at the same offset, and each way against
itself 1 mm apart. `python diagnostics/commanded_offsets.py [--kind grasp] [--offsets 25]`
"""

from __future__ import annotations

import argparse

import numpy as np

from tasktune.forces.field import ForceField
from tasktune.forces.grid import execution_of
from tasktune.rl.force_envs import HISTORY_LENGTH, wrench_features
from tasktune.rl.in_hand import shipped_recording
from tasktune.task.execution import Executor


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kind", default="grasp", choices=("grasp", "insertion"))
    parser.add_argument("--offsets", type=int, default=25)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    field = ForceField(shipped_recording("peg-in-hole", args.kind))
    task, grid = field.header.load_task(), field.grid
    executor = Executor(task, cell="pybullet")
    phase = field.phases[0]

    def features(result) -> np.ndarray:
        return wrench_features(field, {phase: result.phases[phase][0]}, {phase: result.phases[phase][1]},
                               HISTORY_LENGTH)

    def moved(offset) -> np.ndarray:
        params, vision, displacement, action = execution_of(task, grid, np.asarray(offset), field.header.action)
        return features(executor.execute(params, vision, displacement=displacement, until_action=action))

    def commanded(offset) -> np.ndarray:
        params = dict(task.space.defaults)
        for name, value in zip(grid.parameters, offset):
            params[name] += float(value)
        return features(executor.execute(params, until_action=field.header.action))

    rng = np.random.default_rng(args.seed)
    step = np.array([0.001] + [0.0] * (len(grid.parameters) - 1))
    between, commanded_1mm, moved_1mm = [], [], []
    for _ in range(args.offsets):
        offset = rng.uniform(-0.012, 0.012, len(grid.parameters)) * np.array([1.0] + [0.6] * (len(step) - 1))
        m, c = moved(offset), commanded(offset)
        between.append(((m - c) ** 2).sum())
        commanded_1mm.append(((c - commanded(offset + step)) ** 2).sum())
        moved_1mm.append(((m - moved(offset + step)) ** 2).sum())
    for label, values in (("commanded against moved, same offset", between),
                          ("commanded against commanded 1 mm along x", commanded_1mm),
                          ("moved against moved 1 mm along x", moved_1mm)):
        print(f"{args.kind}: {label}: median {np.median(values):.2f}, 75th percentile {np.percentile(values, 75):.2f}")


if __name__ == "__main__":
    main()
