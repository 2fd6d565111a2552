"""Diagnostic for the transfer to franka-sim (issue 19): where the peg sits in the hand, in PyBullet and in
franka-sim, when the fingers have closed and when it hangs above the hole before the insertion.
`python diagnostics/in_hand_offset.py [--runs 3] [--cells pybullet franka-sim]`; with `--transfer DIR
--scenarios 0,4`, the parameters `tasktune bench transfer` found for those scenarios (DIR/params-N.json,
or params-centred-N.json with `--variant -centred`), each executed once on its vision error.

An insertion offset tuned in one cell corrects that cell's in-hand offset; the other cell's differs by
the difference printed here, and with 2 mm of clearance a difference beyond about a millimetre puts an
answer that was off-centre in the first cell on the second cell's rim. The peg's base is read from each
simulator's ground truth, the TCP from the cell (franky's measured pose in franka-sim), at the end of the
task file's skills `close` and `move_above_hole`; offsets are world x / y in mm (the hand keeps its yaw).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from tasktune.spec.loader import load_task
from tasktune.spec.scenario import scenarios
from tasktune.task.execution import Executor

SKILLS = ("close", "move_above_hole")


class InHand:
    """Reads the peg's base against the TCP when a skill ends (the Executor's camera hook)."""

    def __init__(self, cell):
        self.cell, self.offsets, self.tilts = cell, {}, {}

    def attach(self, cell) -> None:
        pass

    def detach(self, cell) -> None:
        pass

    def skill_ended(self, name: str) -> None:
        if name in SKILLS:
            base, _ = self.cell.truth.current_frame("peg")
            self.offsets[name] = (np.asarray(base[:2]) - self.cell.tcp()[0][:2]) * 1000
            self.tilts[name] = self.cell.truth.tilt_deg("peg")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--cells", nargs="+", default=["pybullet", "franka-sim"])
    parser.add_argument("--transfer", help="a `bench transfer` directory: execute its found parameters")
    parser.add_argument("--scenarios", default="0", help="with --transfer: scenario numbers, comma-separated")
    parser.add_argument("--variant", default="", help="with --transfer: '-centred' for those found with margins")
    args = parser.parse_args()
    task = load_task("peg-in-hole")
    if args.transfer:
        return transferred(task, args)
    medians = {}
    for name in args.cells:
        with Executor(task, cell=name) as executor:
            runs = []
            for _ in range(args.runs):
                result, probe = probed(executor, None, (0.0, 0.0))
                runs.append([probe.offsets[s] for s in SKILLS])
                print(f"{name}: success {result.success}; {described(probe)}")
            medians[name] = np.median(np.array(runs), axis=0)
    if len(medians) == 2:
        (a, first), (b, second) = medians.items()
        for k, skill in enumerate(SKILLS):
            d = second[k] - first[k]
            print(f"{skill}: {b} minus {a} (medians) ({d[0]:+.2f}, {d[1]:+.2f}) mm, {np.linalg.norm(d):.2f} mm")


def transferred(task, args) -> None:
    """Each scenario's found parameters, executed once in each cell: where the peg sat in the hand."""
    from tasktune.bench.transfer import SCENARIO_SEED

    cases = scenarios(task, 10, SCENARIO_SEED)
    for name in args.cells:
        with Executor(task, cell=name) as executor:
            for i in (int(n) for n in args.scenarios.split(",")):
                params = json.loads((Path(args.transfer) / f"params{args.variant}-{i}.json").read_text())
                result, probe = probed(executor, params, cases[i].localization(task))
                print(f"{name}, scenario {i}: success {result.success} ({result.failure or 'no failure'}); "
                      f"{described(probe)}")


def probed(executor, params, vision):
    """One execution with the probe watching its skills' ends: its result and the probe."""
    cell = executor.cell
    if not hasattr(cell, "watch"):  # the Franka cell films nothing: the hook only needs skill ends
        cell.watch = cell.unwatch = lambda camera: None
    probe = InHand(cell)
    return executor.execute(params, vision, camera=probe), probe


def described(probe: InHand) -> str:
    return ", ".join(f"{s} ({probe.offsets[s][0]:+.2f}, {probe.offsets[s][1]:+.2f}) mm, tilted {probe.tilts[s]:.2f} deg"
                     for s in SKILLS)


if __name__ == "__main__":
    main()
