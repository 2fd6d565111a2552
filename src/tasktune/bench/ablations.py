"""`tasktune bench ablations`: what each design choice of a model buys, as artefacts. Every ablation
trains the model with one hyperparameter changed, beside a control trained with the shipped ones, with
the same seeds, steps and code; both are judged by their evaluations during training (fresh seeded
episodes with vision errors, as `tasktune train` evaluates every model). A reduced budget is enough
where it shows the effect, and the report says which budget it used.

Trainings resume from their checkpoints (trainings.py). Only what the report needs ships: each training's config.yaml,
evaluations.npz and training_summary.json (checkpoints, models and logs stay local).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import TaskTuneError
from ..paths import ABLATIONS as OUT
from ..rl.hyperparams import load_hyperparameters
from .trainings import Training, curve, finished, plot_curves, train_missing


@dataclass(frozen=True)
class Ablation:
    name: str
    model: str
    env_kwargs: dict[str, Any]  # merged into the shipped env_kwargs
    question: str

    def overrides(self) -> dict[str, Any]:
        return {"env_kwargs": {**load_hyperparameters(self.model).env_kwargs, **self.env_kwargs}}


ABLATIONS = {a.name: a for a in (
    Ablation("container-memory", "assembly-container-insertion", {"memory": 0},
             "the container model without its memory of the previous execution's forces"),
    Ablation("container-success-level", "assembly-container-insertion", {"success_level": None},
             "the container model with every recorded success counted (no success_level: 0.75 of the "
             "recording's success region)"),
    Ablation("forces-joint-recording", "peg-in-hole-forces", {"source": "joint"},
             "Peg-in-hole forces on the joint 4-axis recording (the paper's) instead of the in-hand recordings"),
    Ablation("forces-composed-recording", "peg-in-hole-forces", {"source": "composed"},
             "Peg-in-hole forces on the grasp and insertion recordings composed through the in-hand offset (the "
             "insertion recorded with the peg held centred only) instead of the in-hand recordings"),
    Ablation("forces-memory", "peg-in-hole-forces", {"memory": 1},
             "Peg-in-hole forces observing the previous execution too (its parameters and forces), as the assembly "
             "models do"),
    Ablation("generalist-memory", "generic-insertion-forces", {"memory": 1, "distance_unit": 0.01},
             "the generalist with the assembly models' settings: the previous execution also observed, eq. (7)'s "
             "distances in centimetres"),
    Ablation("position-reward-offset", "position", {"reward_offset": 0.0},
             "the Position model on the paper's raw eq. (6), without the reward offset of -1 that makes every "
             "step before success cost"),
)}
CONTROL = "shipped"  # the variant trained with the shipped hyperparameters


def training_dir(out: Path, model: str, variant: str, seed: int) -> Path:
    return out / model / f"{variant}-s{seed}"


def run_ablations(names: tuple[str, ...] = tuple(ABLATIONS), steps: int = 30_000, seeds: tuple[int, ...] = (0,),
                  workers: int = 2, out: Path = OUT, progress: bool = True) -> dict[str, Any]:
    unknown = [n for n in names if n not in ABLATIONS]
    if unknown:
        raise TaskTuneError(f"--only: unknown ablation '{unknown[0]}' (known: {', '.join(ABLATIONS)})")
    chosen = [ABLATIONS[n] for n in names]
    jobs = {}  # (model, variant, seed) -> overrides; a model's control is trained once for all its ablations
    for a in chosen:
        for seed in seeds:
            jobs.setdefault((a.model, CONTROL, seed), None)
            jobs[(a.model, a.name, seed)] = a.overrides()
    train_missing([Training(model, training_dir(out, model, variant, seed), steps, seed, o)
                   for (model, variant, seed), o in jobs.items()], workers, progress)
    # the report keeps every ablation already finished here at these steps and seeds: --only adds to it
    shown = [a for a in ABLATIONS.values() if a in chosen or all(
        finished(training_dir(out, a.model, variant, s), steps) for variant in (CONTROL, a.name) for s in seeds)]
    report = summarize(shown, steps, seeds, out)
    report["markdown"] = markdown(report)
    (out / "ablations.json").write_text(json.dumps(report, indent=2))
    plot(report, out / "ablations.png")
    return report


def summarize(chosen: list[Ablation], steps: int, seeds: tuple[int, ...], out: Path) -> dict[str, Any]:
    rows = []
    for a in chosen:
        row = {"ablation": a.name, "model": a.model, "question": a.question, "changed": a.env_kwargs,
               "steps": steps, "seeds": list(seeds)}
        for variant, key in ((CONTROL, "control"), (a.name, "ablated")):
            curves = [curve(training_dir(out, a.model, variant, s), steps) for s in seeds]
            row[key] = {"timesteps": curves[0][0], "success": [c[1] for c in curves],
                        "final": [c[1][-1] for c in curves], "best": [max(c[1]) for c in curves]}
        rows.append(row)
    return {"steps": steps, "seeds": list(seeds), "rows": rows}


def _spread(values: list[float]) -> str:
    median = 100 * float(np.median(values))
    if len(values) == 1:
        return f"{median:.0f} %"
    return f"{median:.0f} % [{100 * min(values):.0f}, {100 * max(values):.0f}]"


def markdown(report: dict[str, Any]) -> str:
    seeds = report["seeds"]
    over = f"median and range over seeds {', '.join(map(str, seeds))}" if len(seeds) > 1 else f"seed {seeds[0]}"
    lines = [f"| ablation | model | changed | success at the last evaluation: shipped / ablated | best evaluation: "
             f"shipped / ablated |", "|---|---|---|---|---|"]
    for r in report["rows"]:
        changed = ", ".join(f"{k}: {v}" for k, v in r["changed"].items())
        lines.append(f"| {r['ablation']} | {r['model']} | {changed} | {_spread(r['control']['final'])} / "
                     f"{_spread(r['ablated']['final'])} | {_spread(r['control']['best'])} / "
                     f"{_spread(r['ablated']['best'])} |")
    lines.append("")
    lines.append(f"Each training ran {report['steps']:,} learning steps ({over}), the shipped hyperparameters "
                 "(control) beside one changed (ablated); success on fresh seeded episodes of the model's own "
                 "environment (vision errors where it trains with them), evaluated during training as `tasktune "
                 "train` evaluates every model.")
    return "\n".join(lines)


def plot(report: dict[str, Any], path: Path) -> None:
    """Each ablation's learning curve beside its control's (the median over seeds, their range shaded)."""
    plot_curves([(r["ablation"], [(label, r[key]["timesteps"], r[key]["success"])
                                  for key, label in (("control", "shipped"), ("ablated", "ablated"))])
                 for r in report["rows"]], path)
