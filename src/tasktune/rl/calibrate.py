"""Calibrate the fictitious cell against PyBullet and report how often the two agree.

Samples mix what training visits (parameters anywhere within two delta_max of the defaults)
with the neighbourhood of success (grasp window, 4 mm around the insertion), half of them
with a vision error. The constants are fitted on one seeded sample by coordinate search and
the agreement is reported on a second, independent one.
"""

from __future__ import annotations

import json
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import yaml
from ..errors import TaskTuneError
from ..optim.progress import track
from ..spec.loader import load_task
from ..spec.scenario import draw_errors
from ..task.execution import Executor
from .cell_model import CellConstants, Layout, ObjectGeometry, default_calibration_path, predict, saved_simulation_time
from .envs import OneTask

FIT_GRID = {
    "finger_margin": np.arange(-0.003, 0.0031, 0.0005),
    "graze_margin": np.arange(0.0, 0.0041, 0.0005),
    "hold_fraction": np.arange(0.4, 1.01, 0.05),
    "min_overlap": np.arange(0.0, 0.0081, 0.001),
    "palm_clearance": np.arange(-0.01, 0.0101, 0.002),
    "insert_tolerance": np.arange(0.001, 0.0036, 0.00025),
    "secure_depth": np.arange(0.0, 0.0151, 0.001),
}


def sample_cases(task, count: int, seed: int) -> list[tuple[dict[str, float], tuple[float, float]]]:
    space, limit = task.space, task.spec.scenario.vision_error
    rng = np.random.default_rng(seed)
    defaults = space.to_vector(space.defaults)
    cases = []
    for k in range(count):
        vision = np.zeros(2) if k % 2 == 0 else draw_errors([task.vision_object], limit, rng)[task.vision_object]
        if k % 4 < 2:  # anywhere training goes
            x = defaults + rng.uniform(-2, 2, space.dim) * space.delta_max
        else:  # near success: grasp window, insertion within 4 mm of the held object's axis
            e = rng.uniform(-0.012, 0.012, 2)
            x = np.array([e[0] - vision[0], e[1] - vision[1], defaults[2] + rng.uniform(-0.02, 0.02),
                          e[0] + rng.uniform(-0.004, 0.004), rng.uniform(-0.004, 0.004),
                          defaults[5] + rng.uniform(-0.03, 0.04)])
        x = np.clip(x, space.low, space.high)
        cases.append((space.to_dict(x), (float(vision[0]), float(vision[1]))))
    return cases


def collect(count: int, seed: int, progress: bool = True) -> list[dict]:
    """Execute sampled cases in PyBullet; each record keeps the inputs and the outcome flags."""
    task = load_task("peg-in-hole")
    records = []
    with Executor(task) as executor:
        cases = sample_cases(task, count, seed)
        for params, vision in track(cases, "PyBullet executions", progress):
            r = executor.execute(params, vision)
            records.append({"params": params, "vision": list(vision), "grasped": r.grasped,
                            "collided": r.collided, "inserted": r.inserted})
    return records


def predict_case(record: dict, constants: CellConstants, obj: ObjectGeometry, layout: Layout):
    p = record["params"]
    return predict(np.array([p["grasp.x"], p["grasp.y"], p["grasp.z"]]),
                   np.array([p["insert.x"], p["insert.y"], p["insert.z"]]),
                   np.asarray(record["vision"], dtype=float), obj, layout, constants)


def agreement(records: list[dict], constants: CellConstants) -> dict[str, float]:
    obj, layout = peg_geometry()
    hits = np.zeros(4)
    for record in records:
        o = predict_case(record, constants, obj, layout)
        same = [o.grasped == record["grasped"], o.collided == record["collided"], o.inserted == record["inserted"]]
        hits += same + [all(same)]
    n = len(records)
    return {"cases": n, "grasped": float(hits[0] / n), "collided": float(hits[1] / n),
            "inserted": float(hits[2] / n), "all_three": float(hits[3] / n),
            "inserted_in_pybullet": int(sum(r["inserted"] for r in records))}


def peg_geometry() -> tuple[ObjectGeometry, Layout]:
    peg = OneTask("peg-in-hole")
    return peg.geometry, peg.layout


