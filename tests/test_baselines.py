"""Baselines that learned nothing (`tasktune bench baselines`): the zero action and random actions, measured
by the same episode loop as the trained models."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from tasktune.bench.baselines import policies_on, run_baselines
from tasktune.bench.intervals import rate_cell
from tasktune.rl.baselines import NearestRecordedPolicy, RandomPolicy, ZeroPolicy

ROOT = Path(__file__).resolve().parents[1]


def test_the_baselines_act_as_their_names_say():
    env = gym.make("tasktune/Position-v0")
    zero = ZeroPolicy(env)
    assert np.array_equal(zero.predict(env.observation_space.sample())[0], np.zeros(env.action_space.shape))
    draws = [RandomPolicy(env, seed=4).predict(None)[0] for _ in range(2)]
    assert np.array_equal(draws[0], draws[1])  # seeded: the same first draw
    policy = RandomPolicy(env, seed=4)
    actions = np.array([policy.predict(None)[0] for _ in range(200)])
    assert env.action_space.contains(actions[0]) and np.all(actions >= env.action_space.low)
    uniform = (env.action_space.high - env.action_space.low) / np.sqrt(12)  # a uniform draw's spread
    assert np.allclose(actions.std(axis=0), uniform, rtol=0.2)
    env.close()


def test_the_position_model_beats_what_its_environment_gives_away(tmp_path):
    """Without a vision error the programmed parameters (the zero action) never insert and random
    proposals rarely do; the trained Position model does in one step."""
    results = policies_on(ROOT / "models" / "position", 20, vision_error=False)
    assert results["zero"]["success_rate"] == 0.0
    assert results["random"]["success_rate"] <= 0.2
    assert results["model"]["success_rate"] == 1.0 and results["model"]["required_steps_median"] == 1.0
    report = run_baselines(episodes=5, models=("position",), root=ROOT / "models", out=tmp_path / "b.json",
                           progress=False)
    assert json.loads((tmp_path / "b.json").read_text())["rows"][0]["zero_success_rate"] == 0.0
    assert f"| position | no | {rate_cell(1.0, 5)} (1) | {rate_cell(0.0, 5)} |" in report["markdown"]  # Wilson
    stale = json.loads((tmp_path / "b.json").read_text())  # another model's rows, and the position's changed
    other = stale["rows"][0] | {"model": "grasp-forces", "model_success_rate": 0.25}
    stale["rows"] = [r | {"model_success_rate": 0.5} for r in stale["rows"]] + [other]
    (tmp_path / "b.json").write_text(json.dumps(stale))
    updated = run_baselines(episodes=5, models=("position",), root=ROOT / "models", out=tmp_path / "b.json",
                            progress=False, update=True)
    assert [r["model"] for r in updated["rows"]] == ["position", "position", "grasp-forces"]
    assert updated["rows"][0] == report["rows"][0] and updated["rows"][2] == other


def hexagon_at(offset, **kwargs):
    """The hexagon's insertion env with the part `offset` (m) from where it seats, and its first look."""
    env = gym.make("tasktune/HexagonInsertionForces-v0", vision_error=False, **kwargs)
    obs, info = env.reset(seed=0, options={"params": dict(zip(env.unwrapped.space.names, offset)),
                                           "errors": {"container": (0.0, 0.0)}})
    assert np.allclose(info["offset"], offset)
    return env, obs


def test_the_recording_read_backwards_finds_a_recorded_offset_and_corrects_it():
    """Noise-free, at one of the recording's points, the nearest recorded history is that point's own: the
    proposal moves the hexagon onto the recorded success centre, where the recording says it seats. A
    point 2 mm away is another proposal: the lookup reads the forces, not the parameters."""
    offset = np.array([0.0065, -0.0035])
    env, obs = hexagon_at(offset, force_noise=None)
    policy = NearestRecordedPolicy(env)
    action = policy.predict(obs)[0]
    assert np.allclose(action * env.unwrapped.space.delta_max, env.unwrapped.correct - offset, atol=1e-9)
    _, _, terminated, _, info = env.step(action)
    assert terminated and info["is_success"]
    other, other_obs = hexagon_at(offset + [0.002, 0.0], force_noise=None)
    assert not np.allclose(policy.predict(other_obs)[0], action)
    assert np.array_equal(policy.predict(obs)[0], action)  # it keeps no state between calls
    for e in (env, other):
        e.close()


def test_the_recording_read_backwards_seats_the_hexagon_in_pybullet():
    """In PyBullet (the twin executes the assembly up to the hexagon), 6.5 mm off along x: the first look's
    forces are matched to the recording, and the second execution seats the part."""
    sim = gym.make("tasktune/HexagonInsertionForcesSim-v0", vision_error=False)
    obs, _ = sim.reset(seed=0, options={"params": {"hexagon.insert.x": 0.0065, "hexagon.insert.y": -0.0035},
                                        "errors": {"container": (0.0, 0.0)}})
    _, _, terminated, _, info = sim.step(NearestRecordedPolicy(sim).predict(obs)[0])
    assert terminated and info["is_success"] and np.linalg.norm(info["offset"]) < 0.001
    sim.close()


def test_the_recording_read_backwards_needs_one_recording():
    """Where there is no recording to read (Position) or one per episode (the generalist), it is refused,
    in one line when named as an optimizer."""
    from tasktune.errors import TaskTuneError
    from tasktune.rl.policy_optimizer import NearestRecordedOptimizer
    from tasktune.spec.loader import load_task

    for env_id in ("tasktune/Position-v0", "tasktune/GenericInsertionForces-v0"):
        with pytest.raises(ValueError, match="one recording"):
            NearestRecordedPolicy(gym.make(env_id))
    space = load_task("peg-in-hole").space
    with pytest.raises(TaskTuneError, match="nearest@generic-insertion-forces: .*one recording"):
        NearestRecordedOptimizer(space, space.to_vector(space.defaults), model="generic-insertion-forces")


