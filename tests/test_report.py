"""`tasktune report`: the page built from the repository's own artefacts, opened in headless Chromium
(Debian's `chromium`, driven by Playwright for Python), and a report built where artefacts are missing."""

from __future__ import annotations

import csv
import json
import re
import shutil
import statistics
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from tasktune.report import build_report, paper
from tasktune.report.artefacts import markdown_table
from tools import missing, require_module

ROOT = Path(__file__).resolve().parents[1]
OPTIMIZERS = ROOT / "benchmarks" / "results" / "optimizers"
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]
WIDTH = 1280


def chromium() -> str:
    """The system Chromium (Playwright's own browser download is not available here), or a skip."""
    require_module("playwright.sync_api", "pip install playwright: the report's browser test needs it")
    for candidate in ("/usr/bin/chromium", shutil.which("chromium"), shutil.which("chromium-browser")):
        if candidate and Path(candidate).is_file():
            return candidate
    missing("Chromium is not installed (apt-get install chromium): the report's browser test needs it")


class Tables(HTMLParser):
    """Per table (its data-table attribute, in page order): the attributes of its body rows and cells."""

    def __init__(self):
        super().__init__()
        self.tables: list[tuple[str, list[dict]]] = []
        self._body = False

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "table":
            self.tables.append((attrs.get("data-table", ""), []))
        elif tag == "tbody":
            self._body = True
        elif tag == "tr" and self._body and self.tables:
            self.tables[-1][1].append(attrs)
        elif tag == "td" and self._body and self.tables and self.tables[-1][1] and "data-missing" in attrs:
            self.tables[-1][1][-1]["missing"] = attrs["data-missing"]

    def handle_endtag(self, tag):
        if tag == "tbody":
            self._body = False

    def rows(self, kind: str) -> list[dict]:
        return next(rows for name, rows in self.tables if name == kind)


def parsed(html: str) -> Tables:
    tables = Tables()
    tables.feed(html)
    return tables


def csv_entries(directory: Path) -> set[str]:
    with open(directory / "runs.csv") as f:
        return {r["optimizer"] for r in csv.DictReader(f)}


def is_rl_entry(entry: str) -> bool:
    """An RL or hybrid entry of Table 3 (section IV-C compares these with the TOF hill climber)."""
    return entry.startswith(("rl", "parts+")) or "rl+" in entry


def pct(value: float) -> str:
    """A rate as the page prints it: one decimal at most, so 0.948 is 94.8 %, not the 95 % of a goal."""
    return f"{round(100 * value, 1):g} %"


def section_iv_c(directory: Path, reference: str = "hill-climb") -> dict:
    """Section IV-C recomputed here from the benchmark's runs.csv: executions to success per process (the
    budget for a process that never succeeded); the RL or hybrid entries with the lowest median; and per
    entry, efficiency = 1 - ours / hill climber, by medians and by means."""
    with open(directory / "runs.csv") as f:
        rows = list(csv.DictReader(f))

    def executions(entry: str) -> list[float]:
        return [float(r["executions_to_success"]) if r["executions_to_success"] not in ("", "None")
                else float(r["budget"]) for r in rows if r["optimizer"] == entry]

    tof = executions(reference)
    medians = {e: statistics.median(executions(e)) for e in {r["optimizer"] for r in rows} if is_rl_entry(e)}
    lowest = min(medians.values())
    return {"best": {e for e, m in medians.items() if m == lowest},
            "median": {e: 1 - m / statistics.median(tof) for e, m in medians.items()},
            "mean": {e: 1 - statistics.fmean(executions(e)) / statistics.fmean(tof) for e in medians}}


def rl_models() -> list[str]:
    path = ROOT / "benchmarks" / "results" / "rl.json"
    if not path.is_file():
        return []
    data = json.loads(path.read_text())
    return [r["model"] for r in (data["models"] if isinstance(data, dict) else data)]


