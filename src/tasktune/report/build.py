"""`tasktune report`: the paper's tables and figures beside ours, on one self-contained page.

build_report(out, root) reads what the other commands left under `root` (benchmark CSVs and JSON
reports, model directories, force recordings), draws the figures into out/img/ and renders
out/index.html and out/report.md (the same tables) from the jinja2 templates beside this module.
The page needs no network: its images are files next to it, its style is inline, it has no script.
"""

from __future__ import annotations

import datetime as _dt
import traceback
from pathlib import Path

from jinja2 import Environment, FileSystemLoader, StrictUndefined

from ..errors import TaskTuneError
from . import artefacts, figures, paper

TEMPLATES = Path(__file__).parent / "templates"
IMG = "img"


def environment() -> Environment:
    env = Environment(loader=FileSystemLoader(str(TEMPLATES)), undefined=StrictUndefined,
                      autoescape=lambda name: bool(name) and name.endswith(".html.j2"),
                      trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True)
    env.filters["pct"] = lambda v: "-" if v is None else f"{100 * float(v):.0f} %"
    env.filters["num"] = lambda v: "-" if v is None else f"{float(v):.1f}".removesuffix(".0")
    env.filters["md"] = lambda v: str(v if v is not None else "-").replace("|", "\\|").replace("\n", " ")
    return env


def _failure(exc: BaseException) -> str:
    last = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
    where = f" ({Path(last.filename).name}:{last.lineno})" if last else ""
    return f"{exc.__class__.__name__}: {exc}{where}"


def regenerate_list(benches: list[dict], models: list[str]) -> list[dict]:
    """The exact command behind every table and figure (`commands`), with what it writes."""
    names = models or ["position", "generic-position"]
    items = [
        {"what": "Table 1 (the models)", "commands": [],
         "note": "the paper's section III-D, in src/tasktune/report/paper.py; ours: src/tasktune/rl/hyperparams.yaml",
         "output": "-"},
        {"what": "a model of Table 2 and Figures 5-12", "commands": [artefacts.train_command("NAME")],
         "note": "NAME: " + ", ".join(p["model"] for p in paper.TABLE2), "output": "models/NAME/"},
        {"what": "Table 2 (model indices)", "commands": [artefacts.rl_json_command(names)],
         "note": "every model directory in one call: the file holds one row per model", "output": str(artefacts.RL_JSON)},
    ]
    for b in benches:
        items.append({"what": f"Table 3 and its box plot ({b['directory']})", "commands": [b["command"]],
                      "note": "", "output": f"{b['directory']}/runs.csv, table.md, executions.png"})
    items += [
        {"what": "the efficiency comparison (section IV-C)", "commands": ["tasktune report"],
         "note": "computed from Table 3's runs.csv", "output": "index.html, report.md"},
        {"what": "Figure 3 (stills of an execution)", "commands": ["tasktune report"],
         "note": "one peg-in-hole execution; as an animation: tasktune run peg-in-hole --video run.gif",
         "output": f"{IMG}/figure3.png"},
        {"what": "Figure 4 (the assembly's parts and final configuration)", "commands": ["tasktune report",
         "tasktune run assembly --stills figure4.png"], "note": "one assembly execution, a still after each action",
         "output": f"{IMG}/figure4.png"},
        {"what": "Figures 5-12 (learning curves)", "commands": ["tasktune plot models/NAME"],
         "note": "the report draws the same from the model's logs", "output": "models/NAME/learning.png"},
        {"what": "the demo GIF", "commands": ["tasktune report"],
         "note": "runs the optimization of tasktune demo once and films a few of its executions",
         "output": f"{IMG}/demo.gif"},
        {"what": "force recordings and their heat maps", "commands": ["tasktune record KIND",
                                                                      "tasktune plot recordings/peg-in-hole-KIND.h5"],
         "note": "KIND: grasp, insertion, peg-in-hole; the shipped ones are in src/tasktune/recordings/",
         "output": "recordings/peg-in-hole-KIND.h5, .png"},
        {"what": "the other measurements", "commands": [c for _, _, c in artefacts.OTHER_REPORTS], "note": "",
         "output": "benchmarks/results/*.json"},
        {"what": "this page", "commands": ["tasktune report --out report"], "note": "",
         "output": "report/index.html, report/report.md, report/img/"},
    ]
    return items


