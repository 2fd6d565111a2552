"""The README quotes its measured tables from the artefacts that ship: each table below appears in it
exactly as its benchmark wrote it, so a re-measured artefact cannot leave an old figure in the README."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"


def tables(markdown: str) -> list[list[str]]:
    """Each table of a Markdown text: its consecutive '|' lines."""
    found: list[list[str]] = []
    previous = False
    for line in markdown.splitlines():
        row = line.startswith("|")
        if row and not previous:
            found.append([])
        if row:
            found[-1].append(line)
        previous = row
    return found


ARTEFACTS = {
    "Table 3": lambda: (RESULTS / "optimizers" / "table.md").read_text(),
    "the assembly's Table 3": lambda: (RESULTS / "optimizers-assembly" / "table.md").read_text(),
    "the parallel methods": lambda: (RESULTS / "parallel-methods" / "table.md").read_text(),
    "Table 2": lambda: (RESULTS / "rl.md").read_text(),
    "the baselines": lambda: json.loads((RESULTS / "baselines.json").read_text())["markdown"],
    "the four conditions": lambda: json.loads((RESULTS / "conditions.json").read_text())["markdown"],
    "production": lambda: (RESULTS / "production" / "table.md").read_text(),
    "one execution": lambda: json.loads((RESULTS / "sim.json").read_text())["markdown"],
    "the transfer": lambda: (RESULTS / "transfer" / "table.md").read_text(),
    "the ablations": lambda: json.loads((RESULTS / "ablations" / "ablations.json").read_text())["markdown"],
    "RL Zoo's TD3": lambda: json.loads((RESULTS / "rl_zoo" / "report.json").read_text())["markdown"],
    "RL Zoo's SAC": lambda: json.loads((RESULTS / "rl_zoo-sac" / "report.json").read_text())["markdown"],
    "the difficulty order": lambda: json.loads((RESULTS / "difficulty.json").read_text())["markdown"],
    "Table 2 over seeds": lambda: json.loads((RESULTS / "seeds" / "seeds.json").read_text())["markdown"],
    "the generalist": lambda: json.loads((RESULTS / "generalist.json").read_text())["markdown"],
}


@pytest.mark.parametrize("name", ARTEFACTS)
def test_a_measured_table_in_the_readme_is_its_artefact_s(name):
    found = tables(ARTEFACTS[name]())
    readme = (ROOT / "README.md").read_text().splitlines()
    assert found, f"{name}: its artefact has no table"
    for k, expected in enumerate(found):
        starts = [i for i, line in enumerate(readme) if line == expected[0]]
        assert any(readme[i:i + len(expected)] == expected for i in starts), \
            f"{name}: the README's copy of its table {k + 1} differs from its artefact (paste it again)"


@pytest.mark.parametrize("page", ["README.md", "report/report.md"])
def test_every_relative_link_names_a_file_git_tracks(page):
    """A link to a moved or deleted file (README once linked src/tasktune/success.py) fails here."""
    import os
    import re
    import subprocess
    from pathlib import PurePosixPath

    tracked = set(subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                                 check=True).stdout.split())
    folders = {str(parent) for path in tracked for parent in PurePosixPath(path).parents}
    base = os.path.dirname(page)
    links = re.findall(r"\]\(((?!https?:|#|mailto:)[^)#\s]+)", (ROOT / page).read_text())
    assert links, f"{page} links no file"
    broken = sorted({link for link in links if os.path.normpath(os.path.join(base, link)) not in tracked | folders})
    assert broken == [], f"{page} links files git does not track: {broken}"


@pytest.mark.parametrize("artefact, module", [
    ("baselines.json", "baselines"), ("generalist.json", "generalist"), ("judges.json", "judges"),
    ("rl_zoo/report.json", "rl_zoo"), ("rl_zoo-sac/report.json", "rl_zoo"), ("rl_zoo-raw-eq6/report.json", "rl_zoo"),
    ("conditions.json", "conditions"), ("difficulty.json", "difficulty"), ("seeds/seeds.json", "seeds"),
    ("production/production.json", "production"), ("sim.json", "sim_speed"), ("soak.json", "soak"),
    ("scaling.json", "scaling"),
])
def test_an_artefact_s_text_is_what_its_benchmark_writes_from_its_figures(artefact, module):
    """The text the README quotes is generated from the figures stored beside it, by the benchmark's own
    code as it stands: a figure edited by hand, or a format changed without re-rendering, fails here."""
    import importlib

    report = json.loads((RESULTS / artefact).read_text())
    assert importlib.import_module(f"tasktune.bench.{module}").markdown(report) == report["markdown"]