def test_report_in_a_browser(tmp_path):
    executable = chromium()
    from playwright.sync_api import sync_playwright

    out = tmp_path / "report"
    summary = build_report(out, ROOT)
    assert summary["index"] == out / "index.html" and (out / "report.md").is_file()
    assert all(Path(p).is_file() for p in summary["images"])
    assert any(p.endswith("demo.gif") for p in summary["images"]) and (out / "img" / "demo.gif").stat().st_size < 1e6
    with Image.open(out / "img" / "demo.gif") as gif:  # an animation of the execution, small enough to embed
        assert gif.n_frames > 1

    problems: list[str] = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=executable, args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": WIDTH, "height": 900})
            page.on("console", lambda m: problems.append(f"console {m.type}: {m.text}") if m.type == "error" else None)
            page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
            page.on("requestfailed", lambda r: problems.append(f"request failed: {r.url}"))
            page.goto((out / "index.html").as_uri(), wait_until="load")

            def rows(selector: str, attribute: str) -> list[str]:
                return page.eval_on_selector_all(f"{selector} tbody tr", f"rs => rs.map(r => r.getAttribute('{attribute}'))")

            # Table 1: the paper's five models
            assert rows("table[data-table=table1]", "data-model") == [m["model"] for m in paper.TABLE1]
            # Table 2: every model of the paper's list (measured or not), and every measured one
            table2 = rows("table[data-table=table2]", "data-model")
            assert table2[:len(paper.TABLE2)] == [m["model"] for m in paper.TABLE2]
            assert set(rl_models()) <= set(table2)
            missing = page.eval_on_selector_all("table[data-table=table2] td[data-missing]", "cs => cs.length")
            assert missing == len(set(table2) - set(rl_models()))
            # Table 3: every entry of runs.csv, and the efficiency comparison of each RL or hybrid entry
            assert set(rows("#table3-optimizers-table", "data-entry")) == csv_entries(OPTIMIZERS)
            rl_entries = {e for e in csv_entries(OPTIMIZERS) if e.startswith(("rl", "parts+")) or "rl+" in e}
            assert set(rows("#efficiency-optimizers-table", "data-entry")) == rl_entries
            # section IV-C's headline: ours (not the paper's 95 %, which the template always prints), as
            # recomputed from the CSV
            expected = section_iv_c(OPTIMIZERS)
            ours = "#efficiency-optimizers ~ .headline > div:nth-child({}) strong"
            best = page.inner_text("#efficiency-optimizers ~ .headline > div:nth-child(2) code")
            assert best in expected["best"]
            assert page.inner_text(ours.format(2)) == pct(expected["median"][best])
            assert page.inner_text(ours.format(3)) == pct(expected["mean"][best])
            # every image loaded
            images = page.eval_on_selector_all("img", "is => is.map(i => [i.getAttribute('src'), i.complete, i.naturalWidth])")
            assert len(images) >= 5  # box plot, Figures 3 and 4, the demo GIF, at least one learning curve
            assert [src for src, complete, width in images if not complete or width == 0] == []
            assert {"img/figure3.png", "img/figure4.png", "img/demo.gif", "img/optimizers-executions.png"} <= {s for s, _, _ in images}
            # no horizontal scrolling at 1280 px (nor at 1024)
            assert page.evaluate("document.documentElement.scrollWidth") <= WIDTH
            page.screenshot(path=str(out / "screenshot.png"), full_page=True)
            page.set_viewport_size({"width": 1024, "height": 900})
            assert page.evaluate("document.documentElement.scrollWidth") <= 1024
            # the page that ships, as a clone has it: every image loads there too
            page.goto((ROOT / "report" / "index.html").as_uri(), wait_until="load")
            shipped = page.eval_on_selector_all(
                "img", "is => is.map(i => [i.getAttribute('src'), i.complete, i.naturalWidth])")
            assert len(shipped) >= 5 and [src for src, complete, width in shipped if not complete or width == 0] == []
            assert "img/demo.gif" in {s for s, _, _ in shipped}
        finally:
            browser.close()
    assert problems == []
    with Image.open(out / "screenshot.png") as shot:  # the whole page, 1280 px wide, with something on it
        assert shot.size[0] == WIDTH and shot.size[1] > 3000
        assert np.asarray(shot.convert("L"), dtype=float).std() > 10


