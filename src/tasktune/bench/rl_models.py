"""Table 2 of the paper for trained models: simulation time, learning steps and time, the
programming-error and vision-system-error goals, required steps, and success in PyBullet."""

from __future__ import annotations

import json
from pathlib import Path

from ..errors import TaskTuneError
from ..rl.evaluate import evaluate, load_config
from ..rl.ids import SIM_TWINS
from .intervals import number, percent, rate_cell

GOAL = 0.95  # success rate that counts as meeting a goal


def simulation_time(run_dir: Path) -> float:
    """Simulator time spent to build the model's training data (calibration or recordings), from
    the run's data.json; a model trained in the calibrated cell reports the calibration's."""
    path = run_dir / "data.json"
    if path.is_file():
        return float(json.loads(path.read_text()).get("simulation_time_s", 0.0))
    return 0.0


def model_indices(run_dir: Path, episodes: int = 200, sim_episodes: int = 0) -> dict:
    config = load_config(run_dir)
    summary_path = run_dir / "training_summary.json"
    if not summary_path.is_file():
        raise TaskTuneError(f"{run_dir}: no training_summary.json (the training did not finish)")
    summary = json.loads(summary_path.read_text())
    plain = evaluate(run_dir, episodes=episodes, vision_error=False)
    vision = evaluate(run_dir, episodes=episodes, vision_error=True)
    row = {
        "model": run_dir.name,
        "episodes": episodes,  # each success rate's trials, for its interval
        "simulation_time_s": simulation_time(run_dir),
        "learning_steps": summary.get("learning_steps"),
        "learning_time_s": summary.get("learning_time_s"),
        "programming_error_goal": plain["success_rate"] >= GOAL,
        "vision_error_goal": vision["success_rate"] >= GOAL,
        "success_rate": plain["success_rate"],
        "success_rate_with_vision_error": vision["success_rate"],
        "required_steps_median": plain["required_steps_median"],
        "required_steps_mean": plain["required_steps_mean"],
        "required_steps_max": plain["required_steps_max"],
        "step_cap": plain["step_cap"],
        "required_steps_median_counting_failures": plain["required_steps_median_counting_failures"],
        "vision_required_steps_median": vision["required_steps_median"],
        "vision_required_steps_median_counting_failures": vision["required_steps_median_counting_failures"],
    }
    if sim_episodes and config.env_id in SIM_TWINS:
        sim = evaluate(run_dir, episodes=sim_episodes, sim=True)
        row.update(sim_episodes=sim_episodes, sim_success_rate=sim["success_rate"],
                   sim_success_within_5=sim["success_rate_within_5"],
                   sim_required_steps_median=sim["required_steps_median"],
                   sim_required_steps_max=sim["required_steps_max"], sim_vision_error=sim["vision_error"],
                   sim_step_cap=sim["step_cap"],
                   sim_required_steps_median_counting_failures=sim["required_steps_median_counting_failures"])
    return row


def table(rows: list[dict]) -> str:
    lines = ["| model | simulation time | learning steps | learning time | programming-error goal | "
             "vision-error goal | required steps (median / mean / max) | with vision error (median: of the "
             "successes / failures counted at the cap) | in PyBullet |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        sim = (f"{rate_cell(r['sim_success_rate'], r.get('sim_episodes'))} success "
               f"({percent(r['sim_success_within_5'])} within 5), "
               f"median {r['sim_required_steps_median']}, max {r['sim_required_steps_max']}"
               + counting_failures(r, "sim_") if "sim_success_rate" in r else "-")
        vision = "-" if "vision_required_steps_median" not in r else \
            f"{number(r['vision_required_steps_median'])} / {r['vision_required_steps_median_counting_failures']:g}"
        time = f"{r['learning_time_s'] / 60:.1f} min" if r["learning_time_s"] else "-"
        steps = "-" if r["required_steps_median"] is None else \
            f"{r['required_steps_median']:g} / {r['required_steps_mean']:.2f} / {r['required_steps_max']}"
        lines.append(
            f"| {r['model']} | {r['simulation_time_s'] / 60:.1f} min | {r['learning_steps'] or 'not reached'} | "
            f"{time} | {'yes' if r['programming_error_goal'] else 'no'} "
            f"({rate_cell(r['success_rate'], r.get('episodes'))}) | "
            f"{'yes' if r['vision_error_goal'] else 'no'} "
            f"({rate_cell(r['success_rate_with_vision_error'], r.get('episodes'))}) | "
            f"{steps}{counting_failures(r)} | {vision} | {sim} |")
    return "\n".join(lines)


def counting_failures(row: dict, prefix: str = "") -> str:
    """The median with every failed episode counted at its step cap (rows measured before it: nothing)."""
    median = row.get(f"{prefix}required_steps_median_counting_failures")
    return "" if median is None else f" ({median:g} with failures counted at {row[f'{prefix}step_cap']})"


def measured_in_pybullet(rl_json: Path) -> dict[str, dict]:
    """Table 2's rows (rl.json) of the models it measured in PyBullet, by model."""
    if not rl_json.is_file():
        raise TaskTuneError(f"{rl_json}: no such file (the models' PyBullet figures: `tasktune bench rl`)")
    return {r["model"]: r for r in json.loads(rl_json.read_text())["models"] if "sim_success_rate" in r}


def replace_rows(kept: list[dict], rows: list[dict], key=lambda r: r.get("model")) -> list[dict]:
    """`kept` with each row replaced by its new one from `rows` (the same `key`: a model), in their
    order; new ones last."""
    new = {key(r): r for r in rows}
    return [new.pop(key(r), r) for r in kept] + list(new.values())


def merge_report(path: Path, rows: list[dict]) -> dict:
    """Update the report at `path` with `rows` (a model's new row replaces its old one, other models
    stay, in their order), and write it with its Markdown table beside it."""
    kept: list[dict] = []
    if path.is_file():
        try:
            kept = list(json.loads(path.read_text())["models"])
        except (ValueError, KeyError, TypeError) as exc:
            raise TaskTuneError(f"{path}: not a report of `tasktune bench rl` ({exc})") from None
    merged = replace_rows(kept, rows)
    report = {"models": merged, "table": table(merged)}
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(report, indent=1))
    path.with_suffix(".md").write_text(report["table"] + "\n")
    return report


def measure_models(run_dirs: list[Path], episodes: int, sim_episodes: int, out: Path | None) -> dict:
    """`tasktune bench rl`: each model's row, kept in `out` as soon as it is measured (the others' stay)."""
    rows, report = [], {"models": [], "table": ""}
    for run_dir in run_dirs:
        rows.append(model_indices(run_dir, episodes, sim_episodes))
        report = merge_report(out, rows[-1:]) if out is not None else {"models": rows, "table": table(rows)}
    return report
