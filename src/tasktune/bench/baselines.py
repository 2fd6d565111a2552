"""`tasktune bench baselines`: every shipped model's environment under policies that learned nothing
(the zero action, uniform random actions) beside the model itself, on the same seeded episodes, so that
a model's success rate reads against what its environment gives away."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym

from ..optim.progress import progress_bar
from ..paths import MODELS, RESULTS
from ..rl.baselines import BASELINES
from ..rl.evaluate import evaluate_agent, load_config, load_run
from .intervals import percent

MODEL_NAMES = ("position", "generic-position", "grasp-forces", "insertion-forces", "peg-in-hole-forces",
               "assembly-container-insertion", "assembly-hexagon-insertion", "assembly-lid-insertion")
SEED = 12345  # the models' own evaluation seed (rl.evaluate)


def policies_on(run_dir: Path, episodes: int, vision_error: bool) -> dict:
    """The model and each baseline on `episodes` fictitious episodes of the model's environment."""
    config = load_config(run_dir)
    kwargs = dict(config.env_kwargs) | {"vision_error": vision_error}
    probe = gym.make(config.env_id, **kwargs)
    observation_space, action_space = probe.observation_space, probe.action_space
    probe.close()
    agents = {"model": load_run(run_dir)[0]} | {name: make(observation_space, action_space, SEED)
                                                for name, make in BASELINES.items()}
    return {name: evaluate_agent(agent, config.env_id, kwargs, config.max_steps, episodes, SEED, where=str(run_dir))
            for name, agent in agents.items()}


def run_baselines(episodes: int = 200, models: tuple[str, ...] = MODEL_NAMES, root: Path = MODELS,
                  out: Path = RESULTS / "baselines.json", progress: bool = True) -> dict:
    rows = []
    with progress_bar("{task.description}", progress) as bar:
        job = bar.add_task("models x vision error", total=2 * len(models))
        for name in models:
            for vision in (False, True):
                results = policies_on(root / name, episodes, vision)
                rows.append({"model": name, "env_id": results["model"]["env_id"], "vision_error": vision,
                             **{f"{policy}_success_rate": r["success_rate"] for policy, r in results.items()},
                             **{f"{policy}_required_steps_median": r["required_steps_median"]
                                for policy, r in results.items()}})
                bar.advance(job)
    report = {"episodes": episodes, "seed": SEED, "rows": rows}
    report["markdown"] = markdown(report)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=2))
    return report


def _cell(rate: float, steps: float | None) -> str:
    """'42 % (4)'; one episode in 200 is '0.5 %', not '0 %'."""
    return percent(rate) + ("" if steps is None else f" ({steps:g})")


def markdown(report: dict) -> str:
    lines = [f"Each model's fictitious environment, {report['episodes']} seeded episodes per policy (the same "
             "episodes for each): success rate (median required steps of the successful episodes).", "",
             "| model | vision error | trained model | zero action | random actions |", "|---|---|---|---|---|"]
    for r in report["rows"]:
        lines.append(f"| {r['model']} | {'yes' if r['vision_error'] else 'no'} | "
                     f"{_cell(r['model_success_rate'], r['model_required_steps_median'])} | "
                     f"{_cell(r['zero_success_rate'], r['zero_required_steps_median'])} | "
                     f"{_cell(r['random_success_rate'], r['random_required_steps_median'])} |")
    return "\n".join(lines)