def build_report(out: Path, root: Path = Path("."), benchmarks: list[Path] | None = None, simulate: bool = True,
                 recordings: bool = True) -> dict:
    """Write out/index.html and out/report.md from the artefacts under `root`.

    `benchmarks`: optimizer benchmark directories (default: benchmarks/results/optimizers and every
    benchmarks/results/optimizers-* beside it). `simulate=False` leaves out Figures 3 and 4 and the demo
    GIF (the only parts that execute the simulator, a few seconds); `recordings=False` the heat maps.
    Returns the paths written and the missing artefacts, each with the command that produces it.
    """
    out, root = Path(out), Path(root)
    if not root.is_dir():
        raise TaskTuneError(f"{root}: no such directory (the artefacts are read from there)")
    if out.exists() and not out.is_dir():
        raise TaskTuneError(f"{out}: exists and is not a directory (the report is written into one)")
    img = out / IMG
    img.mkdir(parents=True, exist_ok=True)
    written: set[str] = set()
    missing: list[dict] = []

    def picture(name: str) -> Path:
        written.add(name)
        return img / name

    # Tables 1 and 2
    table1 = artefacts.table1()
    table2, hints = artefacts.table2(root)
    missing += [h.as_dict() for h in hints]
    measured, _ = artefacts.rl_rows(root)

    # Table 3 and section IV-C, per benchmark directory
    benches = []
    for directory in artefacts.benchmark_dirs(root, benchmarks):
        bench = artefacts.optimizer_benchmark(directory, root)
        if bench["missing"]:
            missing.append(bench["missing"])
        else:
            name = f"{bench['slug']}-executions.png"
            try:
                figures.benchmark_plot(bench, picture(name))
                bench["plot"] = f"{IMG}/{name}"
            except Exception as exc:  # noqa: BLE001 - the table stays without its plot
                bench["plot_error"] = _failure(exc)
                written.discard(name)
        bench["efficiency"] = artefacts.efficiency(bench, table2, measured)
        if bench["efficiency"]["missing"]:
            missing.append(bench["efficiency"]["missing"])
        bench.pop("rows", None)
        benches.append(bench)

    # Figures 3 and 4 and the demo GIF (the simulator, a few seconds)
    simulated = {"figure3": None, "figure4": None, "demo": None}
    sim_hint = {"what": "not rendered (simulate=False)", "command": "tasktune report", "note":
                "executes one peg-in-hole (Figure 3), one assembly (Figure 4) and the demo's optimization (the GIF), "
                "a few seconds"}
    if simulate:
        for key, name, draw in (("figure3", "figure3.png", figures.figure3), ("figure4", "figure4.png", figures.figure4),
                                ("demo", "demo.gif", figures.demo_gif)):
            try:
                simulated[key] = {**draw(picture(name)), "path": f"{IMG}/{name}"}
            except Exception as exc:  # noqa: BLE001 - the page says what failed
                simulated[key] = {"error": _failure(exc)}
                written.discard(name)

    # Figures 5-12
    curves = []
    for row in table2:
        name = row["model"]
        run_dir = root / artefacts.MODELS_DIR / name
        curve = {"model": name, "label": row["label"], "figure": row["figure"], "path": None, "error": None,
                 "missing": None, "paper": next((p["figure_text"] for p in paper.TABLE2 if p["model"] == name), None)}
        if run_dir.is_dir():
            try:
                figures.learning_curve(run_dir, picture(f"learning-{name}.png"))
                curve["path"] = f"{IMG}/learning-{name}.png"
            except Exception as exc:  # noqa: BLE001
                curve["error"] = _failure(exc)
                written.discard(f"learning-{name}.png")
        if curve["path"] is None and curve["error"] is None:
            hint = {"what": f"models/{name}", "command": artefacts.train_command(name),
                    "note": f"then tasktune plot models/{name}"}
            curve["missing"] = hint
            missing.append(hint)
        curves.append(curve)

    # force recordings, other measurements
    recording_rows, hints = artefacts.recordings(root)
    missing += [h.as_dict() for h in hints]
    for row in recording_rows:
        row["picture"] = row["picture_error"] = None
        if recordings and row.get("missing") is None and row.get("error") is None:
            name = f"heat-{Path(row['name']).stem}.png"
            try:
                figures.heat_map(row["path"], picture(name))
                row["picture"] = f"{IMG}/{name}"
            except Exception as exc:  # noqa: BLE001
                row["picture_error"] = _failure(exc)
                written.discard(name)
        if row.get("path") is not None:
            row["path"] = str(row["path"].relative_to(root)) if row["path"].is_relative_to(root) else str(row["path"])
    others, hints = artefacts.other_reports(root)
    missing += [h.as_dict() for h in hints]

    for stale in img.iterdir():  # pictures of an earlier report that this one does not show
        if stale.is_file() and stale.name not in written:
            stale.unlink()

    unique: list[dict] = []
    for hint in missing:
        if hint not in unique:
            unique.append(hint)
    missing = unique
    context = {
        "generated": _dt.datetime.now().strftime("%Y-%m-%d %H:%M"), "root": str(root),
        "table1": table1, "table2": table2, "benches": benches, **simulated,
        "sim_hint": sim_hint, "simulate": simulate, "curves": curves, "recordings": recording_rows,
        "others": others, "missing": missing, "regenerate": regenerate_list(benches, artefacts.model_names(root)),
        "paper": paper, "figure3_labels": paper.FIGURE3_LABELS, "figure4_labels": paper.FIGURE4_LABELS,
    }
    env = environment()
    index = out / "index.html"
    index.write_text(env.get_template("index.html.j2").render(**context))
    markdown = out / "report.md"
    markdown.write_text(env.get_template("report.md.j2").render(**context))
    best = [{"directory": b["directory"], "reference": b["efficiency"]["reference"], **(b["efficiency"]["best"] or {})}
            for b in benches
            if b["efficiency"]["best"]]
    return {"index": index, "markdown": markdown, "images": sorted(str(img / n) for n in written),
            "missing": missing, "efficiency": best}
