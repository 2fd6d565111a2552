"""Diagnostic for the assembly's container insertion (issue 9): how the container hangs in the hand at
the end of its transport (`container_above`), per grasp offset from the nominal grasp, and whether the
nominal insertion then seats it. `python diagnostics/container_grasp.py [--step-mm 1] [--span-mm 6]`

It showed why the pick stage's goal ("grasped") is not enough for a square part in a square cavity
with 1 mm per side: an off-centre grasp across the pads yaws the container by 1-3 degrees, and a
50 mm square yawed by more than 2.3 degrees no longer fits a 52 mm cavity whatever the insertion offset.
The yaw when the gripper has closed is printed too: pads closing off-centre push the part round as
they meet it (4 degrees in the benchmark's run 7), and the transport turns it back by an amount that
depends on its path; hence the pick goal "aligned" asks for a pick within the fit's clearance.
"""

from __future__ import annotations

import argparse

import numpy as np

from tasktune.task.execution import Executor
from tasktune.spec.loader import load_task


class HandProbe:
    """Reads the part's pose when a skill ends (the Executor's camera hook)."""

    def __init__(self, part: str, skill: str, closed: str):
        self.part, self.skill, self.closed, self.pose, self.yaw_closed = part, skill, closed, None, None

    def attach(self, cell) -> None:
        self.cell = cell

    def detach(self, cell) -> None:
        pass

    def skill_ended(self, name: str) -> None:
        if name == self.closed:
            self.yaw_closed = np.degrees(self.cell.current_frame(self.part)[1])
        if name == self.skill:
            base, yaw = self.cell.current_frame(self.part)
            in_hand = (base[:2] - self.cell.robot.tcp_target[0][:2]) * 1000
            self.pose = (np.degrees(yaw), self.cell.tilt_deg(self.part), in_hand)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--step-mm", type=float, default=1.0)
    parser.add_argument("--span-mm", type=float, default=6.0)
    args = parser.parse_args()
    task = load_task("assembly")
    executor = Executor(task)
    offsets = np.arange(-args.span_mm, args.span_mm + 1e-9, args.step_mm) / 1000
    for name in ("container.grasp.x", "container.grasp.y"):
        print(name)
        for offset in offsets:
            params = dict(task.space.defaults)
            params[name] += offset
            probe = HandProbe("container", "container_above", "container_close")
            result = executor.execute(params, {}, camera=probe, until_action=0)
            if probe.pose is None or not result.actions[0].grasped:
                print(f"  {offset * 1000:+5.1f} mm  not held")
                continue
            yaw, tilt, in_hand = probe.pose
            print(f"  {offset * 1000:+5.1f} mm  yaw closed {probe.yaw_closed:+5.2f}, carried {yaw:+5.2f} deg  tilt {tilt:4.1f} deg  in hand "
                  f"({in_hand[0]:+.1f}, {in_hand[1]:+.1f}) mm  seated: {result.actions[0].success}")
    executor.close()


if __name__ == "__main__":
    main()