def test_bench_baselines_sets_the_recording_read_backwards_beside_the_model_in_pybullet(tmp_path):
    """The fictitious rows give the nearest recorded history for force models only; with `sim`, it runs in
    PyBullet on the very episodes rl.json measured the model on (their count read from there)."""
    measured = json.loads((ROOT / "benchmarks/results/rl.json").read_text())
    row = next(r for r in measured["models"] if r["model"] == "insertion-forces") | {"sim_episodes": 2}
    (tmp_path / "rl.json").write_text(json.dumps({"models": [row]}))
    report = run_baselines(episodes=5, models=("position", "insertion-forces"), root=ROOT / "models",
                           out=tmp_path / "b.json", progress=False, sim=True, measured=tmp_path / "rl.json",
                           sim_episodes=0)
    fictitious = {(r["model"], r["vision_error"]): r for r in report["rows"]}
    assert "nearest_success_rate" not in fictitious[("position", False)]
    assert fictitious[("insertion-forces", True)]["nearest_success_rate"] >= 0.8
    [sim] = report["pybullet"]
    assert sim["model"] == "insertion-forces" and sim["episodes"] == 2 == sim["nearest"]["episodes"]
    assert sim["trained_model"]["success_rate"] == row["sim_success_rate"]
    assert sim["nearest"]["env_id"] == "tasktune/InsertionForcesSim-v0" and sim["nearest"]["seed"] == 12345
    assert "| insertion-forces | 2 |" in report["markdown"]
    assert f"| position | no | {rate_cell(1.0, 5)} (1) | {rate_cell(0.0, 5)} |" in report["markdown"]


def test_the_recording_read_backwards_tunes_a_whole_peg_in_hole():
    """`nearest@peg-in-hole-forces~2+bobyqa:stages` on Table 3's first scenario: the lookup proposes from
    each execution's forces until it stalls, BOBYQA goes on from its best, and the peg is inserted."""
    from tasktune.optim.plan import action_warm_starts, parse_entry, plan
    from tasktune.optim.session import optimize
    from tasktune.spec.loader import load_task
    from tasktune.spec.scenario import scenarios

    task = load_task("peg-in-hole")
    spec = plan(task, "peg-in-hole", parse_entry("nearest@peg-in-hole-forces~2+bobyqa:stages"),
                scenarios(task, 1, 2024)[0], seed=0, budget=30)
    summary = optimize(spec, task)
    assert summary.success and summary.records[-1].trial.inserted
    assert summary.records[1].optimizer == "nearest"
    phases = action_warm_starts({"close_lid": "nearest@assembly-lid-insertion", "place_hexagon": "models/x"})
    assert (phases["close_lid"].optimizer, phases["close_lid"].options) == ("nearest", {"model": "assembly-lid-insertion"})
    assert (phases["place_hexagon"].optimizer, phases["place_hexagon"].options) == ("rl", {"model": "models/x"})


def test_the_policies_that_learned_nothing_run_in_pybullet_once_per_twin_and_are_read_back(tmp_path):
    """The zero action and random actions in PyBullet: two peg-in-hole force models share one twin, so it is
    one row naming both; with vision errors the zero action (the corrupted programmed parameters, again and
    again) fails where the model succeeds; a twin already in the report is read back by a re-run, not
    measured again (its kept figures survive unchanged)."""
    from tasktune.bench.baselines import UNTRAINED, markdown, untrained_rows

    models = ["peg-in-hole-forces", "peg-in-hole-forces-twin"]
    kept_along = []
    [twin] = untrained_rows(models, ROOT / "models", 1, [], 2, False, kept_along.append)
    assert twin["env_id"] == "tasktune/PegInHoleForcesSim-v0" and twin["models"] == models
    assert twin["episodes"] == 1 and twin["env_kwargs"]["vision_error"] and set(UNTRAINED) <= set(twin)
    assert twin["zero"]["success_rate"] == 0.0 and twin["zero"]["required_steps_median_counting_failures"] == 21
    assert kept_along[-1] == [twin]  # handed over to be written the moment it was complete
    text = markdown({"episodes": 1, "rows": [], "pybullet_untrained": [twin]})
    assert "| tasktune/PegInHoleForcesSim-v0 | peg-in-hole-forces, peg-in-hole-forces-twin | 1 |" in text

    measured = json.loads((ROOT / "benchmarks/results/rl.json").read_text())
    (tmp_path / "rl.json").write_text(json.dumps({"models": [r | {"sim_episodes": 1} for r in measured["models"]
                                                             if r["model"] == models[0]]}))
    marked = twin | {"zero": twin["zero"] | {"success_rate": 0.5}}  # a re-measured twin would lose the mark
    (tmp_path / "b.json").write_text(json.dumps({"episodes": 1, "rows": [], "pybullet_untrained": [marked]}))
    again = run_baselines(episodes=1, models=(models[0],), root=ROOT / "models", out=tmp_path / "b.json",
                          progress=False, sim=True, measured=tmp_path / "rl.json", sim_episodes=1)
    assert again["pybullet_untrained"] == [marked | {"models": [models[0]]}]
    assert json.loads((tmp_path / "b.json").read_text())["pybullet_untrained"] == again["pybullet_untrained"]
