"""`tasktune bench judges`: does the observable judge (what a real cell senses) decide as the truth judge
(PyBullet's ground truth) does? Random executions on the boundary of success: horizontal offsets of up to
3 mm around the programmed parameters and vision errors of up to 2 mm, so both outcomes are common."""

from __future__ import annotations

import numpy as np

from ..optim.progress import track
from ..spec.loader import load_task
from ..task.execution import Executor
from .intervals import rate_cell

OFFSET, VISION = 0.003, 0.002  # m


def boundary_executions(task, count: int, seed: int):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        params = {k: float(v + rng.uniform(-OFFSET, OFFSET)) for k, v in task.space.defaults.items()
                  if not k.endswith(".z")}
        yield params, tuple(rng.uniform(-VISION, VISION, 2))


def run_judge_agreement(executions: int = 500, seed: int = 0, task_name: str = "peg-in-hole",
                        progress: bool = True) -> dict:
    task = load_task(task_name)
    pairs, disagreements = [], []
    with Executor(task, judge="observable") as executor:
        for params, vision in track(boundary_executions(task, executions, seed), "executions judged twice",
                                    progress):
            result = executor.execute(params, vision)
            truth = result.truth_record()
            pairs.append((result.success, truth["success"], result.reward, truth["reward"]))
            if result.success != truth["success"]:
                disagreements.append({"params": params, "vision_error": list(vision), "observable": result.success,
                                      "truth": truth["success"], "failure": result.failure})
    observed, truth, reward, truth_reward = (np.array(c) for c in zip(*pairs))
    report = {"task": task_name, "executions": executions, "seed": seed,
              "truth_success_rate": round(float(truth.mean()), 3),
              "agreement_on_success": round(float((observed == truth).mean()), 4),
              "reward_difference_median": round(float(np.median(np.abs(reward - truth_reward))), 5),
              "reward_difference_max": round(float(np.max(np.abs(reward - truth_reward))), 5),
              "disagreements": disagreements}
    report["markdown"] = markdown(report)
    return report


def markdown(report: dict) -> str:
    n = report["executions"]
    return (f"Observable vs truth judge, {n} boundary executions of {report['task']}: success agreed in "
            f"{rate_cell(report['agreement_on_success'], n)} (truth: {rate_cell(report['truth_success_rate'], n)} "
            f"successes; Wilson 95 % intervals); |reward difference| median {report['reward_difference_median']}, "
            f"max {report['reward_difference_max']}.")