def test_missing_artefacts_say_what_produces_them(tmp_path):
    root = tmp_path / "root"
    shutil.copytree(OPTIMIZERS, root / "benchmarks" / "results" / "optimizers")
    (root / "benchmarks" / "results" / "optimizers-assembly").mkdir()  # an assembly benchmark not run yet
    runs = root / "benchmarks" / "results" / "optimizers" / "runs.csv"
    with open(runs, "a") as f:  # a running benchmark's row half written: read around, never cut
        f.write("hill-climb,joint,99,99,2024,500,peg-in-hole,abc")
    before = runs.read_bytes()
    out = tmp_path / "report"
    summary = build_report(out, root, simulate=False)
    assert runs.read_bytes() == before
    html, markdown = (out / "index.html").read_text(), (out / "report.md").read_text()

    commands = [f"tasktune bench rl models/{m['model']} --sim-episodes 200" for m in paper.TABLE2]
    commands += [f"tasktune train {m['model']}" for m in paper.TABLE2]
    commands += ["tasktune bench sim", "tasktune bench soak", "tasktune bench zoo", "tasktune bench record",
                 "tasktune record grasp", "tasktune record insertion", "tasktune record peg-in-hole",
                 "tasktune bench optimizers --task assembly --out benchmarks/results/optimizers-assembly",
                 "tasktune bench zoo --reward-offset 0 --out benchmarks/results/rl_zoo-raw-eq6"]
    for command in commands:
        assert command in html, command
        assert command in markdown, command
        assert any(command in m["command"] or command in m["note"] for m in summary["missing"]), command
    assert "benchmarks/results/rl.json" in {m["what"] for m in summary["missing"]}

    tables = parsed(html)
    assert [r["data-model"] for r in tables.rows("table1")] == [m["model"] for m in paper.TABLE1]
    table2 = tables.rows("table2")  # the rows stay, each saying which command measures it
    assert [r["data-model"] for r in table2] == [m["model"] for m in paper.TABLE2]
    assert [r["missing"] for r in table2] == [f"tasktune bench rl models/{m['model']} --sim-episodes 200"
                                              for m in paper.TABLE2]
    assert {r["data-entry"] for r in tables.rows("table3")} == csv_entries(OPTIMIZERS)
    assert all(f"| {entry} | " in markdown for entry in csv_entries(OPTIMIZERS))
    assert "Table 3: the optimizer benchmark (benchmarks/results/optimizers-assembly)" in html
    for m in paper.TABLE2:  # Markdown: one Table 2 row per model too
        assert f"(`{m['model']}`, Fig. {m['figure']})" in markdown
    assert "tasktune report" in html and "not rendered" in html  # Figure 3 and the GIF without the simulator

    # section IV-C, computed from the CSV: executions to success, a process that never succeeded = the budget
    with open(OPTIMIZERS / "runs.csv") as f:
        rows = list(csv.DictReader(f))

    def executions(entry: str) -> list[float]:
        return [float(r["executions_to_success"]) if r["executions_to_success"] not in ("", "None")
                else float(r["budget"]) for r in rows if r["optimizer"] == entry]

    best = summary["efficiency"][0]
    assert is_rl_entry(best["entry"])
    tof, ours = executions("hill-climb"), executions(best["entry"])
    assert best["efficiency_median"] == pytest.approx(1 - statistics.median(ours) / statistics.median(tof))
    assert best["efficiency_mean"] == pytest.approx(1 - statistics.fmean(ours) / statistics.fmean(tof))
    others = {r["optimizer"] for r in rows if is_rl_entry(r["optimizer"])}
    assert all(statistics.median(executions(e)) >= statistics.median(ours) for e in others)
    # the page and the Markdown print those numbers where they belong (the paper's 95 % is always there)
    expected = section_iv_c(OPTIMIZERS)
    assert best["entry"] in expected["best"]
    shown = re.search(r'<span class="ours">ours, by medians</span><strong>([^<]*)</strong><code>([^<]*)</code>', html)
    assert shown and shown.groups() == (pct(expected["median"][best["entry"]]), best["entry"])
    assert re.search(rf"\| ours, by medians: `{re.escape(best['entry'])}` [0-9.]+ vs `hill-climb` [0-9.]+ executions "
                     rf"\| {pct(expected['median'][best['entry']])} \|", markdown)
    assert re.search(rf"\| ours, by means: .* \| {pct(expected['mean'][best['entry']])} \|", markdown)


