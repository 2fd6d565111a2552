"""`tasktune report`: the paper's tables and figures beside ours, on one self-contained page.

build_report(out, root) reads what the other commands left under `root` (benchmark CSVs and JSON
reports, model directories, force recordings), draws the figures into out/img/ and renders
out/index.html and out/report.md (the same tables) from the jinja2 templates beside this module.
The page needs no network: its images are files next to it, its style is inline, it has no script.
"""

from __future__ import annotations

import datetime as _dt
import shutil
import traceback
from pathlib import Path

from jinja2 import Environment, FileSystemLoader, StrictUndefined

from ..bench.intervals import percent
from ..errors import TaskTuneError
from . import artefacts, figures, paper

TEMPLATES = Path(__file__).parent / "templates"
IMG = "img"


def environment() -> Environment:
    env = Environment(loader=FileSystemLoader(str(TEMPLATES)), undefined=StrictUndefined,
                      autoescape=lambda name: bool(name) and name.endswith(".html.j2"),
                      trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True)
    env.filters["pct"] = lambda v: "-" if v is None else percent(float(v))
    env.filters["num2"] = lambda v: "-" if v is None else f"{float(v):.2f}"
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
        {"what": "the other measurements", "commands": [c for _, _, c, _ in artefacts.OTHER_REPORTS], "note": "",
         "output": "benchmarks/results/*.json"},
        {"what": "a probe (a lever tried and not shipped)",
         "commands": ["tasktune train MODEL --seed S --set KEY=VALUE --out benchmarks/results/probes/NAME/sS"],
         "note": "its config.yaml says what was set; its evaluations ship", "output": "benchmarks/results/probes/"},
        {"what": "this page", "commands": ["tasktune report --out report"], "note": "",
         "output": "report/index.html, report/report.md, report/img/"},
    ]
    return items


class Page:
    """What the sections share while the page is built: where artefacts are read, where pictures go (and
    which were drawn), and the hints for what is missing."""

    def __init__(self, root: Path, out: Path, simulate: bool, recordings: bool, benchmarks: list[Path] | None):
        self.root, self.img = root, out / IMG
        self.simulate, self.recordings, self.benchmarks = simulate, recordings, benchmarks
        self.written: set[str] = set()
        self.missing: list[dict] = []

    def draw(self, name: str, draw, *args) -> tuple[str | None, str | None, object]:
        """draw(*args, path): the picture's page path, or the reason it failed (the page says it), and
        what the drawing returned."""
        try:
            result = draw(*args, self.img / name)
        except Exception as exc:  # noqa: BLE001 - a picture that fails leaves its section without it
            return None, _failure(exc), None
        self.written.add(name)
        return f"{IMG}/{name}", None, result

    def hint(self, *hints) -> None:
        self.missing += [h.as_dict() if hasattr(h, "as_dict") else h for h in hints if h]


def models_section(page: Page, context: dict) -> dict:
    """Tables 1 and 2: the paper's models and ours, with their measured indices."""
    table2, hints = artefacts.table2(page.root)
    page.hint(*hints)
    return {"table1": artefacts.table1(), "table2": table2, "measured": artefacts.rl_rows(page.root)[0]}


def benchmarks_section(page: Page, context: dict) -> dict:
    """Table 3 and section IV-C, per benchmark directory."""
    benches = []
    for directory in artefacts.benchmark_dirs(page.root, page.benchmarks):
        bench = artefacts.optimizer_benchmark(directory, page.root)
        if bench["missing"]:
            page.hint(bench["missing"])
        else:
            bench["plot"], error, _ = page.draw(f"{bench['slug']}-executions.png", figures.benchmark_plot, bench)
            if error:
                bench["plot_error"] = error
        bench["efficiency"] = artefacts.efficiency(bench, context["table2"], context["measured"])
        bench["decomposition"] = artefacts.decomposition(bench) if bench["rows"] else {"steps": []}
        page.hint(bench["efficiency"]["missing"])
        bench.pop("rows", None)
        benches.append(bench)
    return {"benches": benches}


