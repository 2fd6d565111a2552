"""Diagnostic: does an execution depend on what its process executed before?
`python diagnostics/execution_history.py [--before 0 2 4 6 8] [--run 10]`

It records the executions of one optimization process (the TOF hill climber by actions on the
assembly benchmark's scenario `--run`) in a fresh cell, then runs the processes `--before` in
another fresh cell and replays the recorded executions there, reporting the first whose reward
differs. Before every execution built its world anew, execution 51 of run 10 differed by 2.6e-7 in
reward after runs 0 2 4 6 8 (~900 executions), and the run then went another way. Now: "every
execution is the same" (about 9 minutes on one core).
"""

from __future__ import annotations

import argparse

from tasktune.optim.evaluators import SerialEvaluator
from tasktune.optim.plan import parse_entry, plan
from tasktune.optim.session import optimize
from tasktune.spec.loader import load_task
from tasktune.spec.scenario import Scenario, scenarios


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", type=int, default=10)
    parser.add_argument("--before", type=int, nargs="*", default=[0, 2, 4, 6, 8])
    parser.add_argument("--budget", type=int, default=200)
    args = parser.parse_args()
    task = load_task("assembly")
    cases = [s.as_dict() for s in scenarios(task, 20, 2024)]
    names = [a.name for a in task.spec.actions]

    def optimize(evaluator, run: int):
        spec = plan(task, "assembly", parse_entry("hill-climb:actions"), cases[run], seed=run, budget=args.budget)
        return optimize(spec, task, evaluator).records

    fresh = SerialEvaluator(task)
    recorded = [(r.params, names.index(r.action), r.trial.reward) for r in optimize(fresh, args.run)]
    fresh.close()
    print(f"run {args.run} in a fresh cell: {len(recorded)} executions")
    used = SerialEvaluator(task)
    for run in args.before:
        optimize(used, run)
    errors = Scenario.from_dict(cases[args.run]).localization(task)
    for i, (params, action, reward) in enumerate(recorded, start=1):
        again = used.executor.execute(params, errors, until_action=action).actions[action].reward
        if again != reward:
            print(f"after runs {args.before}: execution {i} (action {names[action]}) gives reward {again!r}, "
                  f"fresh {reward!r}")
            break
    else:
        print(f"after runs {args.before}: every execution is the same")
    used.close()


if __name__ == "__main__":
    main()