def test_the_report_command_builds_the_page_from_the_artefacts_it_finds(tmp_path):
    """`tasktune report` on a root holding only the optimizer benchmark: the page and its Markdown,
    Table 3's rows from that CSV, its box plot drawn, section IV-C's line recomputed here, and one
    `missing` line, with the command that makes it, per artefact absent from the root."""
    from cli_helpers import tasktune_here

    root = tmp_path / "root"
    shutil.copytree(OPTIMIZERS, root / "benchmarks" / "results" / "optimizers")
    out = tmp_path / "report"
    done = tasktune_here("report", "--out", str(out), "--root", str(root), "--no-sim")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    pictures = sorted(p.name for p in (out / "img").iterdir())
    assert lines[0] == (f"report: {out / 'index.html'} (Markdown: {out / 'report.md'}, {len(pictures)} pictures)")
    assert pictures == ["optimizers-executions.png"]
    with Image.open(out / "img" / pictures[0]) as plot:
        assert plot.size[0] >= 800 and np.asarray(plot.convert("L"), dtype=float).std() > 10
    assert {r["data-entry"] for r in parsed((out / "index.html").read_text()).rows("table3")} == csv_entries(OPTIMIZERS)
    assert all(f"| {entry} | " in (out / "report.md").read_text() for entry in csv_entries(OPTIMIZERS))

    expected = section_iv_c(OPTIMIZERS)
    efficiency = [line for line in lines if line.startswith("section IV-C")]
    assert len(efficiency) == 1
    shown = re.fullmatch(r"section IV-C, benchmarks/results/optimizers: (\S+) against hill-climb, ([\d.]+ %) by medians, "
                         r"([\d.]+ %) by means \(paper: 95 %\)", efficiency[0])
    assert shown and shown[1] in expected["best"]
    assert (shown[2], shown[3]) == (pct(expected["median"][shown[1]]), pct(expected["mean"][shown[1]]))

    missing = {line.split(": ", 1)[0].removeprefix("missing "): line.split(": ", 1)[1]
               for line in lines if line.startswith("missing ")}
    assert missing["benchmarks/results/sim.json"] == "tasktune bench sim"
    assert missing["benchmarks/results/recordings.json"] == "tasktune bench record"
    assert missing["models/position"] == "tasktune train position --out models/position"
    assert not any(what.startswith("benchmarks/results/optimizers") for what in missing)  # it is there


def test_a_benchmark_s_text_shows_as_written_two_tables_or_none():
    """The baselines' text has three tables with a sentence before each, the judges' a sentence only: the
    page shows them so, not a later table's header as a row of the one before, nor an empty table."""
    text = "note A\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\nnote B\n\n| c |\n|---|\n| 3 |\n| 4 |\n"
    assert markdown_table(text)["blocks"] == [{"note": "note A"}, {"header": ["a", "b"], "rows": [["1", "2"]]},
                                              {"note": "note B"}, {"header": ["c"], "rows": [["3"], ["4"]]}]
    assert markdown_table("one sentence.")["blocks"] == [{"note": "one sentence."}]
    page = (ROOT / "report" / "index.html").read_text()
    baselines = page.split("baselines that learned nothing", 1)[1].split("<h3>", 1)[0]
    assert baselines.count("<table") == 3 and baselines.count("<th>model</th>") == 2
    assert baselines.count("<th>twin</th>") == 1
    judges = page.split("The observable judge against the truth judge", 1)[1].split("<h3>", 1)[0]
    assert "<table" not in judges and "agreed in" in judges


def test_a_probe_is_shown_against_the_shipped_settings_and_the_same_seed_s_training(tmp_path):
    """A probe's row says what its config changed, how far it trained, its learning steps by Table 2's
    criterion, and where the same seed's shipped-settings training (bench seeds) stood at the same step."""
    import yaml

    from tasktune.report.artefacts import probe_rows
    from tasktune.rl.hyperparams import load_hyperparameters

    def evaluations(directory: Path, rates: list[float]) -> None:
        directory.mkdir(parents=True)
        successes = np.array([[1.0] * round(100 * r) + [0.0] * (100 - round(100 * r)) for r in rates])
        np.savez(directory / "evaluations.npz", timesteps=np.array([2500, 5000, 7500]), results=successes - 1,
                 ep_lengths=np.ones_like(successes), successes=successes)

    probe = tmp_path / "benchmarks/results/probes/quieter/s0"
    evaluations(probe, [0.5, 1.0, 1.0])
    config = load_hyperparameters("insertion-forces", {"action_noise_std": 0.05, "seed": 0}).model_dump()
    (probe / "config.yaml").write_text(yaml.safe_dump(config))
    evaluations(tmp_path / "benchmarks/results/seeds/insertion-forces/s0", [0.2, 0.4, 0.9])
    (row,) = probe_rows(tmp_path)
    assert row["probe"] == "quieter/s0" and row["changed"] == "action_noise_std: 0.05"
    assert row["trained"] == f"7,500 of {config['total_timesteps']:,} (stopped)"
    assert row["learning_steps"] == "5,000" and row["last"] == "100 %" and row["control_last"] == "90 %"