def fit(records: list[dict], rounds: int = 3) -> CellConstants:
    """Coordinate search: each constant in turn takes the grid value that agrees most often."""
    best = CellConstants()
    score = _score(agreement(records, best))
    for _ in range(rounds):
        for name, grid in FIT_GRID.items():
            for value in grid:
                candidate = replace(best, **{name: float(round(value, 6))})
                s = _score(agreement(records, candidate))
                if s > score:
                    best, score = candidate, s
    return best


def calibrate(fit_cases: int = 600, check_cases: int = 600, seed: int = 0, progress: bool = True,
              write: bool = False, out: Path | None = None, cases_out: Path | None = None,
              cases_in: Path | None = None) -> dict:
    """Fit on one sample, check on another; with `write`, `out` (default: the package's calibration, the one
    the fictitious cell loads) receives the constants and both agreements; `cases_out` the PyBullet
    outcomes themselves (JSON); `cases_in` refits on saved outcomes."""
    if out is not None and not write:
        raise TaskTuneError("--calibration: only with --write")
    if out is not None and not out.parent.is_dir():
        raise TaskTuneError(f"--calibration: {out.parent}: no such directory")
    out = (out or default_calibration_path()) if write else None
    started = time.perf_counter()
    if cases_in is not None:
        fitting, checking = read_cases(cases_in)
    else:
        fitting = collect(fit_cases, seed, progress)
        checking = collect(check_cases, seed + 1, progress)
    simulated = time.perf_counter() - started
    if cases_out is not None and cases_in is None:
        cases_out.parent.mkdir(parents=True, exist_ok=True)
        cases_out.write_text(json.dumps({"fit": fitting, "check": checking}))
    constants = fit(fitting)
    report = {
        "constants": {k: float(v) for k, v in constants.as_dict().items()},
        "fit": agreement(fitting, constants),
        "check": agreement(checking, constants),
        "defaults_on_check": agreement(checking, CellConstants()),
        "seed": seed,
        # the PyBullet time behind the fictitious cell (Table 2's simulation time of its models)
        "simulation_time_s": round(simulated, 1) if cases_in is None else saved_simulation_time(),
    }
    if out is not None:
        header = "# Written by `tasktune calibrate --write`: constants fitted on PyBullet executions.\n"
        out.write_text(header + yaml.safe_dump(report, sort_keys=False))
    return report


CASE_KEYS = {"params": dict, "vision": list, "grasped": bool, "collided": bool, "inserted": bool}
PARAMETERS = ("grasp.x", "grasp.y", "grasp.z", "insert.x", "insert.y", "insert.z")


def read_cases(path: Path) -> tuple[list[dict], list[dict]]:
    """Saved PyBullet outcomes ({"fit": [...], "check": [...]}), checked case by case."""
    if not path.is_file():
        raise TaskTuneError(f"--from-cases: {path}: no such file")
    try:
        saved = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise TaskTuneError(f"--from-cases: {path}: not JSON ({exc.__class__.__name__})") from None
    if not isinstance(saved, dict) or not all(isinstance(saved.get(k), list) and saved[k] for k in ("fit", "check")):
        raise TaskTuneError(f"--from-cases: {path}: expected non-empty 'fit' and 'check' lists of cases")
    for part in ("fit", "check"):
        for i, case in enumerate(saved[part]):
            where = f"--from-cases: {path}: {part}.{i}"
            if not isinstance(case, dict):
                raise TaskTuneError(f"{where}: not a case")
            for key, kind in CASE_KEYS.items():
                if not isinstance(case.get(key), kind):
                    raise TaskTuneError(f"{where}.{key}: expected a {kind.__name__}")
            params, vision = case["params"], case["vision"]
            if any(not isinstance(params.get(n), (int, float)) or isinstance(params.get(n), bool) for n in PARAMETERS):
                raise TaskTuneError(f"{where}.params: expected numbers for {', '.join(PARAMETERS)}")
            if len(vision) != 2 or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vision):
                raise TaskTuneError(f"{where}.vision: expected [x, y]")
    return saved["fit"], saved["check"]


def _score(a: dict) -> float:
    return a["grasped"] + a["collided"] + a["inserted"]