def simulated_section(page: Page, context: dict) -> dict:
    """Figures 3 and 4 and the demo GIF: the only parts that execute the simulator (a few seconds)."""
    simulated = {"figure3": None, "figure4": None, "demo": None}
    if page.simulate:
        for key, name, draw in (("figure3", "figure3.png", figures.figure3), ("figure4", "figure4.png", figures.figure4),
                                ("demo", "demo.gif", figures.demo_gif)):
            path, error, result = page.draw(name, draw)
            simulated[key] = {"error": error} if error else {**result, "path": path}
    return simulated | {"sim_hint": SIM_HINT, "simulate": page.simulate}


def curves_section(page: Page, context: dict) -> dict:
    """Figures 5-12: each model's learning curves, from its logs."""
    curves = []
    for row in context["table2"]:
        name = row["model"]
        run_dir = page.root / artefacts.MODELS_DIR / name
        curve = {"model": name, "label": row["label"], "figure": row["figure"], "path": None, "error": None,
                 "missing": None, "paper": next((p["figure_text"] for p in paper.TABLE2 if p["model"] == name), None)}
        if run_dir.is_dir():
            curve["path"], curve["error"], _ = page.draw(f"learning-{name}.png", figures.learning_curve, run_dir)
        if curve["path"] is None and curve["error"] is None:
            curve["missing"] = {"what": f"models/{name}", "command": artefacts.train_command(name),
                                "note": f"then tasktune plot models/{name}"}
            page.hint(curve["missing"])
        curves.append(curve)
    return {"curves": curves}


def recordings_section(page: Page, context: dict) -> dict:
    """The force recordings (with heat maps) and the other measurements."""
    rows, hints = artefacts.recordings(page.root)
    page.hint(*hints)
    for row in rows:
        row["picture"] = row["picture_error"] = None
        if page.recordings and row.get("missing") is None and row.get("error") is None:
            row["picture"], row["picture_error"], _ = page.draw(f"heat-{Path(row['name']).stem}.png", figures.heat_map,
                                                               row["path"])
        if row.get("path") is not None:
            path = row["path"]
            row["path"] = str(path.relative_to(page.root)) if path.is_relative_to(page.root) else str(path)
    others, hints = artefacts.other_reports(page.root)
    page.hint(*hints)
    for section in others:  # a picture the benchmark drew itself is copied beside the page
        source = section.pop("picture_source")
        if source is not None and section["missing"] is None:
            section["picture"], _, _ = page.draw(f"{source.parent.name}-{source.name}", shutil.copyfile, source)
    return {"recordings": rows, "others": others}


SECTIONS = (models_section, benchmarks_section, simulated_section, curves_section, recordings_section)
SIM_HINT = {"what": "not rendered (simulate=False)", "command": "tasktune report", "note":
            "executes one peg-in-hole (Figure 3), one assembly (Figure 4) and the demo's optimization (the GIF), "
            "a few seconds"}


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
    page = Page(root, out, simulate, recordings, benchmarks)
    page.img.mkdir(parents=True, exist_ok=True)
    context: dict = {}
    for section in SECTIONS:
        context.update(section(page, context))
    for stale in page.img.iterdir():  # pictures of an earlier report that this one does not show
        if stale.is_file() and stale.name not in page.written:
            stale.unlink()
    missing = list({repr(h): h for h in page.missing}.values())
    context |= {"generated": _dt.datetime.now().strftime("%Y-%m-%d %H:%M"), "root": str(root), "missing": missing,
                "regenerate": regenerate_list(context["benches"], artefacts.model_names(root)), "paper": paper,
                "figure3_labels": paper.FIGURE3_LABELS, "figure4_labels": paper.FIGURE4_LABELS}
    env = environment()
    index, markdown = out / "index.html", out / "report.md"
    index.write_text(env.get_template("index.html.j2").render(**context))
    markdown.write_text(env.get_template("report.md.j2").render(**context))
    best = [{"directory": b["directory"], "reference": b["efficiency"]["reference"], **b["efficiency"]["best"]}
            for b in context["benches"] if b["efficiency"]["best"]]
    return {"index": index, "markdown": markdown, "images": sorted(str(page.img / n) for n in page.written),
            "missing": missing, "efficiency": best}
