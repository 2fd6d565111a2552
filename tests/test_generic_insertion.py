"""The generalist insertion model: its variants rebuilt from their recordings, what it observes of a part
(profile, width, clearance, from any task file's geometry), a held-out task file executed in PyBullet
(the peg is in the hole, or it is not), and the shipped model inserting parts it never saw."""

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import tasktune
from tasktune.errors import TaskTuneError
from tasktune.rl.generic_insertion import TRAINING_VARIANTS, Fit, training_recordings
from tasktune.spec.loader import load_task

from cli_helpers import assert_one_line_error, json_output, tasktune_here as run_cli

ROOT = Path(__file__).parents[1]
HELD_OUT = sorted((ROOT / "examples" / "generic-insertion").glob("*.yaml"))
MODEL = str(ROOT / "models" / "generic-insertion-forces")
OPTIONS = {"vision_error": True, "memory": 1, "distance_unit": 0.01}


def test_the_ids_are_registered_and_every_variant_is_recorded_from_its_own_overrides():
    assert {"tasktune/GenericInsertionForces-v0", "tasktune/GenericInsertionForcesSim-v0"} <= set(tasktune.ENV_IDS)
    env = gym.make("tasktune/GenericInsertionForces-v0", **OPTIONS).unwrapped
    recorded = {Fit.of(task, 0, "") for _, task in env.variants}
    assert recorded == {Fit.of(v.task(), 0, v.name) for v in TRAINING_VARIANTS} and len(recorded) == 12
    assert [p.stem for p in training_recordings()] == [v.name for v in TRAINING_VARIANTS]


def test_episodes_draw_every_variant_and_observe_its_fit():
    env = gym.make("tasktune/GenericInsertionForces-v0", **OPTIONS)
    seen = set()
    for seed in range(80):
        obs, _ = env.reset(seed=seed)
        fit = env.unwrapped.fit
        assert np.array_equal(obs[-5:], fit.descriptor()) and env.unwrapped.definition.spec.objects["peg"]
        seen.add(fit)
    assert len(seen) == 12
    assert env.observation_space.shape == obs.shape


@pytest.mark.parametrize("path", HELD_OUT, ids=lambda p: p.stem)
def test_a_held_out_task_file_is_read_as_its_geometry(path):
    profile, width, clearance = path.stem.split("-")
    fit = Fit.of(load_task(path), 0, str(path))
    assert fit.profile == profile and fit.width == pytest.approx(float(width[:-2]) / 1000)
    nominal = float(clearance) / 1000  # a round hole's walls are a polygon: its corners give a little more
    assert nominal - 1e-9 <= fit.clearance <= nominal + (0.0006 if profile == "round" else 1e-9)
    trained = [Fit.of(v.task(), 0, v.name) for v in TRAINING_VARIANTS if v.profile == profile]
    for size in ("width", "clearance"):  # strictly inside what was recorded for its profile
        values = [getattr(t, size) for t in trained]
        assert min(values) < getattr(fit, size) < max(values) and getattr(fit, size) not in values


def test_a_part_into_a_hole_of_another_profile_is_refused():
    task = load_task("peg-in-hole", ["objects.hole.profile=square"])
    with pytest.raises(TaskTuneError, match="a round part into a square one"):
        Fit.of(task, 0, "peg-in-hole")


def test_the_twin_executes_a_held_out_task_file_in_pybullet():
    """A 55 mm hexagon in a hole with 2.5 mm per side: seated from its nominal pose, jammed 4 mm off."""
    path = ROOT / "examples" / "generic-insertion" / "hexagon-55mm-2.5.yaml"
    env = gym.make("tasktune/GenericInsertionForcesSim-v0", task=str(path), **OPTIONS)
    obs, _ = env.reset(seed=0, options={"params": {"insert.x": 0.0, "insert.y": 0.0}, "errors": {"hole": (0, 0)}})
    assert np.array_equal(obs[-5:], Fit.of(load_task(path), 0, "").descriptor())
    assert env.unwrapped.definition.spec.objects["peg"].width == 0.055
    _, _, seated, _, info = env.step(np.zeros(2))
    assert seated and info["is_success"]
    _, _, seated, _, info = env.step(np.array([0.4, 0.0]))  # delta_max 10 mm: 4 mm along x
    assert not seated and info["offset"] == pytest.approx([0.004, 0.0])
    env.close()
    with pytest.raises(TaskTuneError, match="executed in a cell"):
        gym.make("tasktune/GenericInsertionForces-v0", task=str(path))


def test_the_shipped_generalist_inserts_a_part_it_never_saw():
    path = ROOT / "examples" / "generic-insertion" / "square-45mm-2.yaml"
    report = json_output(run_cli("evaluate", MODEL, "--sim", "--task", str(path), "--episodes", "10",
                                 "--seed", "1", "--json"))
    assert report["task"] == str(path) and report["env_id"] == "tasktune/GenericInsertionForcesSim-v0"
    assert report["success_rate"] >= 0.9 and report["required_steps_median"] <= 5


def test_evaluate_with_a_task_file_is_refused_where_it_cannot_run():
    path = str(HELD_OUT[0])
    assert_one_line_error(run_cli("evaluate", MODEL, "--task", path), "add --sim")
    assert_one_line_error(run_cli("evaluate", str(ROOT / "models" / "insertion-forces"), "--sim", "--task", path),
                          "--task", "knows only its own task")


def test_record_generic_insertion_reads_the_complete_variants_and_resumes_an_interrupted_one(tmp_path):
    """Eleven variants complete, one interrupted three points short: only those three are executed, and
    they come out as the shipped recording has them (history-free executions)."""
    import shutil

    import h5py

    from tasktune.rl.generic_insertion import recordings_dir

    for path in training_recordings():
        shutil.copy(path, tmp_path / path.name)
    interrupted = tmp_path / training_recordings()[4].name
    with h5py.File(interrupted, "r+") as f:
        f["done"][[0, 57, 399]] = False
    report = json_output(run_cli("record", "generic-insertion", "--out", str(tmp_path), "--json"))
    executed = {Path(r["recording"]).name: r["executed"] for r in report["recordings"]}
    assert executed == {p.name: 3 if p.name == interrupted.name else 0 for p in training_recordings()}
    with h5py.File(interrupted, "r") as got, h5py.File(recordings_dir() / interrupted.name, "r") as shipped:
        assert got["done"][:].all()
        for name in ("forces/insertion", "outcome/success", "durations/insertion"):
            assert np.array_equal(got[name][:], shipped[name][:]), name


def test_as_an_optimizer_the_generalist_observes_the_part_it_tunes():
    """`optimize TASK --action-model ACTION=models/generic-insertion-forces`: the run tells the model its task."""
    from tasktune.rl.policy_optimizer import PolicyOptimizer

    task = load_task(ROOT / "examples" / "generic-insertion" / "hexagon-55mm-2.5.yaml")
    space = task.space.subspace(["insert.x", "insert.y"])
    optimizer = PolicyOptimizer(space, space.to_vector(space.defaults), model=MODEL)
    before = optimizer.env.observation_for(space.defaults, None)[-5:]
    optimizer.for_task(task)
    after = optimizer.env.observation_for(space.defaults, None)[-5:]
    assert np.array_equal(after, Fit.of(task, 0, "").descriptor()) and not np.array_equal(before, after)
    optimizer.close()
