"""`tasktune calibrate`: the fictitious cell's constants fitted to PyBullet outcomes, written with
--write to the file --calibration names (never, in a test, the package's own calibration.yaml); the
outcomes it collects are PyBullet's."""

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from cli_helpers import assert_one_line_error, json_output, tasktune_here
from tasktune.rl.calibrate import default_calibration_path
from tasktune.rl.cell_model import CellConstants, predict
from tasktune.rl.envs import PositionEnv

ROOT = Path(__file__).resolve().parents[1]
FLAGS = ("grasped", "collided", "inserted")


def agreement_here(cases: list[dict], constants: CellConstants) -> dict[str, float]:
    """How often the fictitious cell with `constants` predicts each PyBullet flag of the saved cases,
    counted here from its predictions."""
    env = PositionEnv()
    hits = {f: 0 for f in (*FLAGS, "all_three")}
    for case in cases:
        x = env.space.to_vector(case["params"])
        predicted = predict(x[:3], x[3:], np.asarray(case["vision"]), env.geometry, env.layout, constants)
        same = [getattr(predicted, f) == case[f] for f in FLAGS]
        for f, ok in zip(FLAGS, same):
            hits[f] += ok
        hits["all_three"] += all(same)
    return {f: n / len(cases) for f, n in hits.items()}


def test_calibrate_write_fits_the_cell_and_writes_where_it_is_told(tmp_path):
    """`calibrate --from-cases --write --calibration FILE` on 50 + 50 of the saved PyBullet outcomes
    (benchmarks/results): the constants written to FILE, with agreements that the fitted constants' own
    predictions give on those cases (counted here), at least as good as the defaults' on the cases they
    were fitted to, and the PyBullet time of the package's calibration; the package's file untouched."""
    shipped = hashlib.sha256(default_calibration_path().read_bytes()).hexdigest()
    saved = json.loads((ROOT / "benchmarks" / "results" / "calibration_cases.json").read_text())
    cases = {"fit": saved["fit"][:50], "check": saved["check"][:50]}
    (tmp_path / "cases.json").write_text(json.dumps(cases))
    written = tmp_path / "calibration.yaml"
    report = json_output(tasktune_here("calibrate", "--from-cases", str(tmp_path / "cases.json"), "--write",
                                       "--calibration", str(written), "--json", cwd=tmp_path))
    assert hashlib.sha256(default_calibration_path().read_bytes()).hexdigest() == shipped

    assert written.read_text().startswith("# Written by `tasktune calibrate --write`")
    assert yaml.safe_load(written.read_text()) == report
    constants = CellConstants(**report["constants"])
    for part in ("fit", "check"):
        here = agreement_here(cases[part], constants)
        assert {f: report[part][f] for f in here} == pytest.approx(here)
        assert report[part]["cases"] == 50
        assert report[part]["inserted_in_pybullet"] == sum(c["inserted"] for c in cases[part])
    assert {f: report["defaults_on_check"][f] for f in FLAGS} == pytest.approx(
        {f: v for f, v in agreement_here(cases["check"], CellConstants()).items() if f in FLAGS})
    fitted, defaults = agreement_here(cases["fit"], constants), agreement_here(cases["fit"], CellConstants())
    assert sum(fitted[f] for f in FLAGS) >= sum(defaults[f] for f in FLAGS)
    shipped_time = yaml.safe_load(default_calibration_path().read_text())["simulation_time_s"]
    assert report["simulation_time_s"] == shipped_time  # refitted on saved cases: no PyBullet time of its own


def test_the_cases_a_calibration_collects_are_pybullet_s_outcomes(executor):
    """What `calibrate` fits on (without --from-cases): sampled parameters and vision errors, executed in
    PyBullet; each saved flag is what this test's own executor gives for the same input."""
    from tasktune.rl.calibrate import collect

    cases = collect(4, seed=5, progress=False)
    assert len(cases) == 4 and any(c["vision"] != [0.0, 0.0] for c in cases)  # half of them with a vision error
    for case in cases:
        again = executor.execute(case["params"], tuple(case["vision"]))
        assert [getattr(again, f) for f in FLAGS] == [case[f] for f in FLAGS]


def test_calibration_names_a_file_only_with_write(tmp_path):
    """--calibration says where --write saves: alone, or in a directory that does not exist, it is refused
    in one line before any execution."""
    assert_one_line_error(tasktune_here("calibrate", "--calibration", str(tmp_path / "c.yaml")), "--calibration",
                          "--write")
    assert_one_line_error(tasktune_here("calibrate", "--write", "--calibration", str(tmp_path / "no" / "c.yaml")),
                          "--calibration", "no such directory")
