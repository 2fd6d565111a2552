"""The layers hold: import-linter's contracts (pyproject.toml) pass, no library module imports tasktune
inside a function (only the CLI may, to start fast), the task-file layer loads no simulator or learning
library, and Gymnasium still finds every id after `import tasktune`, whichever is imported first."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "tasktune"


def test_the_import_linter_contracts_are_kept():
    done = subprocess.run([str(Path(sys.executable).with_name("lint-imports")), "--no-cache"], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    assert "2 kept, 0 broken" in done.stdout


def _lazy_tasktune_imports(path: Path) -> list[str]:
    """`import tasktune...` / `from .x import y` statements inside a function of a module."""
    found = []
    tree = ast.parse(path.read_text())
    for function in (n for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))):
        for node in ast.walk(function):
            if isinstance(node, ast.ImportFrom) and (node.level > 0 or (node.module or "").startswith("tasktune")):
                found.append(f"{path.relative_to(SRC)}:{node.lineno}")
            elif isinstance(node, ast.Import) and any(a.name.startswith("tasktune") for a in node.names):
                found.append(f"{path.relative_to(SRC)}:{node.lineno}")
    return found


def test_no_library_module_imports_tasktune_lazily():
    lazy = [hit for path in SRC.rglob("*.py") if "cli" not in path.relative_to(SRC).parts[:1]
            and path.name != "console.py" for hit in _lazy_tasktune_imports(path)]
    assert not lazy, lazy


def test_the_checker_above_finds_a_lazy_import(tmp_path):
    """Not a test of tasktune: the AST scan does see an import inside a function."""
    module = SRC / "spec" / "_lazy_probe_for_the_test.py"
    module.write_text("def f():\n    from ..optim import registry\n")
    try:
        assert _lazy_tasktune_imports(module) == ["spec/_lazy_probe_for_the_test.py:2"]
    finally:
        module.unlink()


def _run(code: str) -> str:
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout.strip().splitlines()[-1]


def test_the_task_file_layer_is_light():
    loaded = _run("import sys, tasktune.spec.loader, tasktune.spec.scenario; "
                  "print(sorted(m for m in ('gymnasium', 'torch', 'optuna', 'pybullet', 'ray', 'cma') if m in sys.modules))")
    assert loaded == "[]"


def test_gymnasium_finds_every_id_whichever_is_imported_first():
    for code in ("import gymnasium as gym, tasktune", "import tasktune, gymnasium as gym"):
        found = _run(code + "; print(all(i in gym.registry for i in tasktune.ENV_IDS), len(tasktune.ENV_IDS))")
        assert found == "True 18", code
