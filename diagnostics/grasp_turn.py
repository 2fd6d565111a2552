"""Diagnostic for flat-sided parts (issues 9 and 21): how a part hangs in the hand per pick offset, along
and across the pads, at the end of its transport, and what the judge makes of the pick.
`python diagnostics/grasp_turn.py [--task assembly] [--action 0] [--step-mm 2] [--span-mm 8]`

It showed why a flat part's pick goal is "aligned", and why only across the pads. Pads that close
off-centre across a flat part push it round as they meet it (the assembly's container: 1, 2.5 and 4
degrees at 2, 4 and 8 mm; the square peg of examples/square-peg.yaml: 0.8 to 2 degrees), and a 50 mm
square turned by more than 2.3 degrees no longer fits a 52 mm cavity whatever the insertion offset.
Along the pads an offset turns neither part (0.0 degrees at up to 8 mm, at the first hold and at the
end of the transport): it is an in-hand offset, which the place stage corrects.
"""

from __future__ import annotations

import argparse

import numpy as np

from tasktune.spec.loader import action_stages, load_task
from tasktune.spec.schema import GripperSpec, TactileSpec
from tasktune.task.execution import Executor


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


def skill_names(action) -> tuple[str, str]:
    """The action's gripper close and the skill before its insertion (the end of the transport)."""
    skills = list(action.skills)
    close = next(s for s in skills if isinstance(s, GripperSpec) and s.command == "close")
    insert = next(i for i, s in enumerate(skills) if isinstance(s, TactileSpec))
    return close.name, skills[insert - 1].name


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="assembly", help="A built-in task or a task file.")
    parser.add_argument("--action", type=int, default=0, help="Which action's pick (0: the first).")
    parser.add_argument("--step-mm", type=float, default=2.0)
    parser.add_argument("--span-mm", type=float, default=8.0)
    args = parser.parse_args()
    task = load_task(args.task)
    action = task.spec.actions[args.action]
    closed, carried = skill_names(action)
    pick = action_stages(task.spec, args.action)[0].parameters
    horizontal = [n for n in pick if n.endswith(".x") or n.endswith(".y")]
    offsets = np.arange(-args.span_mm, args.span_mm + 1e-9, args.step_mm) / 1000
    with Executor(task) as executor:
        for name in horizontal:
            print(f"{name} (pads along world x, closing along y)")
            for offset in offsets:
                params = dict(task.space.defaults)
                params[name] += offset
                probe = HandProbe(action.object, carried, closed)
                result = executor.execute(params, {}, camera=probe, until_action=args.action)
                outcome = result.actions[args.action]
                if probe.pose is None or not outcome.grasped:
                    print(f"  {offset * 1000:+5.1f} mm  not held")
                    continue
                yaw, tilt, in_hand = probe.pose
                print(f"  {offset * 1000:+5.1f} mm  yaw closed {probe.yaw_closed:+5.2f}, carried {yaw:+5.2f} deg  "
                      f"tilt {tilt:4.1f} deg  in hand ({in_hand[0]:+.1f}, {in_hand[1]:+.1f}) mm  "
                      f"aligned: {outcome.aligned}  seated with the nominal place: {outcome.success}")


if __name__ == "__main__":
    main()