def test_the_shipped_report_references_only_shipped_files():
    """A clone shows the page complete: every picture and link of report/index.html is a file git tracks
    (an ignore rule once kept img/demo.gif out of every clone)."""
    import subprocess

    page = ROOT / "report" / "index.html"
    referenced = set(re.findall(r'(?:src|href)="((?!https?:|#|mailto:|data:)[^"]+)"', page.read_text()))
    assert any(name.startswith("img/") for name in referenced)
    tracked = set(subprocess.run(["git", "ls-files", "report"], cwd=ROOT, capture_output=True, text=True,
                                 check=True).stdout.split())
    untracked = sorted(name for name in referenced
                       if (page.parent / name).resolve().is_relative_to(ROOT / "report")
                       and f"report/{name}" not in tracked)
    assert untracked == []


@pytest.mark.parametrize("task, directory", [("peg-in-hole", OPTIMIZERS),
                                             ("assembly", OPTIMIZERS.parent / "optimizers-assembly")])
def test_the_saving_is_decomposed_step_by_step_on_the_same_scenarios(task, directory):
    """Where the saving over the hill climber comes from, recomputed here from Table 3's CSV: each step's
    per-scenario ratio to the step before, and shares (by logs of the medians' ratios) that add up to 1."""
    from tasktune.report import artefacts

    bench = artefacts.optimizer_benchmark(directory, ROOT)
    result = artefacts.decomposition(bench)
    steps = result["steps"]
    assert [s["entry"] for s in steps] == [e for _, e in artefacts.DECOMPOSITION[task]]  # every step measured
    with open(directory / "runs.csv") as f:
        rows = list(csv.DictReader(f))

    def executions(entry):
        return {r["run"]: float(r["executions_to_success"]) if r["executions_to_success"] not in ("", "None")
                else float(r["budget"]) for r in rows if r["optimizer"] == entry}

    for before, step in zip(steps, steps[1:]):
        mine, theirs = executions(step["entry"]), executions(before["entry"])
        assert step["ratio"] == pytest.approx(statistics.median(mine[k] / theirs[k] for k in mine))
        assert step["interval"][0] <= step["ratio"] <= step["interval"][1]
    assert sum(s["share"] for s in steps[1:]) == pytest.approx(1.0)
    assert result["saving"] == pytest.approx(1 - statistics.median(executions(steps[-1]["entry"]).values())
                                             / statistics.median(executions(steps[0]["entry"]).values()))


def test_an_ablation_of_training_free_entries_is_no_efficiency_benchmark_and_lacks_nothing():
    """Section IV-C sets RL entries against the TOF hill climber. A benchmark with neither (the shipped
    BOBYQA radius ablation) is said not to be one; one with only one side still names the missing entry."""
    from tasktune.report.artefacts import efficiency, optimizer_benchmark

    ablation = optimizer_benchmark(ROOT / "benchmarks/results/optimizers-assembly-rhobeg-0.5", ROOT)
    assert ablation["entries"] == ["bobyqa:stages"] and ablation["missing"] is None
    result = efficiency(ablation)
    assert result["missing"] is None and "no TOF hill climber and no RL" in result["not_applicable"]
    assembly = optimizer_benchmark(ROOT / "benchmarks/results/optimizers-assembly", ROOT)
    rl_only = assembly | {"rows": [r for r in assembly["rows"] if r["optimizer"] != "hill-climb:actions"],
                          "entries": [e for e in assembly["entries"] if e != "hill-climb:actions"]}
    lacking = efficiency(rl_only)
    assert lacking["not_applicable"] is None and lacking["missing"]["what"].startswith("hill-climb:actions in ")
    assert efficiency(assembly)["best"] is not None
    page = (ROOT / "report" / "report.md").read_text()
    assert "optimizers-assembly-rhobeg-0.5/runs.csv" not in page.split("## Table 1", 1)[0]  # not listed as missing
