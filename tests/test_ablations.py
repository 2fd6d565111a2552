"""`tasktune bench ablations`, small: an ablation is trained beside its control with one hyperparameter
changed and everything else as shipped, and its report is what the trainings' evaluation files say."""

import json

import numpy as np
import yaml

from cli_helpers import json_output, tasktune_here
from tasktune.rl.hyperparams import from_file, load_hyperparameters
from tasktune.rl.train import make_env


def test_bench_ablations_trains_the_ablation_beside_its_control_and_reports_their_evaluations(tmp_path):
    out = tmp_path / "ablations"
    args = ["bench", "ablations", "--only", "container-memory", "--steps", "100", "--seeds", "0", "--workers", "2",
            "--out", str(out), "--json"]
    report = json_output(tasktune_here(*args))
    model = "assembly-container-insertion"
    control, ablated = out / model / "shipped-s0", out / model / "container-memory-s0"
    configs = {d.name: from_file(yaml.safe_load((d / "config.yaml").read_text()), str(d)) for d in (control, ablated)}
    shipped = load_hyperparameters(model)
    assert configs[control.name].env_kwargs == shipped.env_kwargs and shipped.env_kwargs["memory"] == 1
    assert configs[ablated.name].env_kwargs == {**shipped.env_kwargs, "memory": 0}  # only memory changed
    assert all(c.total_timesteps == 100 and c.seed == 0 for c in configs.values())
    sizes = {name: make_env(c).observation_space.shape[0] for name, c in configs.items()}
    assert sizes[control.name] > sizes[ablated.name]  # the control also observes its previous execution

    (row,) = report["rows"]
    for key, directory in (("control", control), ("ablated", ablated)):
        data = np.load(directory / "evaluations.npz")
        assert data["timesteps"].tolist() == [100] and data["successes"].shape == (1, 100)
        assert row[key]["final"] == [float(data["successes"][-1].mean())]
    assert row["ablation"] == "container-memory" and "| container-memory |" in report["markdown"]
    assert json.loads((out / "ablations.json").read_text())["rows"] == report["rows"]
    assert (out / "ablations.png").stat().st_size > 5_000

    stamps = {d: (d / "evaluations.npz").stat().st_mtime_ns for d in (control, ablated)}
    again = json_output(tasktune_here(*args))  # finished trainings are read, not trained again
    assert again["rows"] == report["rows"]
    assert {d: (d / "evaluations.npz").stat().st_mtime_ns for d in stamps} == stamps

    more = json_output(tasktune_here(*[a if a != "container-memory" else "container-success-level" for a in args]))
    assert [r["ablation"] for r in more["rows"]] == ["container-memory", "container-success-level"]  # added to
    assert more["rows"][0] == report["rows"][0]
    assert {d: (d / "evaluations.npz").stat().st_mtime_ns for d in stamps} == stamps  # its control reused
