"""What a person reads: the tables and summary lines the commands print (rich renderables)."""

from __future__ import annotations

from typing import Any

from rich.console import Console
from rich.table import Table


def console() -> Console:
    return Console(highlight=False)


def _table(title: str) -> Table:
    table = Table(title=title, show_header=False, title_justify="left")
    table.add_column("field", style="bold")
    table.add_column("value")
    return table


def _params(values: dict[str, float]) -> str:
    return "  ".join(f"{k}={v:+.4f}" for k, v in values.items())


def result_table(title: str, result) -> Table:
    """One execution: outcome flags, reward, failure, distances, final poses, cost."""
    table = _table(title)
    flags = {"grasped": result.grasped, "collided": result.collided, "centered": result.centered,
             "inserted": result.inserted}
    for name, value in flags.items():
        table.add_row(name, "[green]yes[/]" if value else "[red]no[/]")
    table.add_row("reward (eq. 6)", f"{result.reward:+.4f}")
    table.add_row("failure", result.failure or "-")
    table.add_row("parameters", _params(result.params))
    table.add_row("vision error", f"{result.vision_error[0]:+.4f}, {result.vision_error[1]:+.4f} m")
    d = result.distances
    table.add_row("distances", f"d_go={d.d_go:.4f} d_hgo={d.d_hgo:.4f} d_fo={d.d_fo:.4f} d_ot={d.d_ot:.4f} m")
    for name, pose in result.object_poses.items():
        table.add_row(f"{name} final", "x={:+.4f} y={:+.4f} z={:+.4f} m".format(*pose["position"]))
    table.add_row("simulation", f"{result.sim_steps} steps, {result.sim_time_s:.2f} s simulated, "
                                f"{result.wall_time_s:.3f} s wall")
    return table


def reached(count: int | None, executions: int) -> str:
    return f"{count}" if count is not None else f"not reached in {executions}"


def optimization_table(report: dict[str, Any], task_name: str) -> Table:
    """An optimization's summary (the dict written to summary.json)."""
    table = _table(f"{report['optimizer']} on {task_name} (seed {report['seed']})")
    table.add_row("executions to centering", reached(report["executions_to_centering"], report["executions"]))
    table.add_row("executions to success", reached(report["executions_to_success"], report["executions"]))
    table.add_row("best reward", f"{report['best_reward']:+.4f}")
    table.add_row("best parameters", _params(report["best_params"]))
    scenario = report["scenario"]
    table.add_row("vision error", "{:+.4f}, {:+.4f} m".format(*scenario["vision_error"]))
    table.add_row("programming error", _params(scenario["programming_error"]))
    table.add_row("run directory", f"{report['run_dir']} (runlog.jsonl, reward.png, summary.json)")
    return table


def evaluation_table(report: dict[str, Any], title: str) -> Table:
    """A trained model on fresh episodes: success rate and required steps."""
    table = _table(title)
    table.add_row("episodes", str(report["episodes"]))
    table.add_row("vision errors", "yes" if report["vision_error"] else "no")
    table.add_row("success rate", f"{100 * report['success_rate']:.1f} %")
    table.add_row("success within 5 executions", f"{100 * report['success_rate_within_5']:.1f} %")
    for key in ("mean", "median", "max"):
        value = report[f"required_steps_{key}"]
        table.add_row(f"required steps ({key})", "-" if value is None else f"{value:g}")
    return table


def calibration_lines(report: dict[str, Any]) -> list[str]:
    lines = []
    for name in ("fit", "check"):
        a = report[name]
        lines.append(f"{name}: {a['cases']} cases ({a['inserted_in_pybullet']} inserted in PyBullet): "
                     f"grasped {100 * a['grasped']:.1f} %, collided {100 * a['collided']:.1f} %, "
                     f"inserted {100 * a['inserted']:.1f} %, all three {100 * a['all_three']:.1f} %")
    return lines


def training_lines(summary: dict[str, Any], out) -> list[str]:
    learning_time = summary.get("learning_time_s")
    return [f"model: {out / 'model.zip'}  best: {out / 'best_model.zip'}  config: {out / 'config.yaml'}",
            f"learning steps to full success: {summary['learning_steps']}  "
            f"learning time: {'-' if learning_time is None else f'{learning_time:.0f} s'}  "
            f"this session: {summary['session_wall_time_s']:.0f} s"]


def demo_lines(summary, scenario) -> list[str]:
    """How the demo's optimization went, and the command that films what it found."""
    import tempfile
    from pathlib import Path

    reached = summary.executions_to_success
    path = Path(tempfile.gettempdir()) / "tasktune-demo.gif"
    vision = ",".join(f"{v:g}" for v in scenario.vision_error)
    return [f"executions to success: {reached if reached else f'not reached in {summary.executions}'} "
            f"(to centering: {summary.executions_to_centering}), {summary.wall_time_s:.1f} s of optimization",
            f"watch it: tasktune run peg-in-hole --vision-error {vision} "
            + " ".join(f"--set {k}={v:.4f}" for k, v in summary.best_params.items()) + f" --video {path}"]


def picture_lines(drawn) -> list[str]:
    """Each picture `tasktune plot` drew, then what it measured of each offset axis."""
    lines = []
    for picture, observable, where in drawn:
        lines.append(str(picture))
        lines += [f"{name}: R² {v['r2']:.2f}, RMSE {v['rmse_mm']:.1f} mm {where}" for name, v in observable.items()]
    return lines


def recording_line(summary: dict[str, Any]) -> str:
    outcomes = ", ".join(f"{k} {v}" for k, v in summary["outcomes"].items())
    return (f"{summary['recording']}: {summary['done']} of {summary['points']} points ({outcomes}); "
            f"{summary['simulation_time_s']:.0f} s of executions, {summary['session_wall_time_s']:.0f} s "
            f"this session on {summary['workers']} worker(s)")


def report_lines(summary: dict[str, Any]) -> list[str]:
    """Where the page went, section IV-C's efficiency per benchmark, and what is missing and how to make it."""
    from ..bench.intervals import percent

    lines = [f"report: {summary['index']} (Markdown: {summary['markdown']}, {len(summary['images'])} pictures)"]
    lines += [f"section IV-C, {best['directory']}: {best['entry']} against {best['reference']}, "
              f"{percent(best['efficiency_median'])} by medians, {percent(best['efficiency_mean'])} by "
              "means (paper: 95 %)" for best in summary["efficiency"]]
    return lines + [f"missing {m['what']}: {m['command']}" for m in summary["missing"]]
